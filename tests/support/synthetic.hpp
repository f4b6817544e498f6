// The tests use the host library's synthetic line renderer.
#pragma once

#include "strand_host/synthetic_lines.hpp"

namespace strand::test {

using host::addNoise;
using host::LineSpec;
using host::renderCircle;
using host::renderLines;

}  // namespace strand::test
