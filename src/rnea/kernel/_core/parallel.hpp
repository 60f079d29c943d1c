// The one way the drivers split rows over threads, and the one table of instruction sets
// the drivers are compiled for.
#pragma once

#include <algorithm>
#include <atomic>
#include <cstdint>
#include <thread>
#include <vector>

#include "platform.hpp"
#include "spatial.hpp"

namespace rnea {

// Rows per block, at most max_rows; fewer (whole lanes) when the call has too few rows to
// give each thread several blocks.
inline int64_t block_rows(int64_t N, int threads, int64_t max_rows) {
    const int64_t want = (N + 4 * int64_t(threads) - 1) / (4 * int64_t(threads));
    const int64_t lanes = (want + LANES - 1) / LANES * LANES;
    return std::max<int64_t>(LANES, std::min(max_rows, lanes));
}

// work(k, lo, hi) for blocks [lo, hi) of rows 0..N-1 of block_rows(N, threads, max_rows)
// rows each, on at most `threads` threads (k = 0 the calling thread; a thread's k is its
// workspace). Blocks are handed out one at a time, so that a thread slowed down (another
// process on its core, the reader thread of a streaming job) does not hold up the
// others. Every row's result is the same whichever thread and block computes it.
template <class Work>
void parallel_blocks(int64_t N, int threads, int64_t max_rows, Work work) {
    if (N <= 0) return;
    const int64_t rows = block_rows(N, threads, max_rows);
    const int64_t blocks = (N + rows - 1) / rows;
    threads = int(std::max<int64_t>(1, std::min<int64_t>(threads, blocks)));
    std::atomic<int64_t> next{0};
    auto run = [&](int k) {
        for (int64_t b; (b = next.fetch_add(1)) < blocks;)
            work(k, b * rows, std::min(N, (b + 1) * rows));
    };
    std::vector<std::thread> pool;
    pool.reserve(size_t(threads - 1));
    for (int k = 1; k < threads; ++k) pool.emplace_back(run, k);
    run(0);
    for (auto& th : pool) th.join();
}

// The instruction sets every driver is built for, X(name, attribute) each: on x86-64
// with GCC or Clang, AVX-512F, AVX2 and the baseline, chosen by CPUID when the module
// loads (isa_index()); elsewhere (MSVC, ARM) the baseline alone. Index 0 is the baseline.
// RNEA_ISA_k(X) is set k alone (empty where the build has no set k).
#define RNEA_ISA_0(X) X(default, )
#if RNEA_ISA_SETS
#define RNEA_ISA_1(X) X(avx2, __attribute__((target("avx2"))))
#define RNEA_ISA_2(X) X(avx512f, __attribute__((target("avx512f"))))
#else
#define RNEA_ISA_1(X)
#define RNEA_ISA_2(X)
#endif
#define RNEA_FOR_ISAS(X) RNEA_ISA_0(X) RNEA_ISA_1(X) RNEA_ISA_2(X)

// The recursion's fused multiply-add builds of sets 1 and 2 (lanes.cpp compiled with
// contractions on), which inverse dynamics runs only when a call asks (Rows::fma): never
// chosen by default, as their last bits differ from the exact sets'.
#if RNEA_ISA_SETS
#define RNEA_ISA_3(X) X(avx2_fma, __attribute__((target("avx2,fma"))))
#define RNEA_ISA_4(X) X(avx512f_fma, __attribute__((target("avx512f"))))
#else
#define RNEA_ISA_3(X)
#define RNEA_ISA_4(X)
#endif

// In a source compiled once per set (RNEA_ISA = 0, 1, 2: rnea_isa_sources in
// CMakeLists.txt), X of that set alone: the sets' copies of the heavy code then compile
// side by side.
#define RNEA_ISA_JOIN(a, b) RNEA_ISA_JOIN2(a, b)
#define RNEA_ISA_JOIN2(a, b) a##b
#define RNEA_FOR_THIS_ISA(X) RNEA_ISA_JOIN(RNEA_ISA_, RNEA_ISA)(X)

// The index into RNEA_FOR_ISAS of the set the drivers run with (drivers.cpp).
int isa_index();

}  // namespace rnea
