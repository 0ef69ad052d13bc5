// What the CPU running us can do, asked once (x86-64 with GCC or clang; false elsewhere). The
// kernels with hand-written AVX paths choose them at run time with these, so one binary runs
// on the baseline x86-64 and uses wider vectors where they exist.
#pragma once

namespace mw {

#if defined(__x86_64__) && defined(__GNUC__)
// __builtin_cpu_init first: a namespace-scope initialiser may run before libgcc's own CPU
// probe (static initialisation order), and __builtin_cpu_supports then answers false.
inline bool cpu_has_avx() {
  static const bool yes = [] {
    __builtin_cpu_init();
    return __builtin_cpu_supports("avx") != 0;
  }();
  return yes;
}
#else
inline bool cpu_has_avx() { return false; }
#endif

}  // namespace mw
