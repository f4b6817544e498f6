#include "strand/cli/cli.hpp"

#include <algorithm>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <string>
#include <vector>

#include "strand/cli/app.hpp"
#include "strand/cli/commands.hpp"
#include "strand/error.hpp"
#include "strand/version.hpp"

namespace strand::cli {

int runCli(int argc, char** argv) {
  try {
    CLI::App app("Strand: thin-structure segmentation, optical flow and stereo on Vulkan, OpenCL and the cpu",
                 "strand");
    // Set before the subcommands are added: they inherit all three.
    app.formatter(helpFormatter());
    app.set_version_flag("--version", std::string("strand ") + strand::version(),
                         "print the version and exit");
    app.footer("exit codes: 0 ok, 2 bad input (one-line error), 1 internal failure");
    // A repeated option takes its last value, as it always did.
    app.option_defaults()->multi_option_policy(CLI::MultiOptionPolicy::TakeLast);
    // Exactly one command; after it, a word such as "info" is a positional.
    app.require_subcommand(1);
    const std::vector<Command> commands{
        addInfo(app),        addFrangi(app),          addBench(app),           addDemo(app),
        addEvalBlur(app),    addCalibrateStereo(app), addCalibrateMirror(app), addFlow(app),
        addEvalFlow(app),    addEvalFrangi(app),      addMotionSegment(app),   addRectify(app),
        addTriangulate(app), addSynthThread(app),     addSynthNeedle(app),     addValidate(app),
        addEvalNeedle(app),  addCalibrateNeedle(app), addTrackNeedle(app),     addTrackThread(app),
        addEvalThread(app)};
    for (const Command& c : commands) c.app->group("Commands");

    const std::string first = argc < 2 ? "" : argv[1];
    if (first == "--version") {
      std::printf("strand %s\n", strand::version());
      return 0;
    }
    if (argc < 2 || first == "--help" || first == "-h" || first == "help") {
      std::fputs(app.help().c_str(), argc < 2 ? stderr : stdout);
      return argc < 2 ? 2 : 0;
    }
    const auto chosen = std::find_if(commands.begin(), commands.end(),
                                     [&](const Command& c) { return c.app->get_name() == first; });
    if (chosen == commands.end()) {
      std::fprintf(stderr, "strand: error: unknown command '%s' (try strand --help)\n", first.c_str());
      return 2;
    }
    try {
      app.parse(argc, argv);
    } catch (const CLI::CallForHelp&) {
      std::fputs(app.help().c_str(), stdout);  // the chosen command's help
      return 0;
    } catch (const CLI::ParseError& e) {
      std::fprintf(stderr, "strand: error: %s\n", parseErrorMessage(app, e).c_str());
      return 2;
    }
    return chosen->run();
  } catch (const Error& e) {
    // Also the bad numbers, which parseFloat/parseInt reject during parse().
    std::fprintf(stderr, "strand: error: %s\n", oneLine(e.what()).c_str());
    const bool internal = e.code() == ErrorCode::Internal || e.code() == ErrorCode::DeviceFailure ||
                          e.code() == ErrorCode::CompileFailure;
    return internal ? 1 : 2;
  } catch (const std::filesystem::filesystem_error& e) {
    // A path the user gave that cannot be examined (a symlink loop, a name
    // too long, no permission): bad input, like an Io error.
    const std::string path = e.path1().empty() ? "" : e.path1().string() + ": ";
    std::fprintf(stderr, "strand: error: %s\n", oneLine(path + e.code().message()).c_str());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "strand: internal error: %s\n", oneLine(e.what()).c_str());
    return 1;
  }
}

}  // namespace strand::cli
