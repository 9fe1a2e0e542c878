// Runtime CPU feature checks for the few hand-vectorised kernels (internal header).
#pragma once

#if defined(__x86_64__) && defined(__GNUC__)
#define EF_HAVE_AVX2_PATH 1
#endif

namespace edgeflight::edgeflow::detail {

#if defined(EF_HAVE_AVX2_PATH)
// Cached after the first call (function-local static: thread-safe, no allocation).
inline bool cpu_has_avx2_fma() {
  static const bool has = __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
  return has;
}
#endif

}  // namespace edgeflight::edgeflow::detail
