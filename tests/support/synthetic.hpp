// The tests use the host library's synthetic line renderer.
#pragma once

#include "strand/eval/synthetic_lines.hpp"

namespace strand::test {

using eval::addNoise;
using eval::LineSpec;
using eval::renderCircle;
using eval::renderLines;

}  // namespace strand::test
