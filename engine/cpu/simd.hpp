// Function multiversioning for the cpu kernels' hot loops: GCC compiles the
// marked functions for AVX2 and for the baseline ISA and picks one at load
// time (ifunc), so one binary is fast on new CPUs and still runs on old
// ones. Only "avx2" is named, not FMA: products stay separately rounded
// (-ffp-contract=off), exactly like the GPU twins (FP_CONTRACT OFF).
#pragma once

#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__) && !defined(__SANITIZE_ADDRESS__)
#define STRAND_CPU_HOT __attribute__((target_clones("avx2", "default")))
#else
#define STRAND_CPU_HOT
#endif
