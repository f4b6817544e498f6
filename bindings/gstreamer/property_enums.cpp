#include "property_enums.hpp"

#include "strand/backend.hpp"
#include "strand/frangi.hpp"

namespace strand::gst {
namespace {

GType registerEnum(const char* name, const GEnumValue* values) {
  static_assert(sizeof(GType) == sizeof(gsize));
  return g_enum_register_static(name, values);
}

template <const char* Name, const GEnumValue* Values>
GType once() {
  static gsize type = 0;
  if (g_once_init_enter(&type)) g_once_init_leave(&type, registerEnum(Name, Values));
  return static_cast<GType>(type);
}

constexpr char kBackendName[] = "GstStrandBackend";
constexpr GEnumValue kBackendValues[] = {
    {static_cast<gint>(BackendKind::Cpu), "cpu backend (host threads)", "cpu"},
    {static_cast<gint>(BackendKind::Vulkan), "Vulkan backend", "vulkan"},
    {static_cast<gint>(BackendKind::OpenCL), "OpenCL backend", "opencl"},
    {0, nullptr, nullptr}};

constexpr char kPolarityName[] = "GstStrandPolarity";
constexpr GEnumValue kPolarityValues[] = {
    {static_cast<gint>(Polarity::Bright), "bright ridges on a dark background", "bright"},
    {static_cast<gint>(Polarity::Dark), "dark ridges on a bright background", "dark"},
    {0, nullptr, nullptr}};

constexpr char kBlurName[] = "GstStrandFrangiBlur";
constexpr GEnumValue kBlurValues[] = {
    {static_cast<gint>(FrangiBlur::None), "no directional blur: the output is V", "none"},
    {static_cast<gint>(FrangiBlur::Sign), "sign-aligned directional blur of V' (Jackson Algorithm 1)",
     "sign"},
    {static_cast<gint>(FrangiBlur::Tensor), "orientation-tensor directional blur of V'", "tensor"},
    {0, nullptr, nullptr}};

constexpr char kFrangiOutputName[] = "GstStrandFrangiOutput";
constexpr GEnumValue kFrangiOutputValues[] = {
    {static_cast<gint>(FrangiOutput::Vesselness), "the response as video/x-strand-float, format=GRAY32F",
     "vesselness"},
    {static_cast<gint>(FrangiOutput::Overlay), "the response drawn over the input, in the input's format",
     "overlay"},
    {0, nullptr, nullptr}};

constexpr char kFlowOutputName[] = "GstStrandFlowOutput";
constexpr GEnumValue kFlowOutputValues[] = {
    {static_cast<gint>(FlowOutput::Wheel), "Middlebury colour wheel as RGBx / BGRx", "wheel"},
    {static_cast<gint>(FlowOutput::Vectors), "(u, v) in pixels as video/x-strand-float, format=UV32F",
     "vectors"},
    {0, nullptr, nullptr}};

}  // namespace

GType backendEnumType() {
  return once<kBackendName, kBackendValues>();
}
GType polarityEnumType() {
  return once<kPolarityName, kPolarityValues>();
}
GType frangiBlurEnumType() {
  return once<kBlurName, kBlurValues>();
}
GType frangiOutputEnumType() {
  return once<kFrangiOutputName, kFrangiOutputValues>();
}
GType flowOutputEnumType() {
  return once<kFlowOutputName, kFlowOutputValues>();
}

}  // namespace strand::gst
