// Which directional-blur mode to use: the direction error of no blur, the
// sign-aware blur (Algorithm 1) and the tensor blur on synthetic threads
// with known directions (straight, curved, crossing), at several noise
// levels. `strand eval-blur` prints it; docs/segmentation.md records it.
#pragma once

#include <string>
#include <vector>

#include "strand/io/json.hpp"

namespace strand::eval {

struct BlurEvalRow {
  std::string scene;
  double noise = 0;
  std::string region;  // "centre line", "near crossing", "away from crossing"
  std::string method;  // "none", "sign s=1", "tensor s=2", ...
  double meanErrDeg = 0, p90ErrDeg = 0;
  int pixels = 0;
};

std::vector<BlurEvalRow> evaluateBlurModes();
std::string blurEvalTable(const std::vector<BlurEvalRow>& rows);
io::Json blurEvalJson(const std::vector<BlurEvalRow>& rows);

}  // namespace strand::eval
