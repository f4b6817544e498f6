#include <algorithm>
#include <exception>
#include <thread>
#include <vector>

#include "cpu/cpu_backend.hpp"

namespace strand::cpu {

// Fresh threads per call, not oneTBB (which optical_flow.cpp uses): on the
// 2-core build VM, 60 interleaved runs at load 2.7-6, a tbb::parallel_for
// here made Frangi 12% faster (36.6 -> 32.6 ms) but the directional blur 29%
// slower (9.6 -> 12.3 ms), and the rule for the switch was "no slower".
void parallelFor(int n, const std::function<void(int, int)>& body) {
  if (n <= 0) return;
  const int hw = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  const int workers = std::min(hw, std::max(1, n / 8));
  if (workers == 1) {
    body(0, n);
    return;
  }
  std::vector<std::thread> threads;
  std::vector<std::exception_ptr> errors(static_cast<std::size_t>(workers));
  const int chunk = (n + workers - 1) / workers;
  for (int w = 0; w < workers; ++w) {
    const int b = w * chunk, e = std::min(n, b + chunk);
    if (b >= e) break;
    threads.emplace_back([&, w, b, e] {
      try {
        body(b, e);
      } catch (...) {
        errors[static_cast<std::size_t>(w)] = std::current_exception();
      }
    });
  }
  for (auto& t : threads) t.join();
  for (auto& err : errors) {
    if (err) std::rethrow_exception(err);
  }
}

}  // namespace strand::cpu
