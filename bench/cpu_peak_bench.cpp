// strand_cpu_peak_bench: this machine's per-core float peak and memory
// bandwidth, for the roofline note in docs/segmentation.md. Timed in thread
// CPU time (CLOCK_THREAD_CPUTIME_ID), so a loaded, shared machine still
// gives what one core does while it runs. Prints one JSON object.
//   mul_add: independent AVX-512 (or AVX2) multiplies and adds, separately
//            rounded like the cpu Frangi kernels (-ffp-contract=off);
//   fma:     the same with fused multiply-adds (2 flops each);
//   triad:   a[i] = b[i] + s * c[i] over 3 x 32 MB (stream-like), bytes
//            read + written per second.
#include <immintrin.h>
#include <time.h>

#include <cstdio>
#include <vector>

namespace {

double threadSeconds() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

constexpr int kChains = 16;        // independent accumulators: hides the 3-4 cycle latency
constexpr long kIters = 20000000;  // per chain

// Returns flops per second; fused counts 2 per lane.
__attribute__((target("avx512f"))) double peak512(bool fused) {
  __m512 acc[kChains];
  for (int k = 0; k < kChains; ++k) acc[k] = _mm512_set1_ps(1.0f + 0.001f * static_cast<float>(k));
  const __m512 m = _mm512_set1_ps(0.999999f), a = _mm512_set1_ps(1e-7f);
  const double t0 = threadSeconds();
  for (long i = 0; i < kIters; ++i) {
    for (int k = 0; k < kChains; k += 2) {
      if (fused) {
        acc[k] = _mm512_fmadd_ps(acc[k], m, a);
        acc[k + 1] = _mm512_fmadd_ps(acc[k + 1], m, a);
      } else {
        acc[k] = _mm512_mul_ps(acc[k], m);
        acc[k + 1] = _mm512_add_ps(acc[k + 1], a);
      }
    }
    __asm__ volatile("" : "+v"(acc[0]), "+v"(acc[1]));  // keep the loop
  }
  const double dt = threadSeconds() - t0;
  float sink = 0.0f;
  alignas(64) float lanes[16];
  for (int k = 0; k < kChains; ++k) {
    _mm512_store_ps(lanes, acc[k]);
    for (float v : lanes) sink += v;
  }
  std::fprintf(stderr, "(sink %g)\n", static_cast<double>(sink));
  return static_cast<double>(kIters) * kChains * 16 * (fused ? 2 : 1) / dt;
}

__attribute__((target("avx2,fma"))) double peak256(bool fused) {
  __m256 acc[kChains];
  for (int k = 0; k < kChains; ++k) acc[k] = _mm256_set1_ps(1.0f + 0.001f * static_cast<float>(k));
  const __m256 m = _mm256_set1_ps(0.999999f), a = _mm256_set1_ps(1e-7f);
  const double t0 = threadSeconds();
  for (long i = 0; i < kIters; ++i) {
    for (int k = 0; k < kChains; k += 2) {
      if (fused) {
        acc[k] = _mm256_fmadd_ps(acc[k], m, a);
        acc[k + 1] = _mm256_fmadd_ps(acc[k + 1], m, a);
      } else {
        acc[k] = _mm256_mul_ps(acc[k], m);
        acc[k + 1] = _mm256_add_ps(acc[k + 1], a);
      }
    }
    __asm__ volatile("" : "+x"(acc[0]), "+x"(acc[1]));
  }
  const double dt = threadSeconds() - t0;
  float sink = 0.0f;
  alignas(32) float lanes[8];
  for (int k = 0; k < kChains; ++k) {
    _mm256_store_ps(lanes, acc[k]);
    for (float v : lanes) sink += v;
  }
  std::fprintf(stderr, "(sink %g)\n", static_cast<double>(sink));
  return static_cast<double>(kIters) * kChains * 8 * (fused ? 2 : 1) / dt;
}

double triadBytesPerSecond() {
  const std::size_t n = 8u << 20;  // 32 MB per array: far beyond the caches
  std::vector<float> a(n, 0.0f), b(n, 1.0f), c(n, 2.0f);
  const float s = 0.5f;
  constexpr int kReps = 10;
  const double t0 = threadSeconds();
  for (int rep = 0; rep < kReps; ++rep) {
    for (std::size_t i = 0; i < n; ++i) a[i] = b[i] + s * c[i];
    __asm__ volatile("" : : "r"(a.data()) : "memory");
  }
  const double dt = threadSeconds() - t0;
  return static_cast<double>(kReps) * 3.0 * n * sizeof(float) / dt;
}

}  // namespace

int main() {
  const bool avx512 = __builtin_cpu_supports("avx512f");
  const double mulAdd = avx512 ? peak512(false) : peak256(false);
  const double fma = avx512 ? peak512(true) : peak256(true);
  const double triad = triadBytesPerSecond();
  std::printf(
      "{\"isa\": \"%s\", \"per_core_mul_add_gflops\": %.1f, \"per_core_fma_gflops\": %.1f, "
      "\"per_core_triad_gbytes_per_s\": %.1f}\n",
      avx512 ? "avx512" : "avx2", mulAdd / 1e9, fma / 1e9, triad / 1e9);
}
