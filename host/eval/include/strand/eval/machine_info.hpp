// Facts about the machine a benchmark ran on, for its report: other work on
// the machine skews every number, so each report carries the load.
#pragma once

#include <string>

namespace strand::eval {

std::string loadAverage();  // the 1-minute load average from /proc/loadavg, "?" if unknown
std::string cpuModel();     // "model name" from /proc/cpuinfo, "unknown cpu" if absent

}  // namespace strand::eval
