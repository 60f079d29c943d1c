// The Newton-Euler recursion (Modern Robotics section 8.3) on lanes, on a kinematic tree,
// over the operators of spatial.hpp: rnea.kernel.reference's equations in a fixed
// operation order (compiled with -ffp-contract=off: no fused multiply-adds), so the same
// bits on every ISA, thread count, lane and batch split.
//
// Constants (C-contiguous, as Model.kernel_constants):
//   C (n, 4, 12)  T_{i,p} = C[i,0] + sin(k_i q_i) C[i,1] + cos(k_i q_i) C[i,2] + q_i C[i,3]
//   k (n,)  A (n, 6)  G (n, 6, 6)  Ttip (12,) float64; parent (n,) int32; tip: see
//   rnea.kernel.reference's module docstring.
// Workspace of LANES lanes, structure of arrays (lane index fastest), slots as the links:
//   q, qd, qdd, tau (n, B); s, c (B,); T (n+2, 12, B); V, Vd, F (n+2, 6, B);
//   X (n+1, 12, B), Fe (n, 6, B) for the loads; Fb (6, B) the floating base's load.
// A floating base (Chain::Gb): slot 0 is the base {b}, V[0], Vd[0] and X[0] = T_{b,s} set
// per lane (set_base), F[0] its residual wrench (out).
#pragma once

#include <cmath>
#include <cstdint>
#include <vector>

#include "platform.hpp"
#include "spatial.hpp"

namespace rnea {

// The model: a tree (a chain when parent[j] = j - 1 and tip = n - 1).
struct Chain {
    // Model.kernel_constants: C (n, 4, 12), k (n,), A (n, 6), G (n, 6, 6), Ttip (12,)
    const double *C, *k, *A, *G, *Ttip;
    const int32_t* parent;  // lambda(j), 0-based, -1 the base; parent[j] < j
    int n;
    int tip;                     // the link {n+1} is attached to
    uint64_t com;                // bit i: G_i = diag(I, m 1) (rnea.kernel.reference.plan)
    std::vector<uint8_t> first;  // the plan: link j's push into its parent assigns
    std::vector<int> bare;       // links nothing contributes to: accumulators start at 0
    const double* Gb = nullptr;  // a floating base's inertia (6, 6) in {b}; nullptr: fixed
    bool base_com = false;       // Gb = diag(I, m 1)
    bool rigid = false;          // every G (and Gb) a rigid body's: rigid_inertia()
    // Per joint, read only where a call's joint flags (JointFlag) let the recursion skip
    // terms: massless[j] G_j = 0; T0 (n, 12) T_{i,p} at q = 0; ident[j] T0_j = identity.
    std::vector<uint8_t> massless, ident;
    std::vector<double> T0;
    // Per joint, its kind (spatial.hpp, JOINT_KINDS: the exact zeros of A and T_{i,p});
    // diag bit i: G_i = diag(I, m 1) with I diagonal (a subset of com). Empty kind: all 0.
    std::vector<uint8_t> kind;
    uint64_t diag = 0;
    // Per joint of a kind, its rotation's form (joint_rotation): 0 any, 1 or 2 each entry
    // of T_{i,p}'s rotation +-sin, +-cos or a constant, the cosines on the diagonal (1) or
    // the anti-diagonal (2) of the rows and columns but the kind's; no q term in T_{i,p}.
    std::vector<uint8_t> rot;
};

// What a call knows of a kernel joint by construction of its rows (a coordinate map's
// balls): STILL qd = qdd = 0 (no velocity-product or rate terms), HOME q = 0 (T_{i,p} =
// T0, no sines), GIVEN sin q and cos q staged in Workspace::sq, cq (k = 1; q itself not
// read). Off (nullptr flags) for every other call.
enum JointFlag : uint8_t { STILL = 1, HOME = 2, GIVEN = 4 };

// Joint j's kind (spatial.hpp): the last of 1..JOINT_KINDS-1 (the most zeros) whose zeros
// A[j] and every term C[j, 0..3] of T_{i,p} have exactly, else 0.
inline uint8_t joint_kind(const Chain& m, int j) {
    const double *a = m.A + 6 * j, *Cj = m.C + 48 * j;
    for (int K = JOINT_KINDS - 1; K >= 1; --K) {
        bool ok = true;
        for (int e = 0; e < 6; ++e) ok = ok && (a_nz(K, e) || a[e] == 0.0);
        for (int row = 0; row < 3; ++row)
            for (int col = 0; col < 3; ++col)
                if (!t_nz(K, row, col))
                    for (int t = 0; t < 4; ++t) ok = ok && Cj[12 * t + 4 * row + col] == 0.0;
                else  // no q term in the rotation (fused_forward_lanes)
                    ok = ok && Cj[36 + 4 * row + col] == 0.0;
        if (ok) return uint8_t(K);
    }
    return 0;
}

// Joint j's rotation form (Chain::rot) for its kind K >= 1: 1 or 2 where, in T_{i,p} =
// C0 + s C1 + c C2 + q C3, C3 = 0, the kind's (axis row, column) entry of the rotation is
// C0 alone, and each other nonzero rotation entry is +-s (C1 = +-1) or +-c (C2 = +-1)
// alone, the cosines on the diagonal (1: rows and columns taken in increasing order) or
// on the anti-diagonal (2) of that 2x2 block (the home rotation a signed permutation:
// most robots' frames); else 0.
inline uint8_t joint_rotation(const Chain& m, int j, int K) {
    const double* Cj = m.C + 48 * j;
    for (int e = 0; e < 12; ++e)
        if (Cj[36 + e] != 0.0) return 0;
    const int a = kind_axis(K), col = (K - 1) % 3;
    bool diag = true, anti = true;
    for (int row = 0; row < 3; ++row)
        for (int c = 0; c < 3; ++c) {
            const int e = 4 * row + c;
            const double c0 = Cj[e], c1 = Cj[12 + e], c2 = Cj[24 + e];
            if (!t_nz(K, row, c)) continue;
            if (row == a) {  // the kind's axis entry (c == col): a constant
                if (c1 != 0.0 || c2 != 0.0) return 0;
                continue;
            }
            const bool sine = c0 == 0.0 && c2 == 0.0 && (c1 == 1.0 || c1 == -1.0);
            const bool cosine = c0 == 0.0 && c1 == 0.0 && (c2 == 1.0 || c2 == -1.0);
            if (!sine && !cosine) return 0;
            // (row, c) on the block's diagonal: the first block row with the first block
            // column, or the second with the second
            const bool on_diag = (row == (a == 0 ? 1 : 0)) == (c == (col == 0 ? 1 : 0));
            diag = diag && on_diag == cosine;
            anti = anti && on_diag != cosine;
        }
    return diag ? 1 : anti ? 2 : 0;
}

// Chain::massless, T0, ident, kind, rot and diag from C, A and G (once per model; after
// C, k, A, G and com are set).
inline void joint_constants(Chain& m) {
    m.kind.assign(m.n, 0);
    m.rot.assign(m.n, 0);
    m.diag = 0;
    for (int j = 0; j < m.n; ++j) {
        m.kind[j] = joint_kind(m, j);
        if (m.kind[j] != 0) m.rot[j] = joint_rotation(m, j, m.kind[j]);
        const double* g = m.G + 36 * j;
        if ((m.com >> j & 1) && g[1] == 0.0 && g[2] == 0.0 && g[6] == 0.0 && g[8] == 0.0 &&
            g[12] == 0.0 && g[13] == 0.0)
            m.diag |= uint64_t(1) << j;
    }
    m.massless.assign(m.n, 0);
    m.ident.assign(m.n, 0);
    m.T0.assign(size_t(m.n) * 12, 0.0);
    for (int j = 0; j < m.n; ++j) {
        const double* g = m.G + 36 * j;
        bool zero = true;
        for (int e = 0; e < 36; ++e) zero = zero && g[e] == 0.0;
        m.massless[j] = zero;
        const double* Cj = m.C + 48 * j;
        bool id = true;
        for (int e = 0; e < 12; ++e) {  // screw_transform_lanes at s = 0, c = 1, q = 0
            const double t = Cj[e] + 0.0 * Cj[12 + e] + 1.0 * Cj[24 + e] + 0.0 * Cj[36 + e];
            m.T0[size_t(j) * 12 + e] = t;
            id = id && t == ((e == 0 || e == 5 || e == 10) ? 1.0 : 0.0);
        }
        m.ident[j] = id;
    }
}

// The plan (rnea.kernel.reference.plan): first and bare from parent and tip (once per
// model).
// A floating base takes the root links' pushes as a link takes its children's.
inline void tree_plan(Chain& m) {
    std::vector<uint8_t> has(m.n, 0);
    has[m.tip] = 1;  // the tip's wrench comes first
    bool has_base = false;
    m.first.assign(m.n, 0);
    for (int j = m.n - 1; j >= 0; --j) {
        const int p = m.parent[j];
        if (p >= 0) {
            m.first[j] = !has[p];
            has[p] = 1;
        } else if (m.Gb != nullptr) {
            m.first[j] = !has_base;
            has_base = true;
        }
    }
    m.bare.clear();
    for (int j = 0; j < m.n; ++j)
        if (!has[j]) m.bare.push_back(j);
}

// G (6, 6) read by its upper triangle has a rigid body's form [[Ibar, [h]x], [., m 1]]
// exactly (kernel.crba.rigid_inertia): the CRBA then carries the 10 numbers m, h, Ibar.
inline bool rigid_inertia(const double* g) {
    const double m = g[3 * 6 + 3];
    bool ok = g[4 * 6 + 4] == m && g[5 * 6 + 5] == m && g[3 * 6 + 4] == 0.0 &&
              g[3 * 6 + 5] == 0.0 && g[4 * 6 + 5] == 0.0;
    RNEA_UNROLL
    for (int a = 0; a < 3; ++a) {
        ok = ok && g[6 * a + 3 + a] == 0.0;
        for (int b = a + 1; b < 3; ++b) ok = ok && g[6 * a + 3 + b] == -g[6 * b + 3 + a];
    }
    return ok;
}

inline bool rigid_inertias(const double* G, int n) {
    bool ok = true;
    for (int i = 0; i < n; ++i) ok = ok && rigid_inertia(G + 36 * i);
    return ok;
}

// Bit i set where G_i = diag(I_i, m_i 1); links past the 62nd take the full product.
inline uint64_t com_mask(const double* G, int n) {
    uint64_t mask = 0;
    for (int i = 0; i < n && i < 62; ++i) {
        const double* g = G + 36 * i;
        const double m = g[3 * 6 + 3];
        bool com = g[4 * 6 + 4] == m && g[5 * 6 + 5] == m;
        RNEA_UNROLL
        for (int a = 0; a < 3; ++a)
            for (int b = 0; b < 3; ++b) {
                if (g[a * 6 + 3 + b] != 0.0 || g[(3 + a) * 6 + b] != 0.0)
                    com = false;
                else if (a != b && g[(3 + a) * 6 + 3 + b] != 0.0)
                    com = false;
            }
        if (com) mask |= uint64_t(1) << i;
    }
    return mask;
}

// One allocation per thread and call, none per row.
struct Workspace {
    int n;
    std::vector<double> mem;
    double *q, *qd, *qdd, *tau, *s, *c, *T, *V, *Vd, *F, *X, *Fe, *Fb;
    double *sq, *cq;  // (n, LANES) a GIVEN joint's sin q, cos q (staged with its rows)

    explicit Workspace(int n_)
        : n(n_),
          mem(size_t(LANES) * (6 * n_ + 2 + 30 * (n_ + 2) + 12 * (n_ + 1) + 6 * n_ + 6) +
              ALIGN_SPARE) {
        double* p = cache_aligned(mem.data());
        auto take = [&p](size_t count) { double* r = p; p += count; return r; };
        q = take(size_t(n) * LANES);
        qd = take(size_t(n) * LANES);
        qdd = take(size_t(n) * LANES);
        tau = take(size_t(n) * LANES);
        s = take(LANES);
        c = take(LANES);
        T = take(size_t(n + 2) * 12 * LANES);
        V = take(size_t(n + 2) * 6 * LANES);
        Vd = take(size_t(n + 2) * 6 * LANES);
        F = take(size_t(n + 2) * 6 * LANES);
        X = take(size_t(n + 1) * 12 * LANES);
        Fe = take(size_t(n) * 6 * LANES);
        Fb = take(6 * LANES);
        sq = take(size_t(n) * LANES);
        cq = take(size_t(n) * LANES);
    }
    double* Ti(int i) { return T + size_t(i) * 12 * LANES; }
    double* Vi(int i) { return V + size_t(i) * 6 * LANES; }
    double* Vdi(int i) { return Vd + size_t(i) * 6 * LANES; }
    double* Fi(int i) { return F + size_t(i) * 6 * LANES; }
    double* Xi(int i) { return X + size_t(i) * 12 * LANES; }
    double* Fej(int j) { return Fe + size_t(j) * 6 * LANES; }

    // Lane r's boundary values: V_0 = 0, Vdot_0 = vdot0, F_{n+1} = ftip, T_{n+1,n} = Ttip.
    void set_ends(int r, const double* vdot0, const double* ftip, const double* Ttip) {
        double *V0 = Vi(0), *Vd0 = Vdi(0), *Ft = Fi(n + 1), *Tt = Ti(n + 1);
        RNEA_UNROLL
        for (int e = 0; e < 6; ++e) {
            V0[e * LANES + r] = 0.0;
            Vd0[e * LANES + r] = vdot0[e];
            Ft[e * LANES + r] = ftip[e];
        }
        for (int e = 0; e < 12; ++e) Tt[e * LANES + r] = Ttip[e];
    }

    // set_ends on lanes 0..nl-1 but F_{n+1} (set per lane where ftip changes per row):
    // the constants written once per block, lane loops that vectorise.
    void set_block_ends(int nl, const double* vdot0, const double* Ttip) {
        double *V0 = Vi(0), *Vd0 = Vdi(0), *Tt = Ti(n + 1);
        RNEA_UNROLL
        for (int e = 0; e < 6; ++e) {
            const double a = vdot0[e];
            for (int r = 0; r < nl; ++r) {
                V0[e * LANES + r] = 0.0;
                Vd0[e * LANES + r] = a;
            }
        }
        for (int e = 0; e < 12; ++e) {
            const double a = Ttip[e];
            for (int r = 0; r < nl; ++r) Tt[e * LANES + r] = a;
        }
    }

    // Lane r's loads all zero (the mass-matrix columns of a call with loads).
    void zero_loads(int r) {
        for (int j = 0; j < n; ++j) {
            double* f = Fej(j);
            RNEA_UNROLL
            for (int e = 0; e < 6; ++e) f[e * LANES + r] = 0.0;
        }
    }

    // Lane r's loads: fext (n, 6), wrenches (m, f) on the links in {0} about its origin;
    // with a floating base (n + 1, 6), row 0 the base's.
    void set_loads(int r, const double* fext, bool floating = false) {
        const int o = floating ? 1 : 0;
        for (int j = 0; j < n; ++j) {
            double* f = Fej(j);
            RNEA_UNROLL
            for (int e = 0; e < 6; ++e) f[e * LANES + r] = fext[(j + o) * 6 + e];
        }
        if (floating)
            RNEA_UNROLL
            for (int e = 0; e < 6; ++e) Fb[e * LANES + r] = fext[e];
    }

    // The floating base's loads all zero (with zero_loads).
    void zero_base_load(int r) {
        RNEA_UNROLL
        for (int e = 0; e < 6; ++e) Fb[e * LANES + r] = 0.0;
    }

    // Lane r's floating base, after set_ends: X[0] = T_{b,s} from
    // pose (x, y, z, qw, qx, qy, qz), the quaternion normalised; V_0 = twist (w_b, v_b);
    // Vdot_0 = (dw_b, dv_b - R_sb^T g), gravity g (3,) in {s} as the base's acceleration.
    void set_base(int r, const double* pose, const double* twist, const double* dtwist,
                  const double* g) {
        double *X0 = Xi(0), *V0 = Vi(0), *Vd0 = Vdi(0);
        const double x = pose[0], y = pose[1], z = pose[2];
        double qw = pose[3], qx = pose[4], qy = pose[5], qz = pose[6];
        const double d = std::sqrt(qw * qw + qx * qx + qy * qy + qz * qz);
        qw = qw / d;
        qx = qx / d;
        qy = qy / d;
        qz = qz / d;
        double R[9];
        quat_rotation(qw, qx, qy, qz, R);
        const double R00 = R[0], R01 = R[1], R02 = R[2], R10 = R[3], R11 = R[4], R12 = R[5];
        const double R20 = R[6], R21 = R[7], R22 = R[8];
        // T_{b,s} = [R^T | -R^T p]
        X0[0 * LANES + r] = R00;
        X0[1 * LANES + r] = R10;
        X0[2 * LANES + r] = R20;
        X0[4 * LANES + r] = R01;
        X0[5 * LANES + r] = R11;
        X0[6 * LANES + r] = R21;
        X0[8 * LANES + r] = R02;
        X0[9 * LANES + r] = R12;
        X0[10 * LANES + r] = R22;
        X0[3 * LANES + r] = -(R00 * x + R10 * y + R20 * z);
        X0[7 * LANES + r] = -(R01 * x + R11 * y + R21 * z);
        X0[11 * LANES + r] = -(R02 * x + R12 * y + R22 * z);
        RNEA_UNROLL
        for (int e = 0; e < 6; ++e) V0[e * LANES + r] = twist[e];
        RNEA_UNROLL
        for (int e = 0; e < 3; ++e) Vd0[e * LANES + r] = dtwist[e];
        Vd0[3 * LANES + r] = dtwist[3] - (R00 * g[0] + R10 * g[1] + R20 * g[2]);
        Vd0[4 * LANES + r] = dtwist[4] - (R01 * g[0] + R11 * g[1] + R21 * g[2]);
        Vd0[5 * LANES + r] = dtwist[5] - (R02 * g[0] + R12 * g[1] + R22 * g[2]);
    }
};

// forward_lanes on lane r, T_{i,p} given as t (12,), A the screw.
template <int K>
RNEA_INLINE void forward_lane(const double* t, const double* RNEA_RESTRICT Vp,
                              const double* RNEA_RESTRICT Vdp, const double* A, double qdi,
                              double qddi, double* RNEA_RESTRICT Vo, double* RNEA_RESTRICT Vdo,
                              int r) {
    double x[6], o[6], V[6], c[6];
    RNEA_UNROLL
    for (int e = 0; e < 6; ++e) x[e] = Vp[e * B + r];
    ad_t_vals<K>(t, x, o);
    RNEA_UNROLL
    for (int e = 0; e < 6; ++e) V[e] = total(plus({o[e], true}, a_nz(K, e), A[e] * qdi));
    RNEA_UNROLL
    for (int e = 0; e < 6; ++e) Vo[e * B + r] = V[e];
    RNEA_UNROLL
    for (int e = 0; e < 6; ++e) x[e] = Vdp[e * B + r];
    ad_t_vals<K>(t, x, o);
    ad_v_k<K>(V, A, c);
    RNEA_UNROLL
    for (int e = 0; e < 6; ++e)
        Vdo[e * B + r] = total(
            plus(plus({o[e], true}, adv_nz(K, e), c[e] * qdi), a_nz(K, e), A[e] * qddi));
}

// V_i and Vdot_i on lanes 0..nl-1 (joint j = i - 1, screw a, of kind K), Modern Robotics
// (8.50), (8.51): V_i = Ad_{T_{i,p}} V_p + A_i qd_i,
//                 Vdot_i = Ad_{T_{i,p}} Vdot_p + ad_{V_i} A_i qd_i + A_i qdd_i.
template <int K = 0>
RNEA_INLINE void forward_lanes(const double* RNEA_RESTRICT Ti, const double* RNEA_RESTRICT Vp,
                               const double* RNEA_RESTRICT Vdp, const double* RNEA_RESTRICT a,
                               const double* RNEA_RESTRICT qd, const double* RNEA_RESTRICT qdd,
                               double* RNEA_RESTRICT Vo, double* RNEA_RESTRICT Vdo, int nl) {
    const double A[6] = {a[0], a[1], a[2], a[3], a[4], a[5]};
    RNEA_LANES
    for (int r = 0; r < nl; ++r) {
        double t[12];
        load_t<K>(Ti, r, t);
        forward_lane<K>(t, Vp, Vdp, A, qd[r], qdd[r], Vo, Vdo, r);
    }
}

// sincos_lanes, screw_transform_lanes and forward_lanes<K> in one loop over lanes, for a
// joint of kind K >= 1 (k, Cj its constants): T_{i,p} written to Ti, the sines and cosines
// kept in registers. The transform's entries as the full sum C0 + s C1 + c C2 + q C3
// without the kind's zero terms (its zeros s 0: NaN where q is not finite, as the sum),
// the same numbers as screw_transform_lanes but for the sign of a zero. False (and
// nothing to rely on written) where a lane's |k q| is past SINCOS_LIMIT or not finite.
// ROT (Chain::rot) 1 or 2: the rotation's entries as +-s, +-c or the constant alone
// (s C1, c C2 with C1, C2 = +-1, C0: the same numbers but for the sign of a zero), the
// translation's without its q term.
template <int K, int ROT = 0>
RNEA_INLINE bool fused_forward_lanes(double k, const double* RNEA_RESTRICT Cj,
                                     const double* RNEA_RESTRICT q,
                                     const double* RNEA_RESTRICT Vp,
                                     const double* RNEA_RESTRICT Vdp,
                                     const double* RNEA_RESTRICT a,
                                     const double* RNEA_RESTRICT qd,
                                     const double* RNEA_RESTRICT qdd, double* RNEA_RESTRICT Ti,
                                     double* RNEA_RESTRICT Vo, double* RNEA_RESTRICT Vdo,
                                     int nl) {
    const double A[6] = {a[0], a[1], a[2], a[3], a[4], a[5]};
    double c0[12], c1[12], c2[12], c3[12];
    RNEA_UNROLL
    for (int e = 0; e < 12; ++e) {
        c0[e] = Cj[e];
        c1[e] = Cj[12 + e];
        c2[e] = Cj[24 + e];
        c3[e] = Cj[36 + e];
    }
    int64_t beyond = 0;
    RNEA_LANES
    for (int r = 0; r < nl; ++r) {
        const double qi = q[r], qdi = qd[r], qddi = qdd[r];
        const double xk = k * qi;
        const bool in = std::fabs(xk) <= SINCOS_LIMIT;
        beyond |= in ? 0 : 1;
        double s, c;
        sincos_reduced(in ? xk : 0.0, s, c);
        const double z = s * 0.0;
        double t[12];
        RNEA_UNROLL
        for (int e = 0; e < 12; ++e) {
            const int row = e / 4, col = e % 4;
            if (col == 3)
                t[e] = ROT ? c0[e] + s * c1[e] + c * c2[e]
                           : c0[e] + s * c1[e] + c * c2[e] + qi * c3[e];
            else if (!t_nz(K, row, col))
                t[e] = z;
            else if (ROT == 0)
                t[e] = c0[e] + s * c1[e] + c * c2[e];
            else if (row == kind_axis(K))
                t[e] = c0[e];
            else  // the 2x2 block: cosines on its diagonal (ROT 1) or anti-diagonal (2)
                t[e] = ((row == (kind_axis(K) == 0 ? 1 : 0)) ==
                        (col == ((K - 1) % 3 == 0 ? 1 : 0))) == (ROT == 1)
                           ? c * c2[e]
                           : s * c1[e];
            Ti[e * B + r] = t[e];
        }
        forward_lane<K>(t, Vp, Vdp, A, qdi, qddi, Vo, Vdo, r);
    }
    return !beyond;
}

// fused_forward_lanes of a joint of kind k >= 1 and rotation form rot (run-time values):
// the instance, through Steps (see InlineSteps).
template <class Steps, int K = 1>
RNEA_INLINE bool fused_kind(int kind, int rot, double k, const double* Cj, const double* q,
                            const double* Vp, const double* Vdp, const double* a,
                            const double* qd, const double* qdd, double* Ti, double* Vo,
                            double* Vdo, int nl) {
    if constexpr (K < JOINT_KINDS) {
        if (kind != K)
            return fused_kind<Steps, K + 1>(kind, rot, k, Cj, q, Vp, Vdp, a, qd, qdd, Ti, Vo,
                                            Vdo, nl);
        if (rot == 1)
            return Steps::template fused<K, 1>(k, Cj, q, Vp, Vdp, a, qd, qdd, Ti, Vo, Vdo, nl);
        if (rot == 2)
            return Steps::template fused<K, 2>(k, Cj, q, Vp, Vdp, a, qd, qdd, Ti, Vo, Vdo, nl);
        return Steps::template fused<K, 0>(k, Cj, q, Vp, Vdp, a, qd, qdd, Ti, Vo, Vdo, nl);
    } else {
        return false;
    }
}

// forward_lanes of a STILL joint (qd = qdd = 0): V_i = Ad_{T_{i,p}} V_p,
// Vdot_i = Ad_{T_{i,p}} Vdot_p.
RNEA_INLINE void still_forward_lanes(const double* RNEA_RESTRICT Ti,
                                     const double* RNEA_RESTRICT Vp,
                                     const double* RNEA_RESTRICT Vdp, double* RNEA_RESTRICT Vo,
                                     double* RNEA_RESTRICT Vdo, int nl) {
    RNEA_LANES
    for (int r = 0; r < nl; ++r) {
        double x[6], o[6];
        RNEA_UNROLL
        for (int e = 0; e < 6; ++e) x[e] = Vp[e * B + r];
        ad_t(Ti, r, x, o);
        RNEA_UNROLL
        for (int e = 0; e < 6; ++e) Vo[e * B + r] = o[e];
        RNEA_UNROLL
        for (int e = 0; e < 6; ++e) x[e] = Vdp[e * B + r];
        ad_t(Ti, r, x, o);
        RNEA_UNROLL
        for (int e = 0; e < 6; ++e) Vdo[e * B + r] = o[e];
    }
}

// forward_lanes of a joint whose T_{i,p} is the identity: V_i = V_p + A_i qd_i,
// Vdot_i = Vdot_p + ad_{V_i} A_i qd_i + A_i qdd_i.
RNEA_INLINE void ident_forward_lanes(const double* RNEA_RESTRICT Vp,
                                     const double* RNEA_RESTRICT Vdp,
                                     const double* RNEA_RESTRICT a,
                                     const double* RNEA_RESTRICT qd,
                                     const double* RNEA_RESTRICT qdd, double* RNEA_RESTRICT Vo,
                                     double* RNEA_RESTRICT Vdo, int nl) {
    const double A[6] = {a[0], a[1], a[2], a[3], a[4], a[5]};
    RNEA_LANES
    for (int r = 0; r < nl; ++r) {
        const double qdi = qd[r], qddi = qdd[r];
        double V[6], c[6];
        RNEA_UNROLL
        for (int e = 0; e < 6; ++e) V[e] = Vp[e * B + r] + A[e] * qdi;
        RNEA_UNROLL
        for (int e = 0; e < 6; ++e) Vo[e * B + r] = V[e];
        ad_v(V, A, c);
        RNEA_UNROLL
        for (int e = 0; e < 6; ++e) Vdo[e * B + r] = Vdp[e * B + r] + c[e] * qdi + A[e] * qddi;
    }
}

// What a finished link does with its share Ad_{T_{i,p}}^T F_i of its parent's wrench.
enum Push { NO_PUSH = 0, ASSIGN = 1, ADD = 2 };

// backward_lanes (below) with the link's flags: MASSLESS (G_i = 0: F_i is what was pushed
// into it), IDENT (T_{i,p} the identity: its share is F_i itself); both false is the
// unflagged link, the same operations in the same order.
template <class Inertia, int PUSH, bool MASSLESS, bool IDENT, int K = 0, bool KEEP = true>
RNEA_INLINE void flagged_backward_lanes(const Inertia& G, const double* RNEA_RESTRICT a,
                                        const double* RNEA_RESTRICT Ti,
                                        const double* RNEA_RESTRICT Vi,
                                        const double* RNEA_RESTRICT Vdi,
                                        double* RNEA_RESTRICT Fi, double* RNEA_RESTRICT Fp,
                                        double* RNEA_RESTRICT tau, int nl) {
    const double A[6] = {a[0], a[1], a[2], a[3], a[4], a[5]};
    RNEA_LANES
    for (int r = 0; r < nl; ++r) {
        double w[6];
        if (MASSLESS) {
            get6(Fi, r, w);
        } else if (KEEP) {
            body_wrench_lane(G, Vi, Vdi, Fi, r, w);
        } else {  // F_i read by no one after its push
            double s[6];
            get6(Fi, r, s);
            body_wrench(G, Vi, Vdi, r, s, w);
        }
        tau[r] = dot6_k<K>(w, A);
        if (IDENT) {
            RNEA_UNROLL
            for (int e = 0; e < 6; ++e) {
                if (PUSH == ADD)
                    Fp[e * B + r] += w[e];
                else if (PUSH == ASSIGN)
                    Fp[e * B + r] = w[e];
            }
        } else if (PUSH != NO_PUSH) {
            double o[6];
            ad_t_transpose_k<K>(Ti, r, w, o);
            RNEA_UNROLL
            for (int e = 0; e < 6; ++e) {
                if (PUSH == ADD)
                    Fp[e * B + r] += o[e];
                else
                    Fp[e * B + r] = o[e];
            }
        }
    }
}

// Lanes 0..nl-1 of link i, Modern Robotics (8.52), (8.53): F_i = Fi + G_i Vdot_i -
// ad_{V_i}^T (G_i V_i), Fi holding what the children, the tip and the loads contribute;
// tau_i = F_i . A_i; then Ad_{T_{i,p}}^T F_i assigned or added to the parent's Fp.
template <class Inertia, int PUSH, int K = 0, bool KEEP = true>
RNEA_INLINE void backward_lanes(const Inertia& G, const double* RNEA_RESTRICT a,
                                const double* RNEA_RESTRICT Ti, const double* RNEA_RESTRICT Vi,
                                const double* RNEA_RESTRICT Vdi, double* RNEA_RESTRICT Fi,
                                double* RNEA_RESTRICT Fp, double* RNEA_RESTRICT tau, int nl) {
    flagged_backward_lanes<Inertia, PUSH, false, false, K, KEEP>(G, a, Ti, Vi, Vdi, Fi, Fp, tau,
                                                                 nl);
}

// Lanes 0..nl-1 of a floating base: F_b = F[0] + G_b Vdot_0 - ad_{V_0}^T (G_b V_0), its
// residual wrench in {b}.
template <class Inertia>
RNEA_INLINE void base_lanes(const Inertia& G, const double* RNEA_RESTRICT Vi,
                            const double* RNEA_RESTRICT Vdi, double* RNEA_RESTRICT Fi, int nl) {
    RNEA_LANES
    for (int r = 0; r < nl; ++r) {
        double w[6];
        body_wrench_lane(G, Vi, Vdi, Fi, r, w);
    }
}

template <class Inertia, int K = 0, bool KEEP = true>
RNEA_INLINE void backward_link(const Inertia& G, const double* a, int push, Workspace& W, int i,
                               int p, double* tau, int nl) {
    double* Fp = W.Fi(p);
    if (push == ASSIGN)
        backward_lanes<Inertia, ASSIGN, K, KEEP>(G, a, W.Ti(i), W.Vi(i), W.Vdi(i), W.Fi(i), Fp,
                                                 tau, nl);
    else if (push == ADD)
        backward_lanes<Inertia, ADD, K, KEEP>(G, a, W.Ti(i), W.Vi(i), W.Vdi(i), W.Fi(i), Fp, tau,
                                              nl);
    else
        backward_lanes<Inertia, NO_PUSH, K, KEEP>(G, a, W.Ti(i), W.Vi(i), W.Vdi(i), W.Fi(i), Fp,
                                                  tau, nl);
}

// How newton_euler_lanes reaches the steps of a joint kind K: inlined (InlineSteps), or,
// in a driver of one instruction set, through that set's out-of-line instances of the
// same steps (lanes.cpp): the recursion's function then stays small enough to compile in
// seconds, and a call per kind step and block of LANES rows costs nothing beside its work.
struct InlineSteps {
    template <int K, int ROT>
    RNEA_INLINE_MEMBER static bool fused(double k, const double* Cj, const double* q,
                                         const double* Vp, const double* Vdp, const double* a,
                                         const double* qd, const double* qdd, double* Ti,
                                         double* Vo, double* Vdo, int nl) {
        return fused_forward_lanes<K, ROT>(k, Cj, q, Vp, Vdp, a, qd, qdd, Ti, Vo, Vdo, nl);
    }
    template <int K>
    RNEA_INLINE_MEMBER static void forward(const double* Ti, const double* Vp, const double* Vdp,
                                           const double* a, const double* qd, const double* qdd,
                                           double* Vo, double* Vdo, int nl) {
        forward_lanes<K>(Ti, Vp, Vdp, a, qd, qdd, Vo, Vdo, nl);
    }
    template <class Inertia, int K, bool KEEP>
    RNEA_INLINE_MEMBER static void backward(const Inertia& G, const double* a, int push,
                                            Workspace& W, int i, int p, double* tau, int nl) {
        backward_link<Inertia, K, KEEP>(G, a, push, W, i, p, tau, nl);
    }
};

// forward_lanes of a joint of kind k (a run-time value): the kind's instance.
template <class Steps, int K = 1>
RNEA_INLINE void forward_kind(int k, const double* Ti, const double* Vp, const double* Vdp,
                              const double* a, const double* qd, const double* qdd, double* Vo,
                              double* Vdo, int nl) {
    if constexpr (K < JOINT_KINDS) {
        if (k == K)
            Steps::template forward<K>(Ti, Vp, Vdp, a, qd, qdd, Vo, Vdo, nl);
        else
            forward_kind<Steps, K + 1>(k, Ti, Vp, Vdp, a, qd, qdd, Vo, Vdo, nl);
    } else {
        Steps::template forward<0>(Ti, Vp, Vdp, a, qd, qdd, Vo, Vdo, nl);
    }
}

// backward_link of a joint of kind k (a run-time value): the kind's instance; KEEP false
// leaves F_i unwritten (its push holds it; no dump reads it).
template <class Steps, class Inertia, bool KEEP, int K = 1>
RNEA_INLINE void backward_kind(int k, const Inertia& G, const double* a, int push, Workspace& W,
                               int i, int p, double* tau, int nl) {
    if constexpr (K < JOINT_KINDS) {
        if (k == K)
            Steps::template backward<Inertia, K, KEEP>(G, a, push, W, i, p, tau, nl);
        else
            backward_kind<Steps, Inertia, KEEP, K + 1>(k, G, a, push, W, i, p, tau, nl);
    } else {
        Steps::template backward<Inertia, 0, KEEP>(G, a, push, W, i, p, tau, nl);
    }
}

template <class Steps, class Inertia>
RNEA_INLINE void backward_any(int k, bool keep, const Inertia& G, const double* a, int push,
                              Workspace& W, int i, int p, double* tau, int nl) {
    if (keep)
        backward_kind<Steps, Inertia, true>(k, G, a, push, W, i, p, tau, nl);
    else
        backward_kind<Steps, Inertia, false>(k, G, a, push, W, i, p, tau, nl);
}


template <class Inertia, bool MASSLESS, bool IDENT>
RNEA_INLINE void flagged_backward_push(const Inertia& G, const double* a, int push, Workspace& W,
                                       int i, int p, double* tau, int nl) {
    double* Fp = W.Fi(p);
    if (push == ASSIGN)
        flagged_backward_lanes<Inertia, ASSIGN, MASSLESS, IDENT>(G, a, W.Ti(i), W.Vi(i),
                                                                 W.Vdi(i), W.Fi(i), Fp, tau, nl);
    else if (push == ADD)
        flagged_backward_lanes<Inertia, ADD, MASSLESS, IDENT>(G, a, W.Ti(i), W.Vi(i), W.Vdi(i),
                                                              W.Fi(i), Fp, tau, nl);
    else
        flagged_backward_lanes<Inertia, NO_PUSH, MASSLESS, IDENT>(
            G, a, W.Ti(i), W.Vi(i), W.Vdi(i), W.Fi(i), Fp, tau, nl);
}

// Link i's backward step under the call's joint flags (see newton_euler_lanes).
template <class Inertia>
RNEA_INLINE void flagged_backward_link(const Inertia& G, const double* a, int push,
                                       bool massless, bool ident, Workspace& W, int i, int p,
                                       double* tau, int nl) {
    if (massless && ident)
        flagged_backward_push<Inertia, true, true>(G, a, push, W, i, p, tau, nl);
    else if (massless)
        flagged_backward_push<Inertia, true, false>(G, a, push, W, i, p, tau, nl);
    else if (ident)
        flagged_backward_push<Inertia, false, true>(G, a, push, W, i, p, tau, nl);
    else
        backward_link(G, a, push, W, i, p, tau, nl);
}

// The recursion on lanes 0..nl-1 of W (forward pass, then backward pass): reads q, qd, qdd,
// T[n+1], V[0], Vd[0], F[n+1] and, with loads, Fe; writes T, V, Vd, F at slots 1..n, tau
// (and X with loads). A floating base (m.Gb): reads X[0] too, writes F[0].
// flags (n,) JointFlag or nullptr: where the rows hold a joint still (STILL) or at q = 0
// (HOME), and then on massless links, the terms that are zero by construction are skipped
// (the same numbers but for the sign of a zero); poses false: T of a HOME joint whose T
// is the identity is left unwritten where nothing reads it (no loads, no dump), and
// without flags F at slots 1..n holds only what the children pushed (no dump reads it).
// Steps: how the joint kinds' steps are reached (InlineSteps).
template <class Steps = InlineSteps>
RNEA_INLINE void newton_euler_lanes(const Chain& m, Workspace& W, int nl, bool loads,
                                    const uint8_t* flags = nullptr, bool poses = true) {
    const int n = m.n;
    const bool floating = m.Gb != nullptr;
    const bool kinds = !m.kind.empty();
    for (int i = 1; i <= n; ++i) {
        const int j = i - 1;
        const int p = m.parent[j] + 1;
        double* Ti = W.Ti(i);
        const int f = flags != nullptr ? flags[j] : 0;
        const bool ident = (f & HOME) && m.ident[j];
        // T, V and Vdot in one pass where the joint has a kind (and no lane is past the
        // polynomials' range), else T then V and Vdot.
        const bool fused = f == 0 && kinds && m.kind[j] != 0 &&
                           fused_kind<Steps>(m.kind[j], m.rot.empty() ? 0 : m.rot[j], m.k[j],
                                             m.C + 48 * j, W.q + j * B, W.Vi(p),
                                      W.Vdi(p), m.A + 6 * j, W.qd + j * B, W.qdd + j * B, Ti,
                                      W.Vi(i), W.Vdi(i), nl);
        if (fused) {
        } else if (ident && !poses && !loads) {
            // T = 1 read by no one: neither the recursion (ident_forward_lanes,
            // flagged_backward_lanes) nor the loads' poses, nor a dump
        } else if (f & HOME) {
            const double* t0 = m.T0.data() + 12 * j;
            for (int e = 0; e < 12; ++e) {
                const double x = t0[e];
                for (int r = 0; r < nl; ++r) Ti[e * B + r] = x;
            }
        } else if (f & GIVEN) {
            screw_transform_lanes(m.C + 48 * j, W.sq + j * B, W.cq + j * B, W.q + j * B, Ti, nl);
        } else {
            sincos_lanes(m.k[j], W.q + j * B, W.s, W.c, nl);
            screw_transform_lanes(m.C + 48 * j, W.s, W.c, W.q + j * B, Ti, nl);
        }
        if (fused) {
        } else if (f & STILL)
            still_forward_lanes(Ti, W.Vi(p), W.Vdi(p), W.Vi(i), W.Vdi(i), nl);
        else if (ident)
            ident_forward_lanes(W.Vi(p), W.Vdi(p), m.A + 6 * j, W.qd + j * B, W.qdd + j * B,
                                W.Vi(i), W.Vdi(i), nl);
        else if (f == 0 && kinds)
            forward_kind<Steps>(m.kind[j], Ti, W.Vi(p), W.Vdi(p), m.A + 6 * j, W.qd + j * B,
                         W.qdd + j * B, W.Vi(i), W.Vdi(i), nl);
        else
            forward_lanes(Ti, W.Vi(p), W.Vdi(p), m.A + 6 * j, W.qd + j * B, W.qdd + j * B,
                          W.Vi(i), W.Vdi(i), nl);
        if (loads) {  // T_{i,0} = T_{i,p} T_{p,0}: the link poses, only for the loads
            if (p || floating)  // X[0] = T_{b,s} for a floating base
                compose_lanes(Ti, W.Xi(p), W.Xi(i), nl);
            else
                for (int e = 0; e < 12; ++e)
                    for (int r = 0; r < nl; ++r) W.Xi(i)[e * B + r] = Ti[e * B + r];
        }
    }
    // Backward: accumulators start as minus the loads, or with their first
    // contribution; links nothing contributes to start at zero.
    if (loads) {
        for (int j = 0; j < n; ++j) load_lanes(W.Xi(j + 1), W.Fej(j), W.Fi(j + 1), nl);
        if (floating) load_lanes(W.Xi(0), W.Fb, W.Fi(0), nl);
    } else {
        for (int j : m.bare) {
            double* f = W.Fi(j + 1);
            RNEA_UNROLL
            for (int e = 0; e < 6; ++e)
                for (int r = 0; r < nl; ++r) f[e * B + r] = 0.0;
        }
    }
    if (loads)
        carry_wrench_lanes<true>(W.Ti(n + 1), W.Fi(n + 1), W.Fi(m.tip + 1), nl);
    else
        carry_wrench_lanes<false>(W.Ti(n + 1), W.Fi(n + 1), W.Fi(m.tip + 1), nl);
    // The inertia product and the push are chosen per link, outside the loops over lanes.
    for (int i = n; i >= 1; --i) {
        const int j = i - 1;
        const int p = m.parent[j] + 1;
        const int push = (p == 0 && !floating) ? NO_PUSH : (m.first[j] && !loads) ? ASSIGN : ADD;
        const double* Gj = m.G + 36 * j;
        if (flags != nullptr) {
            const bool massless = m.massless[j], ident = (flags[j] & HOME) && m.ident[j];
            if (m.com >> j & 1)
                flagged_backward_link(ComInertia(Gj), m.A + 6 * j, push, massless, ident, W, i,
                                      p, W.tau + j * B, nl);
            else
                flagged_backward_link(FullInertia(Gj), m.A + 6 * j, push, massless, ident, W,
                                      i, p, W.tau + j * B, nl);
        } else {
            const int k = kinds ? m.kind[j] : 0;
            const bool keep = poses;  // F_i for a dump; else left as the children made it
            if (m.diag >> j & 1)
                backward_any<Steps>(k, keep, DiagInertia(Gj), m.A + 6 * j, push, W, i, p,
                             W.tau + j * B, nl);
            else if (m.com >> j & 1)
                backward_any<Steps>(k, keep, ComInertia(Gj), m.A + 6 * j, push, W, i, p, W.tau + j * B,
                             nl);
            else
                backward_any<Steps>(k, keep, FullInertia(Gj), m.A + 6 * j, push, W, i, p,
                             W.tau + j * B, nl);
        }
    }
    if (floating) {  // the base last: its accumulator has all of the root links' shares
        if (m.base_com)
            base_lanes(ComInertia(m.Gb), W.Vi(0), W.Vdi(0), W.Fi(0), nl);
        else
            base_lanes(FullInertia(m.Gb), W.Vi(0), W.Vdi(0), W.Fi(0), nl);
    }
}

}  // namespace rnea
