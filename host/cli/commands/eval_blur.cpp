// strand eval-blur [--json]
#include <cstdio>

#include "strand/cli/commands.hpp"
#include "strand/eval/blur_mode_eval.hpp"
#include "strand/io/json.hpp"

namespace strand::cli {
namespace {

struct EvalBlurArgs {
  bool json = false;
};

int runEvalBlur(const EvalBlurArgs& args) {
  const auto rows = eval::evaluateBlurModes();
  if (args.json) {
    std::printf("%s\n", io::dumpJson(eval::blurEvalJson(rows), 2).c_str());
  } else {
    std::printf(
        "Mean direction error (degrees) on centre-line pixels, 192x144, line width 1.5 px, "
        "Frangi sigma 2.12 with c = auto, cpu backend.\n\n%s",
        eval::blurEvalTable(rows).c_str());
  }
  return 0;
}

}  // namespace

Command addEvalBlur(CLI::App& strand) {
  CLI::App* app =
      strand.add_subcommand("eval-blur", "direction error of the blur modes on synthetic threads");
  auto args = std::make_shared<EvalBlurArgs>();
  app->add_flag("--json", args->json, "print JSON instead of a table");
  return {app, [args] { return runEvalBlur(*args); }};
}

}  // namespace strand::cli
