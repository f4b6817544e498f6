// strand eval-blur [--json]
#include <cstdio>

#include "strand_host/blur_mode_eval.hpp"
#include "strand_host/commands.hpp"

namespace strand::host {

int cmdEvalBlur(int argc, char** argv) {
  Args args(argc, argv, 2, {}, {"json"});
  const auto rows = evaluateBlurModes();
  if (args.flag("json")) {
    std::printf("%s\n", blurEvalJson(rows).dump(2).c_str());
  } else {
    std::printf(
        "Mean direction error (degrees) on centre-line pixels, 192x144, line width 1.5 px, "
        "Frangi sigma 2.12 with c = auto, cpu backend.\n\n%s",
        blurEvalTable(rows).c_str());
  }
  return 0;
}

}  // namespace strand::host
