// The CLI11 glue shared by `strand` and the bench programs: strict numbers,
// the help layout and CLI11's parse errors as one-line messages.
#pragma once

#include <CLI/CLI.hpp>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace strand::cli {

// The whole text must be a finite number (an integer in [-1e9, 1e9]):
// "1.5x", "nan", "inf" and "" throw InvalidArgument naming `what`.
float parseFloat(const std::string& text, const std::string& what);
int parseInt(const std::string& text, const std::string& what);
std::vector<float> parseFloatList(const std::string& text, const std::string& what);
// "640x480" -> {640, 480}
std::pair<int, int> parseSize(const std::string& text);

// Options whose value goes through parseFloat / parseInt instead of CLI11's
// own conversion, which takes "nan", "inf" and octal or hex integers. A
// plain target's value before parsing is the default --help shows; an
// optional target stays empty when the option is not given. Doubles are
// parsed as float, as they always were.
CLI::Option* addFloat(CLI::App& app, const std::string& name, float& target, const std::string& help);
CLI::Option* addFloat(CLI::App& app, const std::string& name, double& target, const std::string& help);
CLI::Option* addFloat(CLI::App& app, const std::string& name, std::optional<float>& target,
                      const std::string& help);
CLI::Option* addInt(CLI::App& app, const std::string& name, int& target, const std::string& help);
CLI::Option* addInt(CLI::App& app, const std::string& name, std::optional<int>& target,
                    const std::string& help);
CLI::Option* addText(CLI::App& app, const std::string& name, std::string& target, const std::string& help);
CLI::Option* addText(CLI::App& app, const std::string& name, std::optional<std::string>& target,
                     const std::string& help);

// The help layout: positionals without brackets (each command checks their
// count itself) and the command list with each command's required options
// and positionals.
std::shared_ptr<CLI::Formatter> helpFormatter();

// A message as one line: newlines become ';', trailing ones are dropped.
std::string oneLine(std::string s);

// A CLI11 parse error as one line naming the problem, e.g.
// "--frobnicate: unknown option" or "--board WxH is required".
std::string parseErrorMessage(const CLI::App& app, const CLI::ParseError& e);

// Parses a bench program's command line. Returns the exit code to end with
// (0 after --help; 2 after a parse error, printed as "PROGRAM: error: ..."
// followed by the options), or nullopt to go on.
std::optional<int> parseProgram(CLI::App& app, int argc, char** argv);

}  // namespace strand::cli
