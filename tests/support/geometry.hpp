// Orientation helpers for direction tests.
#pragma once

#include "strand/eval/orientation.hpp"

namespace strand::test {

constexpr double kPi = 3.14159265358979323846;
using eval::orientationErrorDeg;

}  // namespace strand::test
