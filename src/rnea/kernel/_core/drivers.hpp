// The drivers over trajectory rows: inverse dynamics (tau and dumps), M by the CRBA,
// forward dynamics by the ABA, the simulation, each split over threads by
// parallel_blocks, each compiled for every instruction set of RNEA_FOR_ISAS. Shapes as
// in rnea.kernel.core; arrays C-contiguous.
#pragma once

#include <cmath>
#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "kernel.hpp"
#include "parallel.hpp"

namespace rnea {

// Workspaces of type T kept across the calls of one model: a thread of a call takes one
// (a kept one, else a new one), and gives it back when the call ends. Calls running side
// by side (from Python threads) each get their own.
template <class T>
class Reuse {
    std::mutex mu_;
    std::vector<std::shared_ptr<T>> free_;

   public:
    template <class Make>
    std::shared_ptr<T> take(Make make) {
        {
            std::lock_guard<std::mutex> hold(mu_);
            if (!free_.empty()) {
                std::shared_ptr<T> w = std::move(free_.back());
                free_.pop_back();
                return w;
            }
        }
        return make();
    }
    void give(std::shared_ptr<T> w) {
        std::lock_guard<std::mutex> hold(mu_);
        free_.push_back(std::move(w));
    }
};

// parallel_blocks with one workspace of `pool` per thread: work(T&, lo, hi).
template <class T, class Make, class Work>
void parallel_blocks(int64_t N, int threads, int64_t max_rows, Reuse<T>& pool, Make make,
                     Work work) {
    std::vector<std::shared_ptr<T>> held(size_t(std::max(threads, 1)));
    parallel_blocks(N, threads, max_rows, [&](int k, int64_t lo, int64_t hi) {
        if (!held[k]) held[k] = pool.take(make);
        work(*held[k], lo, hi);
    });
    for (auto& w : held)
        if (w) pool.give(std::move(w));
}

struct Scratch;  // the CRBA's and ABA's (drivers.cpp)
struct DerivWork;  // the derivatives' (derivatives.cpp)
struct KinWork;  // the frame kinematics' (kinematics.cpp)

// The per-thread workspaces of one model (its Data), reused across calls.
struct Workspaces {
    Reuse<Workspace> rnea;
    Reuse<Scratch> algo;
    Reuse<DerivWork> deriv;
    Reuse<KinWork> kin;
};

struct CoordMap;

struct Rows {
    explicit Rows(const Chain& c) : m(c) {}
    const Chain& m;
    int64_t N = 0;
    const double* q = nullptr;      // (N, n); (N, map->nu) with a map
    const double* qd = nullptr;     // (N, n); (N, map->nu) with a map
    const double* qdd = nullptr;    // (N, n) (tau for forward dynamics); (N, map->nu)
    // Inverse dynamics only: the rows are of the user's coordinates, mapped to the kernel
    // joints as they are staged and back as the torques are stored (nullptr: the kernel's).
    const CoordMap* map = nullptr;
    // With a map: the kernel's own rigid-body tau (N, nv) written too (nullptr: not).
    double* kernel_tau = nullptr;
    // Inverse dynamics only: the recursion with fused multiply-adds where the CPU's set has
    // a build of it (fma_lanes()), else the exact one; its last bits then differ.
    bool fma = false;
    const double* vdot0 = nullptr;  // (6,)
    const double* ftip = nullptr;   // (nftip, 6), nftip 1 or N
    int64_t nftip = 1;
    const double* fext = nullptr;   // (nfext, n, 6), nfext 1 or N; nullptr (nfext 0): no loads
    int64_t nfext = 0;              // (nfext, n + 1, 6) with a floating base, row 0 the base's
    // A floating base (m.Gb): pose (N, 7), twist and dtwist (N, 6), gravity g (3,) in {s}
    // (vdot0 unused); the outputs have nv = n + 6 columns, the base first.
    const double* pose = nullptr;
    const double* twist = nullptr;
    const double* dtwist = nullptr;
    const double* g = nullptr;
    int bodies() const { return m.Gb != nullptr ? m.n + 1 : m.n; }
    int nv() const { return m.Gb != nullptr ? m.n + 6 : m.n; }
    // Row r's tip wrench (6,) and loads (n, 6) or nullptr.
    const double* ftip_row(int64_t r) const { return nftip > 1 ? ftip + r * 6 : ftip; }
    const double* fext_row(int64_t r) const {
        return fext == nullptr ? nullptr : nfext > 1 ? fext + r * 6 * bodies() : fext;
    }
};

inline constexpr double ZERO6[6] = {0, 0, 0, 0, 0, 0};

// Joint terms (n,): armature, viscous, the Coulomb magnitudes for qd >= 0 (coulomb) and
// qd < 0 (coulomb_neg), the coulomb velocity, and a constant offset (nullptr: none).
struct JointTerms {
    const double* armature;
    const double* viscous;
    const double* coulomb;
    const double* vscale;
    const double* coulomb_neg;
    const double* offset;
};

// The inverse-dynamics inputs every row of a call shares (the ends, the loads when the
// same for all rows) on all LANES lanes: once per call and thread.
RNEA_INLINE void set_call_ends(const Rows& a, Workspace& W) {
    const bool floating = a.m.Gb != nullptr;
    for (int r = 0; r < LANES; ++r) {
        W.set_ends(r, a.vdot0, a.ftip, a.m.Ttip);
        if (a.fext != nullptr) W.set_loads(r, a.fext, floating);
    }
}

// A linear map from rows of nu user coordinates to the n kernel joints (mimic joints
// following their masters, rnea.model.coordinates): kernel joint j reads column src[j],
// q_k = scale[j] q_u (+ shift[j] where shift is not nullptr; else nothing is added, not
// even a zero), qd_k = scale[j] qd_u, qdd_k = scale[j] qdd_u. The torques go back by P^T
// in a fixed order: tau_u[c] = tau_k[carrier[c]] (the kernel joint that is column c,
// scale 1), then tau_u[src[j]] += scale[j] tau_k[j] for the other kernel joints j
// (mimic[0..nmimic-1], increasing). With joint terms (terms true), tau_k includes
// viscous qd_k (+ Coulomb where coulomb) (+ offset where offset), then armature qdd_k
// before that (where armature) first. Each step in the order of the numpy map around the
// kernel (rnea.kernel.reduced, Coordinates.kernel_rows and user_forces, dynamics'
// joint terms), so the bits are that map's, but for the Coulomb term's tanh (libm's here,
// numpy's there).
//
// Ball joints (rnea.model.ball): ball b's quaternion is q columns ball[8b]..+3, its w and
// dw v columns ball[8b+1]..+2, its kernel joints ball[8b+2..8b+7] (positioning first);
// those read no src (src[j] = -1): the positioning joints take sin and cos of their angles
// from the quaternion (ball_sincos; GIVEN, qd = qdd = 0: STILL), the velocity joints q = 0, qd = w and qdd = dw less the
// velocity product (ball.kernel_rows), and flags (n,) JointFlag say so to the recursion.
// q rows then have nq columns, qd, qdd rows nu; the velocity joints are carriers.
struct CoordMap {
    int n = 0, nu = 0, nq = 0, nmimic = 0, nball = 0;
    const int32_t* src = nullptr;      // (n,) q column; -1 a ball's kernel joint
    const int32_t* vsrc = nullptr;     // (n,) v column (where src >= 0)
    const double* scale = nullptr;     // (n,)
    const double* shift = nullptr;     // (n,) or nullptr
    const int32_t* carrier = nullptr;  // (nu,)
    const int32_t* mimic = nullptr;    // (nmimic,) = the kernel joints not in carrier, no ball's
    const int32_t* ball = nullptr;     // (nball, 8)
    const uint8_t* flags = nullptr;    // (n,) or nullptr (no balls)
    bool terms = false, coulomb = false, offset = false, armature = false;
    JointTerms jt{};                   // where terms: every pointer (n,)
};

// Ball b's row r: R's entries (r02, r12, r22, r00, r10, r20) and h, as ball.angles.
RNEA_INLINE void ball_rotation(const double* e, double* o) {
    double w = e[0];
    const double qx = e[1], qy = e[2], qz = e[3];
    const double xx = qx * qx, yy = qy * qy, zz = qz * qz;
    double n2 = w * w + xx + yy + zz;
    const bool zero = n2 == 0.0;
    w = zero ? 1.0 : w;
    n2 = zero ? 1.0 : n2;
    const double s = 2.0 / n2;
    const double xz = qx * qz, wy = w * qy;
    o[0] = s * (xz + wy);
    o[1] = s * (qy * qz - w * qx);
    o[2] = 1.0 - s * (xx + yy);
    o[3] = 1.0 - s * (yy + zz);
    o[4] = s * (qx * qy + w * qz);
    o[5] = s * (xz - wy);
    o[6] = std::sqrt(o[1] * o[1] + o[2] * o[2]);
}

// sin and cos of a ball's three positioning angles (a, b, g), R = Rx(a) Ry(b) Rz(g), for
// nl rows of quaternions u (row r at u + r * nq), straight from R (no angles): those of
// rnea.model.ball.angles's atan2 arguments, (cos a, sin a) = (r22, -r12) / h,
// (sin b, cos b) = (r02, h), (sin g, cos g) = (m10, m00) / |(m10, m00)|; a row at gimbal
// lock (h = 0), or with m10 = m00 = 0, takes sin and cos of ball.angles's atan2 instead.
RNEA_INLINE void ball_sincos(const double* u, int64_t nq, double* const* sq, double* const* cq,
                             int nl) {
    int odd = 0;
    RNEA_LANES
    for (int r = 0; r < nl; ++r) {
        double o[7];
        ball_rotation(u + r * nq, o);
        const double r02 = o[0], r12 = o[1], r22 = o[2], r00 = o[3], r10 = o[4], r20 = o[5];
        const double h = o[6], inv = 1.0 / h;
        const double ca = r22 * inv, sa = -r12 * inv;
        const double m10 = ca * r10 + sa * r20, m00 = h * r00 + r02 * (sa * r10 - ca * r20);
        const double hg = std::sqrt(m10 * m10 + m00 * m00), ig = 1.0 / hg;
        odd += (h == 0.0) | (hg == 0.0);
        cq[0][r] = ca;
        sq[0][r] = sa;
        sq[1][r] = r02;
        cq[1][r] = h;
        sq[2][r] = m10 * ig;
        cq[2][r] = m00 * ig;
    }
    if (!odd) return;
    for (int r = 0; r < nl; ++r) {
        double o[7];
        ball_rotation(u + r * nq, o);
        const double r02 = o[0], r12 = o[1], r22 = o[2], r00 = o[3], r10 = o[4], r20 = o[5];
        const double h = o[6];
        double ca = cq[0][r], sa = sq[0][r];
        if (h == 0.0) {
            const double x = std::atan2(-r12, r22);
            ca = std::cos(x);
            sa = std::sin(x);
            cq[0][r] = ca;
            sq[0][r] = sa;
        }
        const double m10 = ca * r10 + sa * r20, m00 = h * r00 + r02 * (sa * r10 - ca * r20);
        const double hg = std::sqrt(m10 * m10 + m00 * m00);
        if (h == 0.0 || hg == 0.0) {
            const double x = std::atan2(m10, m00);
            if (hg == 0.0) {
                sq[2][r] = std::sin(x);
                cq[2][r] = std::cos(x);
            } else {
                sq[2][r] = m10 / hg;
                cq[2][r] = m00 / hg;
            }
        }
    }
}

// ball_sincos of every ball of c for rows 0..N-1 of q (N, nq): S, C (N, nball, 3) the
// sines and cosines of the positioning angles, as the recursion stages them.
RNEA_INLINE void ball_sincos_body(const CoordMap& c, const double* q, int64_t N, double* S,
                                  double* C) {
    double buf[6][LANES];
    double* sq[3] = {buf[0], buf[1], buf[2]};
    double* cq[3] = {buf[3], buf[4], buf[5]};
    for (int i = 0; i < c.nball; ++i)
        for (int64_t b = 0; b < N; b += LANES) {
            const int nl = int(std::min<int64_t>(LANES, N - b));
            ball_sincos(q + b * c.nq + c.ball[8 * i], c.nq, sq, cq, nl);
            for (int r = 0; r < nl; ++r)
                for (int k = 0; k < 3; ++k) {
                    const int64_t o = ((b + r) * c.nball + i) * 3 + k;
                    S[o] = sq[k][r];
                    C[o] = cq[k][r];
                }
        }
}

// Rows b..b+nl-1 of q, qd, qdd, with the per-row tip wrench, loads and base state, into
// lanes 0..nl-1 (after set_call_ends); through a.map where there is one.
RNEA_INLINE void set_call_rows(const Rows& a, Workspace& W, int64_t b, int nl) {
    const int n = a.m.n;
    const bool floating = a.m.Gb != nullptr;
    double* Ftip = W.Fi(n + 1);
    if (a.map != nullptr) {  // joint by joint: its column, factor and shift read once
        const CoordMap& c = *a.map;
        const int64_t nu = c.nu, nq = c.nq;
        for (int j = 0; j < n; ++j) {
            if (c.src[j] < 0) continue;  // a ball's: below
            const double k = c.scale[j];
            const double* q = a.q + b * nq + c.src[j];
            const int64_t s = b * nu + c.vsrc[j];
            const double *qd = a.qd + s, *qdd = a.qdd + s;
            double *wq = W.q + j * B, *wqd = W.qd + j * B, *wqdd = W.qdd + j * B;
            if (c.shift != nullptr) {
                const double shift = c.shift[j];
                for (int r = 0; r < nl; ++r) wq[r] = k * q[r * nq] + shift;
            } else {
                for (int r = 0; r < nl; ++r) wq[r] = k * q[r * nq];
            }
            for (int r = 0; r < nl; ++r) {
                wqd[r] = k * qd[r * nu];
                wqdd[r] = k * qdd[r * nu];
            }
        }
        for (int i = 0; i < c.nball; ++i) {
            const int32_t* e = c.ball + 8 * i;
            const int64_t s = b * nu + e[1];
            const double *w = a.qd + s, *dw = a.qdd + s, *u = a.q + b * nq + e[0];
            double *wq[6], *wqd[6], *wqdd[6], *sq[3], *cq[3];
            for (int k = 0; k < 6; ++k) {
                wq[k] = W.q + e[2 + k] * B;
                wqd[k] = W.qd + e[2 + k] * B;
                wqdd[k] = W.qdd + e[2 + k] * B;
            }
            for (int k = 0; k < 3; ++k) {
                sq[k] = W.sq + e[2 + k] * B;
                cq[k] = W.cq + e[2 + k] * B;
            }
            ball_sincos(u, nq, sq, cq, nl);
            for (int r = 0; r < nl; ++r) {
                const double *wr = w + r * nu, *dr = dw + r * nu;
                const double wx = wr[0], wy = wr[1], wz = wr[2];
                for (int k = 0; k < 3; ++k) {
                    wq[k][r] = 0.0;  // GIVEN: sq, cq (a revolute's transform has no q term)
                    wqd[k][r] = 0.0;
                    wqdd[k][r] = 0.0;
                    wq[3 + k][r] = 0.0;
                    wqd[3 + k][r] = wr[k];
                }
                // dw - (w_y w_z, -w_x w_z, w_x w_y), as ball.velocity_product
                wqdd[3][r] = dr[0] - wy * wz;
                wqdd[4][r] = dr[1] - -wx * wz;
                wqdd[5][r] = dr[2] - wx * wy;
            }
        }
    }
    if (a.map == nullptr)
        for (int j = 0; j < n; ++j) {  // joint by joint: lane stores, no pointer reloads
            const double *RNEA_RESTRICT q = a.q + b * n + j, *RNEA_RESTRICT qd = a.qd + b * n + j,
                         *RNEA_RESTRICT qdd = a.qdd + b * n + j;
            double *RNEA_RESTRICT wq = W.q + j * B, *RNEA_RESTRICT wqd = W.qd + j * B,
                   *RNEA_RESTRICT wqdd = W.qdd + j * B;
            for (int r = 0; r < nl; ++r) {
                wq[r] = q[r * n];
                wqd[r] = qd[r * n];
                wqdd[r] = qdd[r * n];
            }
        }
    for (int r = 0; r < nl; ++r) {
        if (a.nftip > 1)
            for (int e = 0; e < 6; ++e) Ftip[e * B + r] = a.ftip[(b + r) * 6 + e];
        if (a.fext != nullptr && a.nfext > 1) W.set_loads(r, a.fext_row(b + r), floating);
        if (floating)
            W.set_base(r, a.pose + (b + r) * 7, a.twist + (b + r) * 6,
                       a.dtwist ? a.dtwist + (b + r) * 6 : ZERO6, a.g);
    }
}

// Each driver takes the model's workspaces ws (reused: no allocation per call).
// tau (N, nv); with dump, T (b, 12, N) and V, Vd, F (b, 6, N), b = rows.bodies() (with a
// floating base, link 0 the base: T_{b,s}, V_b, Vdot_0, F_b). With rows.map: tau
// (N, nv - n + map->nu), the user's coordinates' forces, and own (N, map->nmimic) or
// nullptr the mimic joints' own torques tau_k (the dumps the kernel links').
void newton_euler(const Rows& rows, double* tau, bool dump, double* T, double* V, double* Vd,
                  double* F, int threads, Workspaces& ws, double* own = nullptr);
// ball_sincos_body on this CPU's instruction set (the same bits on every one).
void ball_sincos(const CoordMap& c, const double* q, int64_t N, double* S, double* C);
// Mq (N, nv, nv) = M(q) + diag(armature), by the CRBA (algorithms.hpp).
void mass_matrix(const Rows& rows, const double* armature, double* Mq, int threads,
                 Workspaces& ws);
// qdd (N, nv) from (q, qd, tau = rows.qdd (N, nv), ftip, fext) by the ABA; ok[r] = 0 and
// qdd[r] = NaN where it fails (a D_i <= 0, a base's I^A not positive definite, q not
// finite: where M is not positive definite).
void forward_dynamics(const Rows& rows, const JointTerms& jt, double* qdd, uint8_t* ok,
                      int threads, Workspaces& ws);

struct SimResult {
    int status;
    int64_t row;
    double time;
};
// RK4 from row 0 through t (K,) under tau = rows.qdd, rows.N = K; a fixed base: q, qd,
// qdd (K, n), q[0], qd[0] the initial state. A floating base (rows.m.Gb set, rows.g
// gravity): tau (K, n + 6), pose (K, 7), twist (K, 6), q, qd (K, n) with row 0 the
// initial state, qdd the accelerations (K, n + 6), base first. As
// rnea.kernel.aba.simulate_rows and simulate_floating_rows.
SimResult simulate(const Rows& rows, const JointTerms& jt, const double* t, double dt,
                   double* pose, double* twist, double* q, double* qd, double* qdd,
                   Workspaces& ws);

// The instruction set the drivers run with ("avx512f", "avx2" or "default": the build's
// baseline, the only one off x86-64 GCC/Clang).
const char* isa();
// The fused multiply-add build of the recursion inverse dynamics runs with when a call
// asks for one (Rows::fma): "avx512f_fma" or "avx2_fma", "" where there is none.
const char* fma_isa();
// The sets this CPU can run, and a switch to one of them (false if it can't): for tests,
// which check that every set gives the same bits. Not thread-safe against running calls.
std::vector<std::string> isas();
bool use_isa(const std::string& name);

// Rows of a table read where they lie, column by column: column c's row r is
// ptr[c][r * stride[c]] (stride 0: one value for every row), count columns in all.
struct Columns {
    const double* const* ptr = nullptr;
    const int64_t* stride = nullptr;
    int count = 0;
};

// What a pass over columns saw, per column: bad[c] nonzero where a value is not finite,
// else peak[c] the largest |x| (0 for no rows); accumulated into (max, +) by the call.
struct ColumnStats {
    double* peak = nullptr;
    int64_t* bad = nullptr;
};

// tau = ID(q, qd, qdd, ftip) (no loads, the kernel's own joints) of N rows of columns:
// q 0..n-1, qd n..2n-1, qdd 2n..3n-1, ftip 3n..3n+5 and, with a floating base (m.Gb),
// its pose 3n+6..3n+12, twist 3n+13..3n+18, dtwist 3n+19..3n+24 (gravity g (3,) in {s};
// vdot0 then zero); any columns after those are only scanned. Row r's column c of tau at
// tau[r * rs + c * cs] (nv columns, the base first). stats: of every column (count). The
// same numbers as newton_euler on the rows gathered row-major.
void newton_euler_columns(const Chain& m, int64_t N, const Columns& cols, const double* vdot0,
                          const double* g, double* tau, int64_t rs, int64_t cs,
                          const ColumnStats& stats, int threads, Workspaces& ws);
// M(q) + diag(armature) (nv * nv entries, row-major) of N rows of columns q 0..n-1 (any
// after them only scanned): row r's entry e at M[r * rs + e * cs]; stats of every column.
void mass_matrix_columns(const Chain& m, int64_t N, const Columns& cols, const double* armature,
                         double* M, int64_t rs, int64_t cs, const ColumnStats& stats,
                         int threads, Workspaces& ws);
// qdd (N, nv) by the ABA of N rows of columns q 0..n-1, qd n..2n-1, tau 2n..3n-1, ftip
// 3n..3n+5 and, with a floating base, its pose (7), twist (6) and the wrench on it (6)
// after them (gravity g; vdot0 zero), any others only scanned: row r's column c at
// qdd[r * rs + c * cs], the base's first; ok[r] = 0 and the row NaN where the ABA fails
// (as forward_dynamics).
void forward_dynamics_columns(const Chain& m, int64_t N, const Columns& cols,
                              const JointTerms& jt, const double* vdot0, const double* g,
                              double* qdd, int64_t rs, int64_t cs, uint8_t* ok,
                              const ColumnStats& stats, int threads, Workspaces& ws);
// The columns gathered into out (N, cols.count) row-major, with their stats.
void gather_columns(int64_t N, const Columns& cols, double* out, const ColumnStats& stats,
                    int threads);

}  // namespace rnea
