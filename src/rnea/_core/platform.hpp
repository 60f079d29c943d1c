// Compiler portability: forced inlining, restrict, and the ISA clones of the hot drivers.
#pragma once

#if defined(_MSC_VER) && !defined(__clang__)
#define RNEA_INLINE static __forceinline
#define RNEA_RESTRICT __restrict
#else
#define RNEA_INLINE static inline __attribute__((always_inline))
#define RNEA_RESTRICT __restrict__
#endif

// One build, several ISAs: GCC/Clang emit a clone per target and pick one at load time
// (ifunc resolver on CPUID). Elsewhere the plain build.
#if defined(__GNUC__) && defined(__x86_64__) && !defined(__APPLE__) && !defined(_WIN32) && \
    !defined(RNEA_NO_CLONES)
#define RNEA_CLONES __attribute__((target_clones("avx512f", "avx2", "default")))
#define RNEA_HAVE_CLONES 1
#else
#define RNEA_CLONES
#define RNEA_HAVE_CLONES 0
#endif

#if defined(_MSC_VER) && !defined(__clang__)
#define RNEA_INLINE_MEMBER __forceinline
#else
#define RNEA_INLINE_MEMBER inline __attribute__((always_inline))
#endif

// Before a loop over lanes: its iterations touch different lanes only, whatever the
// compiler can prove about the pointers (they are all into one workspace).
#if defined(__clang__)
#define RNEA_LANES _Pragma("clang loop vectorize(assume_safety)")
#elif defined(__GNUC__)
#define RNEA_LANES _Pragma("GCC ivdep")
#else
#define RNEA_LANES
#endif
