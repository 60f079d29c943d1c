// Compiler portability: forced inlining, restrict, and the ISA clones of the hot drivers.
#pragma once

#if defined(_MSC_VER) && !defined(__clang__)
#define RNEA_INLINE static __forceinline
#define RNEA_RESTRICT __restrict
#else
#define RNEA_INLINE static inline __attribute__((always_inline))
#define RNEA_RESTRICT __restrict__
#endif

// One build, several ISAs: on x86-64 with GCC or Clang, the drivers are compiled for
// AVX-512F, AVX2 and the baseline, and chosen by CPUID at load time (drivers.cpp).
// Elsewhere (MSVC, ARM) the plain build.
#if (defined(__GNUC__) || defined(__clang__)) && (defined(__x86_64__) || defined(_M_X64)) && \
    !defined(RNEA_NO_ISA_SETS)
#define RNEA_ISA_SETS 1
#else
#define RNEA_ISA_SETS 0
#endif

// A function kept out of line (its own, small, function for the compiler).
#if defined(_MSC_VER) && !defined(__clang__)
#define RNEA_NOINLINE __declspec(noinline)
#else
#define RNEA_NOINLINE __attribute__((noinline))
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

// Before a loop that calls libm: the loop must call the scalar function (Python's), not a
// vector math library's variant (MSVC would substitute one, with other last bits).
#if defined(_MSC_VER) && !defined(__clang__)
#define RNEA_SCALAR_LIBM __pragma(loop(no_vector))
#else
#define RNEA_SCALAR_LIBM
#endif

// Before a fixed-size loop inside a loop over lanes: unrolled in full, so that the loop
// over lanes is straight-line code and vectorises (GCC peels at most 16 iterations).
#if defined(__clang__)
#define RNEA_UNROLL _Pragma("unroll")
#elif defined(__GNUC__)
#define RNEA_UNROLL _Pragma("GCC unroll 64")
#else
#define RNEA_UNROLL
#endif
