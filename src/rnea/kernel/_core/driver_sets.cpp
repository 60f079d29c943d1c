// The drivers of drivers.hpp for one instruction set, RNEA_ISA: the build compiles this
// file once per set of RNEA_FOR_ISAS, the copies side by side. The bodies (*_body) are
// inlined, with the algorithms (kernel.hpp, algorithms.hpp), into the set's entry points
// (driver_sets.hpp); the recursion itself is the set's one out-of-line instance (lanes.hpp),
// which every driver of the set calls.
#include "driver_sets.hpp"

#include "algorithms.hpp"
#include "lanes.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <vector>

namespace rnea {

namespace {

// Lanes 0..nl-1 of the count lane arrays at lanes + e * S (lane stride S) as rows 0..nl-1
// of a row-major block (row stride ld, columns 0..count-1): four lanes by four arrays at a
// time by in-register transposes (a last tile that overlaps the one before where count is
// not a multiple of 4: the same values written twice), so that each row is written by
// whole vectors, not one number at a time; plain copies for the lanes left over. Copies
// only: the same bits.
#if defined(__GNUC__) || defined(__clang__)
typedef double Quad __attribute__((vector_size(32), aligned(8)));

// Rows a, b, c, d of a 4x4 tile as its columns, in place.
RNEA_INLINE void transpose4(Quad& a, Quad& b, Quad& c, Quad& d) {
    const Quad t0 = __builtin_shufflevector(a, b, 0, 4, 2, 6);
    const Quad t1 = __builtin_shufflevector(a, b, 1, 5, 3, 7);
    const Quad t2 = __builtin_shufflevector(c, d, 0, 4, 2, 6);
    const Quad t3 = __builtin_shufflevector(c, d, 1, 5, 3, 7);
    a = __builtin_shufflevector(t0, t2, 0, 1, 4, 5);
    b = __builtin_shufflevector(t1, t3, 0, 1, 4, 5);
    c = __builtin_shufflevector(t0, t2, 2, 3, 6, 7);
    d = __builtin_shufflevector(t1, t3, 2, 3, 6, 7);
}
#define RNEA_QUADS 1
#else
#define RNEA_QUADS 0
#endif

RNEA_INLINE void lanes_to_rows(const double* RNEA_RESTRICT lanes, int64_t S, int64_t count,
                               int nl, double* RNEA_RESTRICT rows, int64_t ld) {
    int r = 0;
#if RNEA_QUADS
    if (count >= 4)
        for (; r + 4 <= nl; r += 4) {
            double* o = rows + r * ld;
            for (int64_t e = 0;; e += 4) {
                if (e > count - 4) e = count - 4;
                const double* t = lanes + e * S + r;
                Quad a, b, c, d;
                std::memcpy(&a, t, 32);
                std::memcpy(&b, t + S, 32);
                std::memcpy(&c, t + 2 * S, 32);
                std::memcpy(&d, t + 3 * S, 32);
                transpose4(a, b, c, d);
                std::memcpy(o + e, &a, 32);
                std::memcpy(o + ld + e, &b, 32);
                std::memcpy(o + 2 * ld + e, &c, 32);
                std::memcpy(o + 3 * ld + e, &d, 32);
                if (e == count - 4) break;
            }
        }
#endif
    for (; r < nl; ++r)
        for (int64_t e = 0; e < count; ++e) rows[r * ld + e] = lanes[e * S + r];
}

// Lanes 0..nl-1 of the kernel torques W.tau as rows b.. of the user's coordinates (the
// map c, see CoordMap): the joint terms added to tau_k first, then tau (N, o + c.nu) by
// P^T and own (N, c.nmimic) or nullptr.
RNEA_INLINE void store_mapped(const CoordMap& c, Workspace& W, int nl, int o, int64_t b,
                              double* tau, double* own) {
    const int n = c.n, cols = o + c.nu;
    if (c.terms)
        for (int j = 0; j < n; ++j) {
            const double vis = c.jt.viscous[j], cp = c.jt.coulomb[j], cn = c.jt.coulomb_neg[j];
            const double vs = c.jt.vscale[j], off = c.jt.offset[j], arm = c.jt.armature[j];
            const double *qd = W.qd + j * B, *qdd = W.qdd + j * B;
            double* t = W.tau + j * B;
            for (int r = 0; r < nl; ++r) {
                double f = vis * qd[r];
                if (c.coulomb) f = f + (qd[r] >= 0.0 ? cp : cn) * std::tanh(qd[r] / vs);
                if (c.offset) f = f + off;
                if (c.armature) f = arm * qdd[r] + f;
                t[r] = t[r] + f;
            }
        }
    // Column by column (its kernel joint's lanes read once); each entry's sum in the order
    // above whatever the loops' order.
    double* out = tau + b * cols;
    if (o)
        for (int e = 0; e < 6; ++e)
            for (int r = 0; r < nl; ++r) out[r * cols + e] = W.Fi(0)[e * B + r];
    for (int k = 0; k < c.nu; ++k) {
        const double* t = W.tau + c.carrier[k] * B;
        for (int r = 0; r < nl; ++r) out[r * cols + o + k] = t[r];
    }
    for (int i = 0; i < c.nmimic; ++i) {
        const int j = c.mimic[i];
        const double k = c.scale[j], *t = W.tau + j * B;
        double* to = out + o + c.vsrc[j];
        for (int r = 0; r < nl; ++r) to[r * cols] += k * t[r];
        if (own != nullptr)
            for (int r = 0; r < nl; ++r) own[(b + r) * c.nmimic + i] = t[r];
    }
}

// Rows lo..hi-1, LANES at a time.
RNEA_INLINE void span_body(NeLanes lanes, const Rows& a, double* tau, bool dump, double* T,
                           double* V, double* Vd, double* F, int64_t lo, int64_t hi,
                           Workspace& W, double* own) {
    const int n = a.m.n;
    const int64_t N = a.N;
    const bool loads = a.fext != nullptr;
    const bool floating = a.m.Gb != nullptr;
    const int nv = a.nv(), o = nv - n;  // the joints' first column of tau
    const int links = a.bodies(), first_slot = floating ? 0 : 1;
    set_call_ends(a, W);
    for (int64_t b = lo; b < hi; b += LANES) {
        const int nl = int(std::min<int64_t>(LANES, hi - b));
        set_call_rows(a, W, b, nl);
        lanes(a.m, W, nl, loads, a.map != nullptr ? a.map->flags : nullptr, dump);
        // The kernel's tau as it is, before a map adds its joint terms to it.
        double* kernel = a.map == nullptr ? tau : a.kernel_tau;
        if (kernel != nullptr && !floating) {
            lanes_to_rows(W.tau, B, n, nl, kernel + b * nv, nv);
        } else if (kernel != nullptr) {  // column by column: no pointer reloads
            for (int j = 0; j < n; ++j) {
                const double* RNEA_RESTRICT t = W.tau + j * B;
                double* RNEA_RESTRICT to = kernel + b * nv + o + j;
                for (int r = 0; r < nl; ++r) to[r * nv] = t[r];
            }
            if (floating)
                for (int e = 0; e < 6; ++e) {
                    const double* RNEA_RESTRICT t = W.Fi(0) + e * B;
                    double* RNEA_RESTRICT to = kernel + b * nv + e;
                    for (int r = 0; r < nl; ++r) to[r * nv] = t[r];
                }
        }
        if (a.map != nullptr) store_mapped(*a.map, W, nl, o, b, tau, own);
        if (dump) {
            for (int j = 0; j < links; ++j) {
                const int i = j + first_slot;
                const double* Ts = i == 0 ? W.Xi(0) : W.Ti(i);  // the base: T_{b,s}
                for (int e = 0; e < 12; ++e)
                    for (int r = 0; r < nl; ++r) T[(int64_t(j) * 12 + e) * N + b + r] = Ts[e * B + r];
                const double *Vs = W.Vi(i), *Vds = W.Vdi(i), *Fs = W.Fi(i);
                for (int e = 0; e < 6; ++e)
                    for (int r = 0; r < nl; ++r) {
                        const int64_t o = (int64_t(j) * 6 + e) * N + b + r;
                        V[o] = Vs[e * B + r];
                        Vd[o] = Vds[e * B + r];
                        F[o] = Fs[e * B + r];
                    }
            }
        }
    }
}

// Row r of a's rows into lane l of the ABA's workspace, but for the ends every row shares
// (V_0, Vdot_0, T_{n+1}): q, qd, the joint torques, F_tip, the loads, a floating base's
// pose, twist and applied wrench (tau's first 6).
RNEA_INLINE void set_lane_state(const Chain& m, AlgoWork& A, int l, const double* q,
                                const double* qd, const double* tau, const double* ftip,
                                const double* fext, const double* pose, const double* twist,
                                const double* g) {
    Workspace& W = A.W;
    const int n = m.n;
    const bool floating = m.Gb != nullptr;
    const int o = floating ? 6 : 0;
    for (int j = 0; j < n; ++j) {
        W.q[j * B + l] = q[j];
        W.qd[j * B + l] = qd[j];
        W.tau[j * B + l] = tau[o + j];
    }
    double* Ft = W.Fi(n + 1);
    for (int e = 0; e < 6; ++e) Ft[e * B + l] = ftip[e];
    if (floating) {
        W.set_base(l, pose, twist, ZERO6, g);
        for (int e = 0; e < 6; ++e) A.wb[e * B + l] = tau[e];
    }
    if (fext != nullptr) W.set_loads(l, fext, floating);
}

// Row r of a's rows into lane l, the ends included.
RNEA_INLINE void set_lane(const Chain& m, AlgoWork& A, int l, const double* q, const double* qd,
                          const double* tau, const double* vdot0, const double* ftip,
                          const double* fext, const double* pose, const double* twist,
                          const double* g) {
    A.W.set_ends(l, vdot0, ftip, m.Ttip);
    set_lane_state(m, A, l, q, qd, tau, ftip, fext, pose, twist, g);
}

// Rows b .. b+nl-1 of a into lanes 0..nl-1: the shared ends once for the block.
RNEA_INLINE void set_rows(const Rows& a, AlgoWork& A, int64_t b, int nl) {
    const Chain& m = a.m;
    const int n = m.n;
    const int64_t nv = a.nv();
    const bool floating = m.Gb != nullptr;
    A.W.set_block_ends(nl, a.vdot0, m.Ttip);
    for (int r = 0; r < nl; ++r) {
        const int64_t row = b + r;
        set_lane_state(m, A, r, a.q + row * n, a.qd + row * n, a.qdd + row * nv,
                       a.ftip_row(row), a.fext_row(row),
                       floating ? a.pose + row * 7 : nullptr,
                       floating ? a.twist + row * 6 : nullptr, a.g);
    }
}

// Lane l's accelerations (nv,) into qdd, the base's first; false (qdd untouched) where the
// ABA failed (a D_i or the base's articulated inertia not positive).
RNEA_INLINE bool get_lane(const Chain& m, AlgoWork& A, int l, double* qdd) {
    if (!(A.ok[l] > 0.0)) return false;
    const int o = m.Gb != nullptr ? 6 : 0;
    for (int e = 0; e < o; ++e) qdd[e] = A.wb[e * B + l];
    for (int j = 0; j < m.n; ++j) qdd[o + j] = A.W.qdd[j * B + l];
    return true;
}


// qdd = (M + diag(armature))^-1 (tau - ID(q, qd, 0, ftip, fext) - friction(qd)) by the ABA
// on one lane; false (qdd untouched) where it fails. A floating base: tau and qdd
// (n + 6,), the base first; pose and twist of the row, gravity g. A fixed base reads none
// of the three: their defaults point at zeros, not at nothing, as GCC's -Warray-bounds
// cannot tell that the base's branch is not taken.
constexpr double NO_BASE[7] = {0, 0, 0, 0, 0, 0, 0};
RNEA_INLINE bool forward_row(const Chain& m, const JointTerms& jt, const double* q,
                             const double* qd, const double* tau, const double* vdot0,
                             const double* ftip, const double* fext, double* qdd, Scratch& S,
                             const double* pose = NO_BASE, const double* twist = NO_BASE,
                             const double* g = NO_BASE) {
    set_lane(m, S.A, 0, q, qd, tau, vdot0, ftip, fext, pose, twist, g);
    aba_lanes(m, jt, S.A, 1, fext != nullptr);
    return get_lane(m, S.A, 0, qdd);
}

// M(q) + diag(armature) by the CRBA, LANES rows at a time.
RNEA_INLINE void mass_matrix_body(const Rows& a, const double* armature, double* Mq,
                                  int64_t lo, int64_t hi, Scratch& S) {
    const int n = a.m.n;
    const int64_t nv = a.nv();
    double* out[LANES];
    const int64_t e_n = nv * nv;
    const int step = S.Ms == nullptr ? LANES : S.lanes_m;
    for (int64_t b = lo; b < hi; b += step) {
        const int nl = int(std::min<int64_t>(step, hi - b));
        for (int r = 0; r < nl; ++r) {
            for (int j = 0; j < n; ++j) S.A.W.q[j * B + r] = a.q[(b + r) * n + j];
            out[r] = Mq + (b + r) * e_n;
        }
        if (S.Ms == nullptr) {
            crba_lanes(a.m, armature, S.A, nl, RowsOut{out});
        } else {
            crba_lanes(a.m, armature, S.A, nl, LanesOut{S.Ms, step});
            lanes_to_rows(S.Ms, step, e_n, nl, Mq + b * e_n, e_n);
        }
    }
}

// Forward dynamics by the ABA, LANES rows at a time.
RNEA_INLINE void forward_body(const Rows& a, const JointTerms& jt, double* qdd, uint8_t* ok,
                              int64_t lo, int64_t hi, Scratch& S) {
    const int64_t nv = a.nv();
    for (int64_t b = lo; b < hi; b += LANES) {
        const int nl = int(std::min<int64_t>(LANES, hi - b));
        set_rows(a, S.A, b, nl);
        aba_lanes(a.m, jt, S.A, nl, a.fext != nullptr);
        for (int r = 0; r < nl; ++r) {
            const int64_t row = b + r;
            const bool good = get_lane(a.m, S.A, r, qdd + row * nv);
            ok[row] = good ? 1 : 0;
            if (!good)
                for (int i = 0; i < nv; ++i)
                    qdd[row * nv + i] = std::numeric_limits<double>::quiet_NaN();
        }
    }
}

// Why forward dynamics failed at (q, qd): 2 for a non-finite state, else 1 (M not PD).
RNEA_INLINE int failure(const double* q, const double* qd, int n) {
    for (int i = 0; i < n; ++i)
        if (!(std::isfinite(q[i]) && std::isfinite(qd[i]))) return 2;
    return 1;
}

// Substeps of at most dt over span, at least one. The factor keeps span = 10 dt from
// becoming 11 substeps through rounding.
RNEA_INLINE int64_t substeps(double span, double dt) {
    const int64_t m = int64_t(std::ceil(span / dt * (1.0 - 1e-12)));
    return m < 1 ? 1 : m;
}

// The ABA's accelerations under row r's inputs (forward_row). The simulation's callables
// are structs with force-inlined calls: a lambda's call may stay out of line, compiled
// once for the baseline instruction set whichever driver calls it (its ABA without AVX).
struct RowAccel {
    const Rows& a;
    const JointTerms& jt;
    const double* tau;   // the row's (nv,)
    const double* ftip;  // the row's (6,)
    const double* fext;  // the row's loads or nullptr
    Scratch& S;
    // A fixed base: qdd (n,) at (q, qd).
    RNEA_INLINE_MEMBER bool operator()(const double* q, const double* qd, double* qdd) const {
        return forward_row(a.m, jt, q, qd, tau, a.vdot0, ftip, fext, qdd, S);
    }
    // A floating base: acc (nv,) at the pose p (7,), chart position x = (xi, q) and
    // velocity u = (V_b, qd).
    RNEA_INLINE_MEMBER bool operator()(const double* p, const double* x, const double* u,
                                       double* acc) const {
        return forward_row(a.m, jt, x + 6, u + 6, tau, a.vdot0, ftip, fext, acc, S, p, u, a.g);
    }
};

// The integrator's vectors (nv,) each: chart position x and velocity v at the substep's
// start; sx, sv at the current stage; acc, d the acceleration and position rate there;
// dx, dv the weighted sums of the stage slopes. Pointers only, the buffer apart: a struct
// owning its vector made the simulation 3 % slower.
struct Rk4 {
    double *x, *v, *sx, *sv, *acc, *d, *dx, *dv;
    // In buf (8 nv,).
    explicit Rk4(double* buf, int nv)
        : x(buf), v(x + nv), sx(v + nv), sv(sx + nv), acc(sv + nv), d(acc + nv), dx(d + nv),
          dv(dx + nv) {}
};

// One classical RK4 substep of length hs of x' = base.rate(x, v), v' = the ABA at x
// (base.stage), from (k.x, k.v) with k.acc the accelerations there: k.x, k.v advanced in
// place. False where a stage's ABA fails, the stage's state then in (k.sx, k.sv). k1 at
// (x, v), k2 and k3 at half steps, k4 at a full step; dx, dv gather k1 + 2 k2 + 2 k3,
// k4 is added last.
template <class Base>
RNEA_INLINE bool rk4_substep(Base& base, const RowAccel& accel, int nv, double hs, Rk4& k) {
    double *x = k.x, *v = k.v, *sx = k.sx, *sv = k.sv, *acc = k.acc;
    double *dx = k.dx, *dv = k.dv;
    const double* rate = base.rate(x, v, k.d);
    for (int i = 0; i < nv; ++i) {
        dx[i] = rate[i];
        dv[i] = acc[i];
        sx[i] = x[i] + 0.5 * hs * rate[i];
        sv[i] = v[i] + 0.5 * hs * acc[i];
    }
    for (int stage = 0; stage < 3; ++stage) {  // stages 2, 3 and 4
        if (!base.stage(accel, sx, sv, acc)) return false;
        rate = base.rate(sx, sv, k.d);
        if (stage == 2) break;
        const double step = stage == 0 ? 0.5 * hs : hs;
        for (int i = 0; i < nv; ++i) {
            dx[i] += 2.0 * rate[i];
            dv[i] += 2.0 * acc[i];
            sx[i] = x[i] + step * rate[i];
            sv[i] = v[i] + step * acc[i];
        }
    }
    for (int i = 0; i < nv; ++i) {
        x[i] += hs / 6.0 * (dx[i] + rate[i]);
        v[i] += hs / 6.0 * (dv[i] + acc[i]);
    }
    return true;
}

// The two bases of simulate_rows: a stamp's state into the chart (load) and back (store:
// false where not finite), the ABA at the chart's origin (start) and at a stage's point
// (stage), the position rate (rate: a pointer to it, d (nv,) its room), the chart moved
// to the substep's end (recentre).

// A fixed base: the chart is (q, qd) (K, n) itself, q' = qd.
struct FixedBase {
    double* q;
    double* qd;
    int n;
    RNEA_INLINE_MEMBER void load(int64_t r, double* x, double* v) const {
        for (int i = 0; i < n; ++i) {
            x[i] = q[r * n + i];
            v[i] = qd[r * n + i];
        }
    }
    RNEA_INLINE_MEMBER bool store(int64_t r, const double* x, const double* v) const {
        for (int i = 0; i < n; ++i) {
            q[r * n + i] = x[i];
            qd[r * n + i] = v[i];
        }
        return true;
    }
    RNEA_INLINE_MEMBER bool start(const RowAccel& accel, const double* x, const double* v,
                                  double* acc) const {
        return accel(x, v, acc);
    }
    RNEA_INLINE_MEMBER bool stage(const RowAccel& accel, const double* x, const double* v,
                                  double* acc) const {
        return accel(x, v, acc);
    }
    RNEA_INLINE_MEMBER const double* rate(const double*, const double* v, double*) const {
        return v;
    }
    RNEA_INLINE_MEMBER void recentre(double*) const {}
};

// A floating base: pose (K, 7), twist (K, 6), q, qd (K, n); the chart T = T_c exp([xi])
// about each substep's start (exp_pose, position_rate of spatial.hpp), x = (xi, q),
// v = (V_b, qd).
struct FloatingBase {
    double* pose;
    double* twist;
    double* q;
    double* qd;
    int n;
    double cp[7] = {}, sp[7] = {};  // T_c, the pose at a stage
    RNEA_INLINE_MEMBER void load(int64_t r, double* x, double* v) {
        for (int e = 0; e < 7; ++e) cp[e] = pose[r * 7 + e];
        for (int e = 0; e < 6; ++e) {
            x[e] = 0.0;
            v[e] = twist[r * 6 + e];
        }
        for (int i = 0; i < n; ++i) {
            x[6 + i] = q[r * n + i];
            v[6 + i] = qd[r * n + i];
        }
    }
    RNEA_INLINE_MEMBER bool store(int64_t r, const double* x, const double* v) const {
        bool finite = true;
        for (int e = 0; e < 7; ++e) {
            pose[r * 7 + e] = cp[e];
            if (!std::isfinite(cp[e])) finite = false;
        }
        for (int e = 0; e < 6; ++e) twist[r * 6 + e] = v[e];
        for (int i = 0; i < n; ++i) {
            q[r * n + i] = x[6 + i];
            qd[r * n + i] = v[6 + i];
        }
        return finite;
    }
    RNEA_INLINE_MEMBER bool start(const RowAccel& accel, const double* x, const double* v,
                                  double* acc) const {
        return accel(cp, x, v, acc);
    }
    RNEA_INLINE_MEMBER bool stage(const RowAccel& accel, const double* x, const double* v,
                                  double* acc) {
        exp_pose(cp, x, sp);
        return accel(sp, x, v, acc);
    }
    RNEA_INLINE_MEMBER const double* rate(const double* x, const double* v, double* d) const {
        position_rate(x, v, d, n + 6);
        return d;
    }
    RNEA_INLINE_MEMBER void recentre(double* x) {  // xi back to 0
        exp_pose(cp, x, sp);
        for (int e = 0; e < 7; ++e) cp[e] = sp[e];
        for (int e = 0; e < 6; ++e) x[e] = 0.0;
    }
};

// RK4 from stamp 0 through t (K,) under tau = a.qdd (K, nv), each stamp's span in
// substeps of at most dt; acc (K, nv) the accelerations at the stamps. Status 0; 1 where
// the ABA fails at a stamp (M not positive definite), or at a substep's finite state; 2
// where the state stops being finite; the row and time where it stopped.
template <class Base>
RNEA_INLINE SimResult simulate_rows(const Rows& a, const JointTerms& jt, const double* t,
                                    double dt, Base& base, double* acc, Scratch& S) {
    const int64_t K = a.N;
    const int nv = a.nv();
    std::vector<double> buf(8 * size_t(nv));
    Rk4 k(buf.data(), nv);
    for (int64_t r = 0; r < K; ++r) {
        const RowAccel accel{a, jt, a.qdd + r * nv, a.ftip_row(r), a.fext_row(r), S};
        base.load(r, k.x, k.v);
        if (!base.start(accel, k.x, k.v, acc + r * nv)) return {1, r, t[r]};
        if (r == K - 1) break;
        const double span = t[r + 1] - t[r];
        const int64_t m = substeps(span, dt);
        const double hs = span / double(m);
        for (int i = 0; i < nv; ++i) k.acc[i] = acc[r * nv + i];
        for (int64_t s = 0; s < m; ++s) {
            const double tnow = t[r] + double(s) * hs;
            if (s > 0 && !base.start(accel, k.x, k.v, k.acc))
                return {failure(k.x, k.v, nv), r, tnow};
            if (!rk4_substep(base, accel, nv, hs, k)) return {failure(k.sx, k.sv, nv), r, tnow};
            base.recentre(k.x);
        }
        bool finite = base.store(r + 1, k.x, k.v);
        for (int i = 0; i < nv; ++i)
            if (!(std::isfinite(k.x[i]) && std::isfinite(k.v[i]))) finite = false;
        if (!finite) return {2, r + 1, t[r + 1]};
    }
    return {0, K, t[K - 1]};
}

// The simulation, either base.
RNEA_INLINE SimResult simulate_any(const Rows& a, const JointTerms& jt, const double* t,
                                   double dt, double* pose, double* twist, double* q,
                                   double* qd, double* qdd, Scratch& S) {
    if (a.m.Gb != nullptr) {
        FloatingBase base{pose, twist, q, qd, a.m.n};
        return simulate_rows(a, jt, t, dt, base, qdd, S);
    }
    FixedBase base{q, qd, a.m.n};
    return simulate_rows(a, jt, t, dt, base, qdd, S);
}


// Rows b..b+nl-1 of column c into lanes to[0..nl-1], scanned.
RNEA_INLINE void stage_column(const Columns& cols, int c, int64_t b, int nl, double* to,
                              ColumnScan& scan) {
    const int64_t s = cols.stride[c];
    const double* x = cols.ptr[c] + b * s;
    if (s == 1) {
        for (int r = 0; r < nl; ++r) to[r] = x[r];
    } else if (s == 0) {  // a constant: one value to scan
        for (int r = 0; r < nl; ++r) to[r] = x[0];
        scan.add(c, to, 1);
        return;
    } else {
        for (int r = 0; r < nl; ++r) to[r] = x[r * s];
    }
    scan.add(c, to, nl);
}

// Lanes t[0..nl-1] into rows b.. of column c of out (row stride rs, column stride cs).
RNEA_INLINE void store_column(const double* t, int nl, double* out, int64_t b, int64_t c,
                              int64_t rs, int64_t cs) {
    double* o = out + b * rs + c * cs;
    if (rs == 1) {
        for (int r = 0; r < nl; ++r) o[r] = t[r];
    } else {
        for (int r = 0; r < nl; ++r) o[r * rs] = t[r];
    }
}

// Rows b..b+nl-1 of the columns a row of inverse or forward dynamics reads: q 0..n-1 and
// qd n..2n-1 into W's lanes, 2n..3n-1 (qdd or tau) into third, ftip 3n..3n+5 into the
// tip's wrench; with a floating base its 19 (pose, twist, and dtwist or the wrench on it)
// into base; the columns after those only scanned.
RNEA_INLINE void stage_row_columns(const Columns& cols, int n, bool floating, int64_t b, int nl,
                                   Workspace& W, double* third, double (*base)[LANES],
                                   ColumnScan& scan) {
    double* Ftip = W.Fi(n + 1);
    for (int j = 0; j < n; ++j) {
        stage_column(cols, j, b, nl, W.q + j * B, scan);
        stage_column(cols, n + j, b, nl, W.qd + j * B, scan);
        stage_column(cols, 2 * n + j, b, nl, third + j * B, scan);
    }
    for (int e = 0; e < 6; ++e) stage_column(cols, 3 * n + e, b, nl, Ftip + e * B, scan);
    const int used = 3 * n + 6 + (floating ? 19 : 0);
    if (floating)
        for (int e = 0; e < 19; ++e) stage_column(cols, 3 * n + 6 + e, b, nl, base[e], scan);
    double scratch[LANES];
    for (int c = used; c < cols.count; ++c) stage_column(cols, c, b, nl, scratch, scan);
}

// Rows lo..hi-1, LANES at a time, scanned into scan.
RNEA_INLINE void columns_span_body(NeLanes lanes, const ColumnCall& a, int64_t lo, int64_t hi,
                                   Workspace& W, ColumnScan& scan) {
    const Chain& m = a.m;
    const int n = m.n;
    const bool floating = m.Gb != nullptr;
    const int o = floating ? 6 : 0;
    const Columns& cols = a.cols;
    for (int r = 0; r < LANES; ++r) W.set_ends(r, a.vdot0, ZERO6, m.Ttip);
    double base[19][LANES];
    for (int64_t b = lo; b < hi; b += LANES) {
        const int nl = int(std::min<int64_t>(LANES, hi - b));
        stage_row_columns(cols, n, floating, b, nl, W, W.qdd, base, scan);
        if (floating) {
            for (int r = 0; r < nl; ++r) {
                double p[19];
                for (int e = 0; e < 19; ++e) p[e] = base[e][r];
                W.set_base(r, p, p + 7, p + 13, a.g);
            }
        }
        lanes(m, W, nl, false, nullptr, false);
        for (int j = 0; j < n; ++j) store_column(W.tau + j * B, nl, a.tau, b, o + j, a.rs, a.cs);
        if (floating)
            for (int e = 0; e < 6; ++e) store_column(W.Fi(0) + e * B, nl, a.tau, b, e, a.rs, a.cs);
    }
}

// Rows lo..hi-1 of the columns into out (N, count) row-major, scanned into scan.
RNEA_INLINE void gather_span_body(const Columns& cols, double* out, int64_t lo, int64_t hi,
                                  ColumnScan& scan) {
    const int K = cols.count;
    double lanes[LANES];
    for (int64_t b = lo; b < hi; b += LANES) {
        const int nl = int(std::min<int64_t>(LANES, hi - b));
        for (int c = 0; c < K; ++c) {
            stage_column(cols, c, b, nl, lanes, scan);
            store_column(lanes, nl, out, b, c, K, 1);
        }
    }
}

// The CRBA's entry e of lane r into row b + r, column e of M (row stride rs, column
// stride cs).
struct ColumnsOut {
    double* M;
    int64_t b, rs, cs;
    RNEA_INLINE_MEMBER void put(int r, int e, double v) const { M[(b + r) * rs + e * cs] = v; }
};

// M(q) + diag(armature) of rows lo..hi-1 of the columns q 0..n-1 (any after them only
// scanned) into M (nv * nv columns, row-major entries), LANES rows at a time.
RNEA_INLINE void mass_columns_body(const Chain& m, const Columns& cols, const double* armature,
                                   double* M, int64_t rs, int64_t cs, int64_t lo, int64_t hi,
                                   Scratch& S, ColumnScan& scan) {
    const int n = m.n;
    const int64_t nv = m.Gb != nullptr ? n + 6 : n;
    double scratch[LANES];
    for (int64_t b = lo; b < hi; b += LANES) {
        const int nl = int(std::min<int64_t>(LANES, hi - b));
        for (int j = 0; j < n; ++j) stage_column(cols, j, b, nl, S.A.W.q + j * B, scan);
        for (int c = n; c < cols.count; ++c) stage_column(cols, c, b, nl, scratch, scan);
        if (S.Ms == nullptr) {
            crba_lanes(m, armature, S.A, nl, ColumnsOut{M, b, rs, cs});
        } else {
            crba_lanes(m, armature, S.A, nl, LanesOut{S.Ms});
            for (int64_t e = 0; e < nv * nv; ++e) store_column(S.Ms + e * B, nl, M, b, e, rs, cs);
        }
    }
}

// Forward dynamics by the ABA of rows lo..hi-1 of the columns q 0..n-1, qd n..2n-1, tau
// 2n..3n-1, ftip 3n..3n+5 and, with a floating base, its pose 3n+6..3n+12, twist
// 3n+13..3n+18 and the wrench on it 3n+19..3n+24 (gravity g); any after them only
// scanned. Row b + r's accelerations (nv, the base's first) into column c of out (row
// stride rs, column stride cs), ok[row] 0 and the row NaN where the ABA fails; LANES rows
// at a time, as forward_body.
RNEA_INLINE void forward_columns_body(const Chain& m, const Columns& cols, const JointTerms& jt,
                                      const double* vdot0, const double* g, double* out,
                                      int64_t rs, int64_t cs, uint8_t* ok, int64_t lo,
                                      int64_t hi, Scratch& S, ColumnScan& scan) {
    const int n = m.n;
    const bool floating = m.Gb != nullptr;
    const int o = floating ? 6 : 0, nv = n + o;
    AlgoWork& A = S.A;
    Workspace& W = A.W;
    double base[19][LANES];
    for (int64_t b = lo; b < hi; b += LANES) {
        const int nl = int(std::min<int64_t>(LANES, hi - b));
        W.set_block_ends(nl, vdot0, m.Ttip);
        stage_row_columns(cols, n, floating, b, nl, W, W.tau, base, scan);
        if (floating) {
            for (int r = 0; r < nl; ++r) {
                double p[13];
                for (int e = 0; e < 13; ++e) p[e] = base[e][r];
                W.set_base(r, p, p + 7, ZERO6, g);
                for (int e = 0; e < 6; ++e) A.wb[e * B + r] = base[13 + e][r];
            }
        }
        aba_lanes(m, jt, A, nl, false);
        for (int e = 0; e < o; ++e) store_column(A.wb + e * B, nl, out, b, e, rs, cs);
        for (int j = 0; j < n; ++j) store_column(W.qdd + j * B, nl, out, b, o + j, rs, cs);
        for (int r = 0; r < nl; ++r) {
            const bool good = A.ok[r] > 0.0;
            ok[b + r] = good ? 1 : 0;
            if (!good)
                for (int c = 0; c < nv; ++c)
                    out[(b + r) * rs + c * cs] = std::numeric_limits<double>::quiet_NaN();
        }
    }
}

}  // namespace

#define RNEA_DRIVERS(SET, ATTR)                                                              \
    namespace isa_##SET {                                                                     \
    ATTR void span(NeLanes lanes, const Rows& a, double* tau, bool dump, double* T,          \
                   double* V, double* Vd, double* F, int64_t lo, int64_t hi, Workspace& W,   \
                   double* own) {                                                            \
        span_body(lanes != nullptr ? lanes : newton_euler_lanes_##SET, a, tau, dump, T, V,  \
                  Vd, F, lo, hi, W, own);                                                    \
    }                                                                                        \
    ATTR void mass_matrix(const Rows& a, const double* armature, double* Mq, int64_t lo,     \
                          int64_t hi, Scratch& S) {                                          \
        mass_matrix_body(a, armature, Mq, lo, hi, S);                                        \
    }                                                                                        \
    ATTR void forward(const Rows& a, const JointTerms& jt, double* qdd, uint8_t* ok,         \
                      int64_t lo, int64_t hi, Scratch& S) {                                  \
        forward_body(a, jt, qdd, ok, lo, hi, S);                                             \
    }                                                                                        \
    ATTR SimResult simulate(const Rows& a, const JointTerms& jt, const double* t, double dt,  \
                            double* pose, double* twist, double* q, double* qd, double* qdd, \
                            Scratch& S) {                                                    \
        return simulate_any(a, jt, t, dt, pose, twist, q, qd, qdd, S);                       \
    }                                                                                        \
    ATTR void ball_sincos(const CoordMap& c, const double* q, int64_t N, double* S,          \
                          double* C) {                                                       \
        ball_sincos_body(c, q, N, S, C);                                                     \
    }                                                                                        \
    ATTR void columns_span(const ColumnCall& a, int64_t lo, int64_t hi, Workspace& W,        \
                           ColumnScan& scan) {                                               \
        columns_span_body(newton_euler_lanes_##SET, a, lo, hi, W, scan);                     \
    }                                                                                        \
    ATTR void gather_span(const Columns& cols, double* out, int64_t lo, int64_t hi,          \
                          ColumnScan& scan) {                                                \
        gather_span_body(cols, out, lo, hi, scan);                                           \
    }                                                                                        \
    ATTR void mass_columns(const Chain& m, const Columns& cols, const double* armature,      \
                           double* M, int64_t rs, int64_t cs, int64_t lo, int64_t hi,        \
                           Scratch& S, ColumnScan& scan) {                                   \
        mass_columns_body(m, cols, armature, M, rs, cs, lo, hi, S, scan);                    \
    }                                                                                        \
    ATTR void forward_columns(const Chain& m, const Columns& cols, const JointTerms& jt,      \
                              const double* vdot0, const double* g, double* out, int64_t rs, \
                              int64_t cs, uint8_t* ok, int64_t lo, int64_t hi, Scratch& S,   \
                              ColumnScan& scan) {                                            \
        forward_columns_body(m, cols, jt, vdot0, g, out, rs, cs, ok, lo, hi, S, scan);       \
    }                                                                                        \
    }
RNEA_FOR_THIS_ISA(RNEA_DRIVERS)
#undef RNEA_DRIVERS

}  // namespace rnea
