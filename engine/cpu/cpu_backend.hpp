// The cpu backend: host memory, multi-threaded C++ kernels, and the
// reference the GPU backends are checked against.
#pragma once

#include <functional>
#include <memory>

#include "strand/backend.hpp"

namespace strand::cpu {

DeviceInfo deviceInfo();
std::unique_ptr<Backend> create();

// Host pointer of a buffer made by the cpu backend; throws Internal otherwise.
float* hostData(const Buffer& buffer);

// Runs body(begin, end) over [0, n) split across the worker threads.
void parallelFor(int n, const std::function<void(int, int)>& body);

}  // namespace strand::cpu
