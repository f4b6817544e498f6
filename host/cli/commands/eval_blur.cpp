// strand eval-blur [--json]
#include <cstdio>

#include "strand/cli/commands.hpp"
#include "strand/eval/blur_mode_eval.hpp"
#include "strand/io/json.hpp"

namespace strand::cli {

int cmdEvalBlur(int argc, char** argv) {
  Args args(argc, argv, 2, {}, {"json"});
  const auto rows = eval::evaluateBlurModes();
  if (args.flag("json")) {
    std::printf("%s\n", io::dumpJson(eval::blurEvalJson(rows), 2).c_str());
  } else {
    std::printf(
        "Mean direction error (degrees) on centre-line pixels, 192x144, line width 1.5 px, "
        "Frangi sigma 2.12 with c = auto, cpu backend.\n\n%s",
        eval::blurEvalTable(rows).c_str());
  }
  return 0;
}

}  // namespace strand::cli
