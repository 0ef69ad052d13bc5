// The hot kernels' compiler attributes, with the compiler checks in one place. Each macro is
// empty (or plain `inline`) where the compiler lacks the feature, so the code stays portable C++.
#pragma once

// Forced inlining. Used where the inliner's choice measurably cost speed, and for the helpers of
// a target-cloned function: they must be compiled into each clone, not called out of line from
// it. MW_ALWAYS_INLINE_LAMBDA goes after a lambda's parameter list.
#if defined(__GNUC__)
#define MW_ALWAYS_INLINE __attribute__((always_inline)) inline
#define MW_ALWAYS_INLINE_LAMBDA __attribute__((always_inline))
#else
#define MW_ALWAYS_INLINE inline
#define MW_ALWAYS_INLINE_LAMBDA
#endif

// x86-64 with GCC: an AVX2 + FMA (x86-64-v3) clone of the function beside the baseline (SSE2)
// one, chosen once at load time by the dynamic loader's ifunc. clang is left out: its
// target_clones spelling and resolver differ, and the baseline is what it builds. A clone gives
// the baseline's bits only where its file is compiled without FMA contraction (core/relax's
// kernel files are: core/relax/CMakeLists.txt).
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
#define MW_HAVE_KERNEL_CLONES 1
#define MW_KERNEL_CLONES __attribute__((target_clones("arch=x86-64-v3", "default")))
#else
#define MW_KERNEL_CLONES
#endif

// Hand-written AVX paths in a baseline build: the function is compiled for AVX and must only be
// called after cpu_has_avx() (core/base/cpu_features.h) said yes. MW_TARGET_AVX_INLINE is for the
// small helpers of such a path, inlined into their AVX caller. The AVX code itself is guarded
// by `#if defined(MW_HAVE_TARGET_AVX)`.
#if defined(__x86_64__) && defined(__GNUC__)
#define MW_HAVE_TARGET_AVX 1
#define MW_TARGET_AVX __attribute__((target("avx")))
#define MW_TARGET_AVX_INLINE __attribute__((target("avx"), always_inline)) inline
#endif

// Before a loop whose iterations carry no dependences (the quality kernel's lane loops). GCC
// only: clang's vectorize(enable) turns into an error where the loop cannot vectorise, as under
// the sanitizers.
#if defined(__GNUC__) && !defined(__clang__)
#define MW_IVDEP _Pragma("GCC ivdep")
#else
#define MW_IVDEP
#endif
