#include "strand/cli/app.hpp"

#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <sstream>

#include "strand/error.hpp"
#include "strand/io/image_header.hpp"
#include "strand/stage_registry.hpp"

namespace strand::cli {

float parseFloat(const std::string& text, const std::string& what) {
  char* end = nullptr;
  const float v = std::strtof(text.c_str(), &end);
  require(!text.empty() && end && *end == '\0' && std::isfinite(v), ErrorCode::InvalidArgument, what,
          "expected a number, got '" + text + "'");
  return v;
}

int parseInt(const std::string& text, const std::string& what) {
  char* end = nullptr;
  const long v = std::strtol(text.c_str(), &end, 10);
  require(!text.empty() && end && *end == '\0' && v >= -1000000000L && v <= 1000000000L,
          ErrorCode::InvalidArgument, what, "expected an integer, got '" + text + "'");
  return static_cast<int>(v);
}

std::vector<float> parseFloatList(const std::string& text, const std::string& what) {
  std::vector<float> out;
  std::size_t start = 0;
  while (start <= text.size()) {
    const std::size_t comma = text.find(',', start);
    const std::string item =
        text.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
    out.push_back(parseFloat(item, what));
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return out;
}

std::pair<int, int> parseSize(const std::string& text) {
  const std::size_t x = text.find('x');
  require(x != std::string::npos, ErrorCode::InvalidArgument, "--size", "expected WxH, got '" + text + "'");
  const int w = parseInt(text.substr(0, x), "--size"), h = parseInt(text.substr(x + 1), "--size");
  require(w > 0 && h > 0, ErrorCode::InvalidArgument, "--size", "width and height must be positive");
  // A synthetic input is held in memory like a decoded one: the same cap,
  // before anything is allocated for it.
  io::requireWithinPixelCap(static_cast<std::uint64_t>(w), static_cast<std::uint64_t>(h), "--size " + text);
  return {w, h};
}

namespace {

// A bad value throws strand::Error from the converter; it passes through
// CLI11's parse() unchanged and ends as exit code 2 like any other bad value.
template <class T, class Parse>
CLI::Option* addConverted(CLI::App& app, const std::string& name, T& target, const std::string& help,
                          const char* type, Parse parse) {
  return app
      .add_option_function<std::string>(
          name, [&target, name, parse](const std::string& text) { target = parse(text, name); }, help)
      ->type_name(type);
}

// Either "--name" or a positional "NAME".
std::string optionName(const CLI::Option& opt) {
  return opt.get_name(opt.get_positional(), false);
}

bool looksLikeOption(const std::string& arg) {
  // "-5" and "-.5" are numbers (CLI11 classifies them as positionals too).
  return arg.size() > 1 && arg[0] == '-' && !std::isdigit(static_cast<unsigned char>(arg[1])) &&
         arg[1] != '.';
}

// The innermost selected subcommand, or app itself.
const CLI::App& selected(const CLI::App& app) {
  const CLI::App* a = &app;
  while (!a->get_subcommands().empty()) a = a->get_subcommands().front();
  return *a;
}

// "calibrate-stereo --left GLOB ... --out rig.yml", "flow FRAME1 FRAME2 OUT.flo".
std::string synopsis(const CLI::App& app) {
  std::string text = app.get_display_name(true);
  for (const CLI::Option* o : app.get_options()) {
    if (o->get_required() && !o->get_positional()) text += " " + optionName(*o) + " " + o->get_type_name();
  }
  for (const CLI::Option* o : app.get_options()) {
    if (o->get_positional()) text += " " + optionName(*o);
  }
  return text;
}

class HelpFormatter : public CLI::Formatter {
 public:
  HelpFormatter() {
    column_width(34);
    label("SUBCOMMAND", "COMMAND");
  }
  std::string make_help(const CLI::App* app, std::string name, CLI::AppFormatMode mode) const override {
    // CLI11 separates option groups by two blank lines; one is enough.
    std::string text = CLI::Formatter::make_help(app, std::move(name), mode);
    for (std::size_t at; (at = text.find("\n\n\n")) != std::string::npos;) text.erase(at, 1);
    return text;
  }
  std::string make_option_usage(const CLI::Option* opt) const override { return optionName(*opt); }
  std::string make_subcommand(const CLI::App* sub) const override {
    std::stringstream out;
    CLI::detail::format_help(out, synopsis(*sub), sub->get_description(), column_width_);
    return out.str();
  }
};

}  // namespace

CLI::Option* addFloat(CLI::App& app, const std::string& name, float& target, const std::string& help) {
  return addConverted(app, name, target, help, "FLOAT", parseFloat)->default_str(paramText(target));
}

CLI::Option* addFloat(CLI::App& app, const std::string& name, double& target, const std::string& help) {
  return addConverted(app, name, target, help, "FLOAT", parseFloat)->default_str(paramText(target));
}

CLI::Option* addFloat(CLI::App& app, const std::string& name, std::optional<float>& target,
                      const std::string& help) {
  return addConverted(app, name, target, help, "FLOAT", parseFloat);
}

CLI::Option* addInt(CLI::App& app, const std::string& name, int& target, const std::string& help) {
  return addConverted(app, name, target, help, "INT", parseInt)->default_str(paramText(target));
}

CLI::Option* addInt(CLI::App& app, const std::string& name, std::optional<int>& target,
                    const std::string& help) {
  return addConverted(app, name, target, help, "INT", parseInt);
}

CLI::Option* addText(CLI::App& app, const std::string& name, std::string& target, const std::string& help) {
  auto copy = [](const std::string& text, const std::string&) { return text; };
  return addConverted(app, name, target, help, "TEXT", copy)->default_str(target);
}

CLI::Option* addText(CLI::App& app, const std::string& name, std::optional<std::string>& target,
                     const std::string& help) {
  auto copy = [](const std::string& text, const std::string&) { return text; };
  return addConverted(app, name, target, help, "TEXT", copy);
}

std::shared_ptr<CLI::Formatter> helpFormatter() {
  return std::make_shared<HelpFormatter>();
}

namespace {
// A word (a path, mostly) over this many characters is shortened in an
// error line: a 5000-character path would bury the message.
constexpr std::size_t kLongestWord = 240;
constexpr std::size_t kWordEnds = 100;

std::string shortenLongWords(const std::string& s) {
  std::string out;
  std::size_t start = 0;
  while (start < s.size()) {
    std::size_t end = s.find(' ', start);
    if (end == std::string::npos) end = s.size();
    const std::size_t n = end - start;
    if (n > kLongestWord)
      out += s.substr(start, kWordEnds) + "...(" + std::to_string(n - 2 * kWordEnds) +
             " more characters)..." + s.substr(end - kWordEnds, kWordEnds);
    else
      out += s.substr(start, n);
    if (end < s.size()) out += ' ';
    start = end + 1;
  }
  return out;
}
}  // namespace

std::string oneLine(std::string s) {
  for (char& c : s) {
    if (c == '\n')
      c = ';';
    else if (c == '\r' || c == '\t')
      c = ' ';
  }
  while (!s.empty() && (s.back() == ';' || s.back() == ' ')) s.pop_back();
  return shortenLongWords(s);
}

std::string parseErrorMessage(const CLI::App& app, const CLI::ParseError& e) {
  const CLI::App& cmd = selected(app);
  // An unknown option is named first, even when CLI11 stopped at a missing
  // required option: it is the likelier mistake (a misspelt --board).
  if (const std::vector<std::string> extras = app.remaining(true); !extras.empty()) {
    if (looksLikeOption(extras.front())) return extras.front() + ": unknown option";
    // A bench program prefixes its own name.
    const std::string where = cmd.get_parent() ? cmd.get_name() + ": " : "";
    return where + "unexpected argument '" + extras.front() + "'";
  }
  if (dynamic_cast<const CLI::ArgumentMismatch*>(&e)) {
    // CLI11: "--sigma: 1 required S missing" when the value is missing.
    const std::string what = e.what();
    const std::string name = what.substr(0, what.find(':'));
    const std::string missing = " missing";
    if (cmd.get_option_no_throw(name) && what.size() > missing.size() &&
        what.compare(what.size() - missing.size(), missing.size(), missing) == 0)
      return name + ": option needs a value";
  }
  if (dynamic_cast<const CLI::RequiredError*>(&e)) {
    // CLI11 says "--board is required"; the value's name says what to give.
    for (const CLI::Option* opt : cmd.get_options()) {
      if (opt->get_required() && opt->count() == 0) {
        const std::string type = opt->get_type_name();
        return optionName(*opt) + (type.empty() ? "" : " " + type) + " is required";
      }
    }
  }
  return oneLine(e.what());
}

std::optional<int> parseProgram(CLI::App& app, int argc, char** argv) {
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp&) {
    std::fputs(app.help().c_str(), stdout);
    return 0;
  } catch (const CLI::ParseError& e) {
    std::fprintf(stderr, "%s: error: %s\n\n%s", app.get_name().c_str(), parseErrorMessage(app, e).c_str(),
                 app.help().c_str());
    return 2;
  }
  return std::nullopt;
}

}  // namespace strand::cli
