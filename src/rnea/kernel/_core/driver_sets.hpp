// What the drivers of one instruction set (driver_sets.cpp, compiled once per set) share
// with the dispatch over the sets (drivers.cpp): the scratch of the CRBA and the ABA, the
// calls on table columns, and each set's entry points (namespace isa_SET).
#pragma once

#include <cstdint>
#include <cstring>
#include <vector>

#include "algorithms.hpp"
#include "drivers.hpp"
#include "lanes.hpp"

namespace rnea {

// Scratch of one thread for the CRBA, the ABA and the simulation; Ms (nv * nv, lanes)
// the CRBA's lane-major M of a block: LANES lanes where M is small (LANES_M entries);
// M_LANES lanes at a time where LANES rows of M, nv^2 doubles apart, would start in few
// of an L1 cache's 64 sets of 64-byte lines (rows 4 KiB apart meet in one: 32 joints' M
// is 8 KiB), whose stores then push each other out; else none (rows written directly).
constexpr int LANES_M = 144;
constexpr int M_LANES = 8;
inline bool m_rows_meet(int nv) {
    const int64_t stride = int64_t(nv) * nv * 8;
    bool seen[64] = {};
    int sets = 0;
    for (int r = 0; r < LANES; ++r) {
        const int64_t set = (r * stride / 64) % 64;
        sets += !seen[set];
        seen[set] = true;
    }
    return sets < 16;
}
struct Scratch {
    AlgoWork A;
    int lanes_m;  // Ms's lanes
    std::vector<double> mem;
    double* Ms;  // nullptr: rows written directly
    Scratch(int n, int nv)
        : A(n), lanes_m(nv * nv <= LANES_M ? LANES : m_rows_meet(nv) ? M_LANES : 0),
          mem(lanes_m ? size_t(nv) * nv * lanes_m + ALIGN_SPARE : 0),
          Ms(mem.empty() ? nullptr : cache_aligned(mem.data())) {}
};

// A call on table columns (newton_euler_columns).
struct ColumnCall {
    const Chain& m;
    const Columns& cols;
    const double* vdot0;
    const double* g;
    double* tau;
    int64_t rs, cs;
};

// A thread's scan of its columns over a span: per column SCAN running maxima of the bits
// of |x| side by side (integer maxima, which vectorise: the bits of a non-negative double
// order as its value, an infinity's above every finite value's and a NaN's above those);
// reduced once at the span's end.
constexpr int SCAN = 8;
constexpr uint64_t ABS_BITS = 0x7fffffffffffffffULL, INF_BITS = 0x7ff0000000000000ULL;
struct ColumnScan {
    std::vector<uint64_t> pk;
    explicit ColumnScan(int count) : pk(size_t(count) * SCAN, 0) {}
    // Lanes x[0..nl-1] of column c.
    RNEA_INLINE_MEMBER void add(int c, const double* x, int nl) {
        uint64_t* p = pk.data() + size_t(c) * SCAN;
        uint64_t m[SCAN];
        for (int k = 0; k < SCAN; ++k) m[k] = p[k];
        int r = 0;
        for (; r + SCAN <= nl; r += SCAN)
            for (int k = 0; k < SCAN; ++k) {
                uint64_t u;
                std::memcpy(&u, x + r + k, 8);
                u &= ABS_BITS;
                m[k] = u > m[k] ? u : m[k];
            }
        for (int k = 0; r < nl; ++r, ++k) {
            uint64_t u;
            std::memcpy(&u, x + r, 8);
            u &= ABS_BITS;
            m[k] = u > m[k] ? u : m[k];
        }
        for (int k = 0; k < SCAN; ++k) p[k] = m[k];
    }
};

// The entry points of instruction set SET: the bodies of driver_sets.cpp over rows lo..hi-1
// (span: through lanes, nullptr for the set's own exact recursion).
#define RNEA_DRIVER_DECLS(SET, ATTR)                                                         \
    namespace isa_##SET {                                                                     \
    ATTR void span(NeLanes lanes, const Rows& a, double* tau, bool dump, double* T,          \
                   double* V, double* Vd, double* F, int64_t lo, int64_t hi, Workspace& W,   \
                   double* own);                                                             \
    ATTR void mass_matrix(const Rows& a, const double* armature, double* Mq, int64_t lo,     \
                          int64_t hi, Scratch& S);                                           \
    ATTR void forward(const Rows& a, const JointTerms& jt, double* qdd, uint8_t* ok,         \
                      int64_t lo, int64_t hi, Scratch& S);                                   \
    ATTR SimResult simulate(const Rows& a, const JointTerms& jt, const double* t, double dt,  \
                            double* pose, double* twist, double* q, double* qd, double* qdd, \
                            Scratch& S);                                                     \
    ATTR void ball_sincos(const CoordMap& c, const double* q, int64_t N, double* S,          \
                          double* C);                                                        \
    ATTR void columns_span(const ColumnCall& a, int64_t lo, int64_t hi, Workspace& W,        \
                           ColumnScan& scan);                                                \
    ATTR void gather_span(const Columns& cols, double* out, int64_t lo, int64_t hi,          \
                          ColumnScan& scan);                                                 \
    ATTR void mass_columns(const Chain& m, const Columns& cols, const double* armature,      \
                           double* M, int64_t rs, int64_t cs, int64_t lo, int64_t hi,        \
                           Scratch& S, ColumnScan& scan);                                    \
    ATTR void forward_columns(const Chain& m, const Columns& cols, const JointTerms& jt,      \
                              const double* vdot0, const double* g, double* out, int64_t rs, \
                              int64_t cs, uint8_t* ok, int64_t lo, int64_t hi, Scratch& S,   \
                              ColumnScan& scan);                                             \
    }
RNEA_FOR_ISAS(RNEA_DRIVER_DECLS)
#undef RNEA_DRIVER_DECLS

}  // namespace rnea
