// Orientation helpers for direction tests.
#pragma once

#include "strand_host/orientation.hpp"

namespace strand::test {

constexpr double kPi = 3.14159265358979323846;
using host::orientationErrorDeg;

}  // namespace strand::test
