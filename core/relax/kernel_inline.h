// Inlining and target-clone attributes shared by the relaxation kernel's files (step_kernel.cpp,
// fold_guard.cpp). Internal to core/relax.
#pragma once

// x86-64: the parallel sweeps also exist as an AVX2 clone, chosen at load time (the baseline is
// SSE2). The clone has the same IEEE operations in the same order (the kernel's files are
// compiled without FMA contraction, core/relax/CMakeLists.txt), so both give the same bits; what it saves is instructions: three-operand forms
// instead of register copies. Their helpers are inlined into each clone.
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
#define MW_RELAX_CLONES __attribute__((target_clones("arch=x86-64-v3", "default")))
#define MW_RELAX_INLINE __attribute__((always_inline)) inline
#else
#define MW_RELAX_CLONES
#define MW_RELAX_INLINE inline
#endif
#if defined(__GNUC__)
#define MW_RELAX_LAMBDA_INLINE __attribute__((always_inline))
#else
#define MW_RELAX_LAMBDA_INLINE
#endif
