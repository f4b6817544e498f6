// Function multiversioning for the cpu kernels' hot loops: GCC compiles the
// marked functions for x86-64-v4 (AVX-512), for AVX2 and for the baseline
// ISA, and picks one at load time (ifunc, from cpuid), so one binary uses
// 512-bit vectors where the CPU has them and still runs on old ones. FMA
// (part of x86-64-v4) is not used: products stay separately rounded
// (-ffp-contract=off), exactly like the GPU twins (FP_CONTRACT OFF).
#pragma once

#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__) && !defined(__SANITIZE_ADDRESS__)
#define STRAND_CPU_HOT __attribute__((target_clones("arch=x86-64-v4", "avx2", "default")))
#else
#define STRAND_CPU_HOT
#endif
