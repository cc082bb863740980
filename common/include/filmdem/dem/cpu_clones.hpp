#pragma once
// FILMDEM_CPU_CLONES marks the step's per-chunk passes (the pair loop, the bridges, the sums and
// walls, the kicks and drift, the neighbour search's rows): GCC compiles each for x86-64-v4
// (AVX-512), x86-64-v3 (AVX2, FMA) and the baseline, and the loader picks the newest level the
// processor has (function multiversioning, an ifunc per function; GCC manual, "Common Function
// Attributes", target_clones). The levels give the same bits: the build compiles with
// -ffp-contract=off, so no level fuses a multiplication and an addition into an FMA, and without
// -ffast-math the compiler neither reorders a sum nor vectorises a reduction (bench/bitcheck.sh
// compares a build's results with the baseline's). The wider registers and three-operand forms
// execute 5-17% fewer instructions per pass (docs/performance.md, Levers).
// FILMDEM_CPU_DISPATCH is defined by the build (CMake option of the same name); a build for the
// machine's own instruction set (FILMDEM_NATIVE) or with sanitizers compiles one version.
#if defined(FILMDEM_CPU_DISPATCH) && defined(__GNUC__) && !defined(__clang__) && \
    defined(__x86_64__) && defined(__linux__)
#define FILMDEM_CPU_CLONES \
  __attribute__((target_clones("arch=x86-64-v4", "arch=x86-64-v3", "default")))
#else
#define FILMDEM_CPU_CLONES
#endif
