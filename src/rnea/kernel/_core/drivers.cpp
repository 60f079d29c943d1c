// The drivers of drivers.hpp: each instruction set's entry points (driver_sets.cpp) in a
// table, the best set the CPU runs chosen once, when the module loads; the rows split over
// threads.
#include "driver_sets.hpp"

#include <algorithm>
#include <cstring>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

namespace rnea {

namespace {

// Rows per block handed to a thread, at most.
constexpr int64_t BLOCK_ROWS = 4096;

// The entry points of one instruction set, and the table of them (RNEA_FOR_ISAS' order).
struct Drivers {
    const char* name;
    void (*span)(NeLanes, const Rows&, double*, bool, double*, double*, double*, double*,
                 int64_t, int64_t, Workspace&, double*);
    void (*mass_matrix)(const Rows&, const double*, double*, int64_t, int64_t, Scratch&);
    void (*forward)(const Rows&, const JointTerms&, double*, uint8_t*, int64_t, int64_t,
                    Scratch&);
    SimResult (*simulate)(const Rows&, const JointTerms&, const double*, double, double*,
                          double*, double*, double*, double*, Scratch&);
    void (*ball_sincos)(const CoordMap&, const double*, int64_t, double*, double*);
};

#define RNEA_DRIVERS_ENTRY(SET, ATTR)                                                  \
    Drivers{#SET, isa_##SET::span, isa_##SET::mass_matrix, isa_##SET::forward,          \
            isa_##SET::simulate, isa_##SET::ball_sincos},
const Drivers TABLE[] = {RNEA_FOR_ISAS(RNEA_DRIVERS_ENTRY)};
#undef RNEA_DRIVERS_ENTRY
constexpr int ISAS = int(sizeof(TABLE) / sizeof(TABLE[0]));


// Whether this CPU (and its OS: the checks include the saved register state) runs set i.
bool cpu_runs(int i) {
    const std::string name = TABLE[i].name;
    if (name == "default") return true;
#if RNEA_ISA_SETS
    __builtin_cpu_init();
    if (name == "avx2") return __builtin_cpu_supports("avx2");
    if (name == "avx512f") return __builtin_cpu_supports("avx512f");
#endif
    return false;
}

int best_isa() {
    for (int i = ISAS - 1; i > 0; --i)
        if (cpu_runs(i)) return i;
    return 0;
}

int active = best_isa();

}  // namespace

int isa_index() { return active; }

namespace {
struct FmaBuild {
    const char* name;
    NeLanes lanes;
};
FmaBuild fma_build() {
#if RNEA_ISA_SETS
    const std::string name = TABLE[active].name;
    if (name == "avx512f") return {"avx512f_fma", newton_euler_lanes_avx512f_fma};
    __builtin_cpu_init();
    if (name == "avx2" && __builtin_cpu_supports("fma"))
        return {"avx2_fma", newton_euler_lanes_avx2_fma};
#endif
    return {"", nullptr};
}
}  // namespace

NeLanes fma_lanes() { return fma_build().lanes; }

const char* fma_isa() { return fma_build().name; }

void newton_euler(const Rows& a, double* tau, bool dump, double* T, double* V, double* Vd,
                  double* F, int threads, Workspaces& ws, double* own) {
    const Drivers& d = TABLE[active];
    const NeLanes lanes = a.fma ? fma_lanes() : nullptr;
    parallel_blocks(
        a.N, threads, BLOCK_ROWS, ws.rnea, [&] { return std::make_shared<Workspace>(a.m.n); },
        [&](Workspace& W, int64_t lo, int64_t hi) {
            d.span(lanes, a, tau, dump, T, V, Vd, F, lo, hi, W, own);
        });
}

void ball_sincos(const CoordMap& c, const double* q, int64_t N, double* S, double* C) {
    TABLE[active].ball_sincos(c, q, N, S, C);
}

void mass_matrix(const Rows& a, const double* armature, double* Mq, int threads,
                 Workspaces& ws) {
    const Drivers& d = TABLE[active];
    parallel_blocks(
        a.N, threads, BLOCK_ROWS, ws.algo, [&] { return std::make_shared<Scratch>(a.m.n, a.nv()); },
        [&](Scratch& S, int64_t lo, int64_t hi) { d.mass_matrix(a, armature, Mq, lo, hi, S); });
}

void forward_dynamics(const Rows& a, const JointTerms& jt, double* qdd, uint8_t* ok,
                      int threads, Workspaces& ws) {
    const Drivers& d = TABLE[active];
    parallel_blocks(
        a.N, threads, BLOCK_ROWS, ws.algo, [&] { return std::make_shared<Scratch>(a.m.n, a.nv()); },
        [&](Scratch& S, int64_t lo, int64_t hi) { d.forward(a, jt, qdd, ok, lo, hi, S); });
}

SimResult simulate(const Rows& a, const JointTerms& jt, const double* t, double dt,
                   double* pose, double* twist, double* q, double* qd, double* qdd,
                   Workspaces& ws) {
    std::shared_ptr<Scratch> S = ws.algo.take([&] { return std::make_shared<Scratch>(a.m.n, a.nv()); });
    const SimResult res = TABLE[active].simulate(a, jt, t, dt, pose, twist, q, qd, qdd, *S);
    ws.algo.give(std::move(S));
    return res;
}

const char* isa() { return TABLE[active].name; }

std::vector<std::string> isas() {
    std::vector<std::string> out;
    for (int i = 0; i < ISAS; ++i)
        if (cpu_runs(i)) out.push_back(TABLE[i].name);
    return out;
}

bool use_isa(const std::string& name) {
    for (int i = 0; i < ISAS; ++i)
        if (name == TABLE[i].name && cpu_runs(i)) {
            active = i;
            return true;
        }
    return false;
}

namespace {

struct ColumnDrivers {
    void (*span)(const ColumnCall&, int64_t, int64_t, Workspace&, ColumnScan&);
    void (*gather)(const Columns&, double*, int64_t, int64_t, ColumnScan&);
    void (*mass)(const Chain&, const Columns&, const double*, double*, int64_t, int64_t, int64_t,
                 int64_t, Scratch&, ColumnScan&);
    void (*forward)(const Chain&, const Columns&, const JointTerms&, const double*, const double*,
                    double*, int64_t, int64_t, uint8_t*, int64_t, int64_t, Scratch&,
                    ColumnScan&);
};
#define RNEA_COLUMN_ENTRY(SET, ATTR)                                                     \
    ColumnDrivers{isa_##SET::columns_span, isa_##SET::gather_span, isa_##SET::mass_columns, \
                  isa_##SET::forward_columns},
const ColumnDrivers COLUMN_TABLE[] = {RNEA_FOR_ISAS(RNEA_COLUMN_ENTRY)};
#undef RNEA_COLUMN_ENTRY

// A span's scan merged into the call's stats.
struct StatsMerge {
    const ColumnStats& into;
    int count;
    std::mutex mu;
    void add(const ColumnScan& scan) {
        std::lock_guard<std::mutex> hold(mu);
        for (int c = 0; c < count; ++c) {
            uint64_t m = 0;
            for (int k = 0; k < SCAN; ++k) m = std::max(m, scan.pk[size_t(c) * SCAN + k]);
            if (m >= INF_BITS) {
                into.bad[c] += 1;
                continue;
            }
            double p;
            std::memcpy(&p, &m, 8);
            into.peak[c] = p > into.peak[c] ? p : into.peak[c];
        }
    }
};

}  // namespace

void newton_euler_columns(const Chain& m, int64_t N, const Columns& cols, const double* vdot0,
                          const double* g, double* tau, int64_t rs, int64_t cs,
                          const ColumnStats& stats, int threads, Workspaces& ws) {
    const ColumnDrivers& d = COLUMN_TABLE[active];
    const ColumnCall a{m, cols, vdot0, g, tau, rs, cs};
    StatsMerge merge{stats, cols.count, {}};
    parallel_blocks(
        N, threads, BLOCK_ROWS, ws.rnea, [&] { return std::make_shared<Workspace>(m.n); },
        [&](Workspace& W, int64_t lo, int64_t hi) {
            ColumnScan scan(cols.count);
            d.span(a, lo, hi, W, scan);
            merge.add(scan);
        });
}

void gather_columns(int64_t N, const Columns& cols, double* out, const ColumnStats& stats,
                    int threads) {
    const ColumnDrivers& d = COLUMN_TABLE[active];
    StatsMerge merge{stats, cols.count, {}};
    parallel_blocks(N, threads, BLOCK_ROWS, [&](int, int64_t lo, int64_t hi) {
        ColumnScan scan(cols.count);
        d.gather(cols, out, lo, hi, scan);
        merge.add(scan);
    });
}

namespace {

// body(S, lo, hi, scan) for blocks [lo, hi) of N rows of the columns on threads, each with
// the CRBA's and ABA's scratch S and a scan of the span, merged into stats.
template <class Body>
void scanned_algo_blocks(const Chain& m, int64_t N, const Columns& cols,
                         const ColumnStats& stats, int threads, Workspaces& ws, Body body) {
    const int nv = m.Gb != nullptr ? m.n + 6 : m.n;
    StatsMerge merge{stats, cols.count, {}};
    parallel_blocks(
        N, threads, BLOCK_ROWS, ws.algo, [&] { return std::make_shared<Scratch>(m.n, nv); },
        [&](Scratch& S, int64_t lo, int64_t hi) {
            ColumnScan scan(cols.count);
            body(S, lo, hi, scan);
            merge.add(scan);
        });
}

}  // namespace

void mass_matrix_columns(const Chain& m, int64_t N, const Columns& cols, const double* armature,
                         double* M, int64_t rs, int64_t cs, const ColumnStats& stats,
                         int threads, Workspaces& ws) {
    const ColumnDrivers& d = COLUMN_TABLE[active];
    scanned_algo_blocks(m, N, cols, stats, threads, ws,
                        [&](Scratch& S, int64_t lo, int64_t hi, ColumnScan& scan) {
                            d.mass(m, cols, armature, M, rs, cs, lo, hi, S, scan);
                        });
}

void forward_dynamics_columns(const Chain& m, int64_t N, const Columns& cols,
                              const JointTerms& jt, const double* vdot0, const double* g,
                              double* qdd, int64_t rs, int64_t cs, uint8_t* ok,
                              const ColumnStats& stats, int threads, Workspaces& ws) {
    const ColumnDrivers& d = COLUMN_TABLE[active];
    scanned_algo_blocks(m, N, cols, stats, threads, ws,
                        [&](Scratch& S, int64_t lo, int64_t hi, ColumnScan& scan) {
                            d.forward(m, cols, jt, vdot0, g, qdd, rs, cs, ok, lo, hi, S, scan);
                        });
}

}  // namespace rnea
