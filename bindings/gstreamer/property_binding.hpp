// One table per element binds each GObject property id to a field of the
// element's settings, so that set_property and get_property are one lookup
// each instead of two switch statements that must be kept in step.
#pragma once

#include <glib-object.h>

#include <span>
#include <string>
#include <type_traits>

namespace strand::gst {

template <class Settings>
struct PropertyBinding {
  guint id;
  void (*set)(Settings&, const GValue*);
  void (*get)(const Settings&, GValue*);
};

namespace detail {

template <class T>
void readValue(const GValue* value, T& out) {
  if constexpr (std::is_enum_v<T>) {
    out = static_cast<T>(g_value_get_enum(value));
  } else if constexpr (std::is_same_v<T, int>) {
    out = g_value_get_int(value);
  } else if constexpr (std::is_floating_point_v<T>) {
    // Float settings are double properties, as GStreamer elements expose them.
    out = static_cast<T>(g_value_get_double(value));
  } else {
    static_assert(std::is_same_v<T, std::string>, "no GValue mapping for this settings field");
    const gchar* text = g_value_get_string(value);
    out = text ? text : "";
  }
}

template <class T>
void writeValue(GValue* value, const T& in) {
  if constexpr (std::is_enum_v<T>) {
    g_value_set_enum(value, static_cast<gint>(in));
  } else if constexpr (std::is_same_v<T, int>) {
    g_value_set_int(value, in);
  } else if constexpr (std::is_floating_point_v<T>) {
    g_value_set_double(value, static_cast<double>(in));
  } else {
    static_assert(std::is_same_v<T, std::string>, "no GValue mapping for this settings field");
    g_value_set_string(value, in.c_str());
  }
}

}  // namespace detail

// bindField<Settings, &Settings::field>(id), or
// bindField<Settings, &Settings::params, &Params::field>(id) for a field of a
// nested struct.
template <class Settings, auto... Path>
constexpr PropertyBinding<Settings> bindField(guint id) {
  return {id, [](Settings& s, const GValue* v) { detail::readValue(v, (s.*....*Path)); },
          [](const Settings& s, GValue* v) { detail::writeValue(v, (s.*....*Path)); }};
}

// Returns false when the table has no such property.
template <class Settings>
bool setBoundProperty(std::span<const PropertyBinding<Settings>> table, guint id, Settings& settings,
                      const GValue* value) {
  for (const auto& binding : table) {
    if (binding.id == id) {
      binding.set(settings, value);
      return true;
    }
  }
  return false;
}

template <class Settings>
bool getBoundProperty(std::span<const PropertyBinding<Settings>> table, guint id, const Settings& settings,
                      GValue* value) {
  for (const auto& binding : table) {
    if (binding.id == id) {
      binding.get(settings, value);
      return true;
    }
  }
  return false;
}

}  // namespace strand::gst
