#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/partitioner.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <thread>

#include "cpu/cpu_backend.hpp"

namespace strand::cpu {
namespace {

int hardwareThreads() {
  return static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
}

// oneTBB's workers live as long as the process: no thread is created per
// call, which matters for stages of a few milliseconds (Frangi at 640x480).
tbb::task_arena& arena() {
  static tbb::task_arena a(hardwareThreads());
  return a;
}

}  // namespace

// One contiguous chunk of rows per worker (static partitioner), as the
// std::thread version did: each thread keeps its rows' neighbours in cache.
// An earlier trial with tbb's default (auto) partitioner made the blur 29%
// slower, from the finer, scattered chunks. TBB rethrows a body's exception
// here.
void parallelFor(int n, const std::function<void(int, int)>& body) {
  if (n <= 0) return;
  const int workers = std::min(hardwareThreads(), std::max(1, n / 8));
  if (workers == 1) {
    body(0, n);
    return;
  }
  const int chunk = (n + workers - 1) / workers;
  arena().execute([&] {
    tbb::parallel_for(
        tbb::blocked_range<int>(0, workers, 1),
        [&](const tbb::blocked_range<int>& r) {
          for (int w = r.begin(); w < r.end(); ++w) {
            const int b = w * chunk, e = std::min(n, b + chunk);
            if (b < e) body(b, e);
          }
        },
        tbb::static_partitioner());
  });
}

}  // namespace strand::cpu
