// The Newton-Euler recursion of kernel.py on lanes, on a kinematic tree: the same
// equations, the same operation order (compiled with -ffp-contract=off: no fused
// multiply-adds), so the same bits.
//
// Constants (C-contiguous, as Model.kernel_constants):
//   C (n, 4, 12)  T_{i,p} = C[i,0] + sin(k_i q_i) C[i,1] + cos(k_i q_i) C[i,2] + q_i C[i,3]
//   k (n,)  A (n, 6)  G (n, 6, 6)  Ttip (12,) float64; parent (n,) int32; tip: see
//   kernel.py's module docstring.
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
#include "sincos.hpp"

namespace rnea {

// 72, not 64: one lane's components are then 576 bytes apart (9 cache lines), which
// spreads them over every set of the L1 cache; at 512 bytes they met in an eighth of
// the sets and pushed each other out (the one-lane calls of simulate most of all).
constexpr int LANES = 72;

// The model: a tree (a chain when parent[j] = j - 1 and tip = n - 1).
struct Chain {
    const double* C;
    const double* k;
    const double* A;
    const double* G;
    const double* Ttip;
    const int32_t* parent;  // lambda(j), 0-based, -1 the base; parent[j] < j
    int n;
    int tip;                     // the link {n+1} is attached to
    uint64_t com;                // bit i: G_i = diag(I, m 1) (kernel.py's _com_mask)
    std::vector<uint8_t> first;  // kernel.py's plan: link j's push into its parent assigns
    std::vector<int> bare;       // links nothing contributes to: accumulators start at 0
    const double* Gb = nullptr;  // a floating base's inertia (6, 6) in {b}; nullptr: fixed
    bool base_com = false;       // Gb = diag(I, m 1)
    bool rigid = false;          // every G (and Gb) a rigid body's: rigid_inertia()
};

// kernel.py's plan: first and bare from parent and tip (once per call).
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

    explicit Workspace(int n_)
        : n(n_),
          mem(size_t(LANES) * (4 * n_ + 2 + 30 * (n_ + 2) + 12 * (n_ + 1) + 6 * n_ + 6)) {
        double* p = mem.data();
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
            for (int e = 0; e < 6; ++e) f[e * LANES + r] = 0.0;
        }
    }

    // Lane r's loads: fext (n, 6), wrenches (m, f) on the links in {0} about its origin;
    // with a floating base (n + 1, 6), row 0 the base's.
    void set_loads(int r, const double* fext, bool floating = false) {
        const int o = floating ? 1 : 0;
        for (int j = 0; j < n; ++j) {
            double* f = Fej(j);
            for (int e = 0; e < 6; ++e) f[e * LANES + r] = fext[(j + o) * 6 + e];
        }
        if (floating)
            for (int e = 0; e < 6; ++e) Fb[e * LANES + r] = fext[e];
    }

    // The floating base's loads all zero (with zero_loads).
    void zero_base_load(int r) {
        for (int e = 0; e < 6; ++e) Fb[e * LANES + r] = 0.0;
    }

    // Lane r's floating base, after set_ends (kernel.py's _set_base): X[0] = T_{b,s} from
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
        const double R00 = 1.0 - 2.0 * (qy * qy + qz * qz);
        const double R01 = 2.0 * (qx * qy - qz * qw);
        const double R02 = 2.0 * (qx * qz + qy * qw);
        const double R10 = 2.0 * (qx * qy + qz * qw);
        const double R11 = 1.0 - 2.0 * (qx * qx + qz * qz);
        const double R12 = 2.0 * (qy * qz - qx * qw);
        const double R20 = 2.0 * (qx * qz - qy * qw);
        const double R21 = 2.0 * (qy * qz + qx * qw);
        const double R22 = 1.0 - 2.0 * (qx * qx + qy * qy);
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
        for (int e = 0; e < 6; ++e) V0[e * LANES + r] = twist[e];
        for (int e = 0; e < 3; ++e) Vd0[e * LANES + r] = dtwist[e];
        Vd0[3 * LANES + r] = dtwist[3] - (R00 * g[0] + R10 * g[1] + R20 * g[2]);
        Vd0[4 * LANES + r] = dtwist[4] - (R01 * g[0] + R11 * g[1] + R21 * g[2]);
        Vd0[5 * LANES + r] = dtwist[5] - (R02 * g[0] + R12 * g[1] + R22 * g[2]);
    }
};

constexpr int B = LANES;

// T_{i,i-1} = C0 + sin C1 + cos C2 + q C3 on lanes 0..nl-1.
RNEA_INLINE void transform_lanes(const double* RNEA_RESTRICT Cj, const double* RNEA_RESTRICT s,
                                 const double* RNEA_RESTRICT c, const double* RNEA_RESTRICT q,
                                 double* RNEA_RESTRICT Ti, int nl) {
    for (int e = 0; e < 12; ++e) {
        const double c0 = Cj[e], c1 = Cj[12 + e], c2 = Cj[24 + e], c3 = Cj[36 + e];
        double* RNEA_RESTRICT out = Ti + e * B;
        RNEA_LANES
        for (int r = 0; r < nl; ++r) out[r] = c0 + s[r] * c1 + c[r] * c2 + q[r] * c3;
    }
}

// Ad_T (x, y) for lane r of T = [R | p]: (R x, p x R x + R y).
RNEA_INLINE void ad_t(const double* RNEA_RESTRICT T, int r, const double* x, double* o) {
    const double x0 = x[0], x1 = x[1], x2 = x[2], y0 = x[3], y1 = x[4], y2 = x[5];
    const double t0 = T[0 * B + r], t1 = T[1 * B + r], t2 = T[2 * B + r];
    const double t4 = T[4 * B + r], t5 = T[5 * B + r], t6 = T[6 * B + r];
    const double t8 = T[8 * B + r], t9 = T[9 * B + r], t10 = T[10 * B + r];
    const double a0 = t0 * x0 + t1 * x1 + t2 * x2;
    const double a1 = t4 * x0 + t5 * x1 + t6 * x2;
    const double a2 = t8 * x0 + t9 * x1 + t10 * x2;
    const double b0 = t0 * y0 + t1 * y1 + t2 * y2;
    const double b1 = t4 * y0 + t5 * y1 + t6 * y2;
    const double b2 = t8 * y0 + t9 * y1 + t10 * y2;
    const double p0 = T[3 * B + r], p1 = T[7 * B + r], p2 = T[11 * B + r];
    o[0] = a0;
    o[1] = a1;
    o[2] = a2;
    o[3] = p1 * a2 - p2 * a1 + b0;
    o[4] = p2 * a0 - p0 * a2 + b1;
    o[5] = p0 * a1 - p1 * a0 + b2;
}

// V_i and Vdot_i on lanes 0..nl-1 (joint j = i - 1, screw a).
RNEA_INLINE void forward_lanes(const double* RNEA_RESTRICT Ti, const double* RNEA_RESTRICT Vp,
                               const double* RNEA_RESTRICT Vdp, const double* RNEA_RESTRICT a,
                               const double* RNEA_RESTRICT qd, const double* RNEA_RESTRICT qdd,
                               double* RNEA_RESTRICT Vo, double* RNEA_RESTRICT Vdo, int nl) {
    const double a0 = a[0], a1 = a[1], a2 = a[2], a3 = a[3], a4 = a[4], a5 = a[5];
    RNEA_LANES
    for (int r = 0; r < nl; ++r) {
        const double qdi = qd[r], qddi = qdd[r];
        double x[6], o[6];
        for (int e = 0; e < 6; ++e) x[e] = Vp[e * B + r];
        ad_t(Ti, r, x, o);
        double w0 = o[0], w1 = o[1], w2 = o[2], v0 = o[3], v1 = o[4], v2 = o[5];
        w0 += a0 * qdi;
        w1 += a1 * qdi;
        w2 += a2 * qdi;
        v0 += a3 * qdi;
        v1 += a4 * qdi;
        v2 += a5 * qdi;
        Vo[0 * B + r] = w0;
        Vo[1 * B + r] = w1;
        Vo[2 * B + r] = w2;
        Vo[3 * B + r] = v0;
        Vo[4 * B + r] = v1;
        Vo[5 * B + r] = v2;
        for (int e = 0; e < 6; ++e) x[e] = Vdp[e * B + r];
        ad_t(Ti, r, x, o);
        Vdo[0 * B + r] = o[0] + (w1 * a2 - w2 * a1) * qdi + a0 * qddi;
        Vdo[1 * B + r] = o[1] + (w2 * a0 - w0 * a2) * qdi + a1 * qddi;
        Vdo[2 * B + r] = o[2] + (w0 * a1 - w1 * a0) * qdi + a2 * qddi;
        Vdo[3 * B + r] = o[3] + (w1 * a5 - w2 * a4 + v1 * a2 - v2 * a1) * qdi + a3 * qddi;
        Vdo[4 * B + r] = o[4] + (w2 * a3 - w0 * a5 + v2 * a0 - v0 * a2) * qdi + a4 * qddi;
        Vdo[5 * B + r] = o[5] + (w0 * a4 - w1 * a3 + v0 * a1 - v1 * a0) * qdi + a5 * qddi;
    }
}

// G (x, y) for G = diag(I, m 1).
struct ComInertia {
    double g00, g01, g02, g10, g11, g12, g20, g21, g22, m;
    explicit ComInertia(const double* G)
        : g00(G[0]), g01(G[1]), g02(G[2]), g10(G[6]), g11(G[7]), g12(G[8]), g20(G[12]),
          g21(G[13]), g22(G[14]), m(G[21]) {}
    RNEA_INLINE_MEMBER void apply(const double* x, double* o) const {
        o[0] = g00 * x[0] + g01 * x[1] + g02 * x[2];
        o[1] = g10 * x[0] + g11 * x[1] + g12 * x[2];
        o[2] = g20 * x[0] + g21 * x[1] + g22 * x[2];
        o[3] = m * x[3];
        o[4] = m * x[4];
        o[5] = m * x[5];
    }
};

// G (x, y) for any 6x6 G.
struct FullInertia {
    double g[36];
    explicit FullInertia(const double* G) {
        for (int e = 0; e < 36; ++e) g[e] = G[e];
    }
    RNEA_INLINE_MEMBER void apply(const double* x, double* o) const {
        for (int a = 0; a < 6; ++a) {
            const double* row = g + 6 * a;
            o[a] = row[0] * x[0] + row[1] * x[1] + row[2] * x[2] + row[3] * x[3] +
                   row[4] * x[4] + row[5] * x[5];
        }
    }
};

// Ad_T^T (m, f) = (R^T (m - p x f), R^T f) for lane r of T = [R | p].
RNEA_INLINE void ad_t_transpose(const double* RNEA_RESTRICT T, int r, const double* x,
                                double* o) {
    const double x0 = x[0], x1 = x[1], x2 = x[2], f0 = x[3], f1 = x[4], f2 = x[5];
    const double p0 = T[3 * B + r], p1 = T[7 * B + r], p2 = T[11 * B + r];
    const double u0 = x0 - (p1 * f2 - p2 * f1);
    const double u1 = x1 - (p2 * f0 - p0 * f2);
    const double u2 = x2 - (p0 * f1 - p1 * f0);
    const double t0 = T[0 * B + r], t1 = T[1 * B + r], t2 = T[2 * B + r];
    const double t4 = T[4 * B + r], t5 = T[5 * B + r], t6 = T[6 * B + r];
    const double t8 = T[8 * B + r], t9 = T[9 * B + r], t10 = T[10 * B + r];
    o[0] = t0 * u0 + t4 * u1 + t8 * u2;
    o[1] = t1 * u0 + t5 * u1 + t9 * u2;
    o[2] = t2 * u0 + t6 * u1 + t10 * u2;
    o[3] = t0 * f0 + t4 * f1 + t8 * f2;
    o[4] = t1 * f0 + t5 * f1 + t9 * f2;
    o[5] = t2 * f0 + t6 * f1 + t10 * f2;
}

// What a finished link does with its share Ad_{T_{i,p}}^T F_i of its parent's wrench.
enum Push { NO_PUSH = 0, ASSIGN = 1, ADD = 2 };

// Lanes 0..nl-1 of link i (kernel.py's _backward_lanes): F_i = Fi + G_i Vdot_i -
// ad_{V_i}^T (G_i V_i), Fi holding what the children, the tip and the loads contribute;
// tau = F_i . A_i; then Ad_{T_{i,p}}^T F_i assigned or added to the parent's Fp.
template <class Inertia, int PUSH>
RNEA_INLINE void backward_lanes(const Inertia& G, const double* RNEA_RESTRICT a,
                                const double* RNEA_RESTRICT Ti, const double* RNEA_RESTRICT Vi,
                                const double* RNEA_RESTRICT Vdi, double* RNEA_RESTRICT Fi,
                                double* RNEA_RESTRICT Fp, double* RNEA_RESTRICT tau, int nl) {
    const double a0 = a[0], a1 = a[1], a2 = a[2], a3 = a[3], a4 = a[4], a5 = a[5];
    RNEA_LANES
    for (int r = 0; r < nl; ++r) {
        double v[6], P[6], x[6], g[6];
        for (int e = 0; e < 6; ++e) v[e] = Vi[e * B + r];
        G.apply(v, P);
        for (int e = 0; e < 6; ++e) x[e] = Vdi[e * B + r];
        G.apply(x, g);
        const double w0 = v[0], w1 = v[1], w2 = v[2], v0 = v[3], v1 = v[4], v2 = v[5];
        double m0 = Fi[0 * B + r], m1 = Fi[1 * B + r], m2 = Fi[2 * B + r];
        double f0 = Fi[3 * B + r], f1 = Fi[4 * B + r], f2 = Fi[5 * B + r];
        // -ad_V^T P = (w x P_m + v x P_f, w x P_f)
        m0 += g[0] + w1 * P[2] - w2 * P[1] + v1 * P[5] - v2 * P[4];
        m1 += g[1] + w2 * P[0] - w0 * P[2] + v2 * P[3] - v0 * P[5];
        m2 += g[2] + w0 * P[1] - w1 * P[0] + v0 * P[4] - v1 * P[3];
        f0 += g[3] + w1 * P[5] - w2 * P[4];
        f1 += g[4] + w2 * P[3] - w0 * P[5];
        f2 += g[5] + w0 * P[4] - w1 * P[3];
        Fi[0 * B + r] = m0;
        Fi[1 * B + r] = m1;
        Fi[2 * B + r] = m2;
        Fi[3 * B + r] = f0;
        Fi[4 * B + r] = f1;
        Fi[5 * B + r] = f2;
        tau[r] = m0 * a0 + m1 * a1 + m2 * a2 + f0 * a3 + f1 * a4 + f2 * a5;
        if (PUSH != NO_PUSH) {
            const double w[6] = {m0, m1, m2, f0, f1, f2};
            double o[6];
            ad_t_transpose(Ti, r, w, o);
            for (int e = 0; e < 6; ++e) {
                if (PUSH == ASSIGN)
                    Fp[e * B + r] = o[e];
                else
                    Fp[e * B + r] += o[e];
            }
        }
    }
}

// Lanes 0..nl-1 of a floating base (kernel.py's _base_lanes): F_b = F[0] + G_b Vdot_0 -
// ad_{V_0}^T (G_b V_0), its residual wrench in {b}.
template <class Inertia>
RNEA_INLINE void base_lanes(const Inertia& G, const double* RNEA_RESTRICT Vi,
                            const double* RNEA_RESTRICT Vdi, double* RNEA_RESTRICT Fi, int nl) {
    RNEA_LANES
    for (int r = 0; r < nl; ++r) {
        double v[6], P[6], x[6], g[6];
        for (int e = 0; e < 6; ++e) v[e] = Vi[e * B + r];
        G.apply(v, P);
        for (int e = 0; e < 6; ++e) x[e] = Vdi[e * B + r];
        G.apply(x, g);
        const double w0 = v[0], w1 = v[1], w2 = v[2], v0 = v[3], v1 = v[4], v2 = v[5];
        double m0 = Fi[0 * B + r], m1 = Fi[1 * B + r], m2 = Fi[2 * B + r];
        double f0 = Fi[3 * B + r], f1 = Fi[4 * B + r], f2 = Fi[5 * B + r];
        m0 += g[0] + w1 * P[2] - w2 * P[1] + v1 * P[5] - v2 * P[4];
        m1 += g[1] + w2 * P[0] - w0 * P[2] + v2 * P[3] - v0 * P[5];
        m2 += g[2] + w0 * P[1] - w1 * P[0] + v0 * P[4] - v1 * P[3];
        f0 += g[3] + w1 * P[5] - w2 * P[4];
        f1 += g[4] + w2 * P[3] - w0 * P[5];
        f2 += g[5] + w0 * P[4] - w1 * P[3];
        Fi[0 * B + r] = m0;
        Fi[1 * B + r] = m1;
        Fi[2 * B + r] = m2;
        Fi[3 * B + r] = f0;
        Fi[4 * B + r] = f1;
        Fi[5 * B + r] = f2;
    }
}

template <class Inertia>
RNEA_INLINE void backward_link(const Inertia& G, const double* a, int push, Workspace& W, int i,
                               int p, double* tau, int nl) {
    double* Fp = W.Fi(p);
    if (push == ASSIGN)
        backward_lanes<Inertia, ASSIGN>(G, a, W.Ti(i), W.Vi(i), W.Vdi(i), W.Fi(i), Fp, tau, nl);
    else if (push == ADD)
        backward_lanes<Inertia, ADD>(G, a, W.Ti(i), W.Vi(i), W.Vdi(i), W.Fi(i), Fp, tau, nl);
    else
        backward_lanes<Inertia, NO_PUSH>(G, a, W.Ti(i), W.Vi(i), W.Vdi(i), W.Fi(i), Fp, tau, nl);
}

// Xi = Ti Xp on lanes 0..nl-1 (kernel.py's _compose): (R_T R_X, R_T p_X + p_T).
RNEA_INLINE void compose_lanes(const double* RNEA_RESTRICT Ti, const double* RNEA_RESTRICT Xp,
                               double* RNEA_RESTRICT Xi, int nl) {
    for (int a = 0; a < 3; ++a)
        for (int b = 0; b < 4; ++b) {
            const int e = 4 * a + b;
            const double *t0 = Ti + (4 * a) * B, *t1 = Ti + (4 * a + 1) * B,
                         *t2 = Ti + (4 * a + 2) * B;
            const double *x0 = Xp + b * B, *x1 = Xp + (4 + b) * B, *x2 = Xp + (8 + b) * B;
            double* out = Xi + e * B;
            if (b == 3) {
                const double* pt = Ti + e * B;
                RNEA_LANES
                for (int r = 0; r < nl; ++r)
                    out[r] = t0[r] * x0[r] + t1[r] * x1[r] + t2[r] * x2[r] + pt[r];
            } else {
                RNEA_LANES
                for (int r = 0; r < nl; ++r) out[r] = t0[r] * x0[r] + t1[r] * x1[r] + t2[r] * x2[r];
            }
        }
}

// Fi = -(the load fe, (m, f) in {0} about its origin, in {i}) on lanes 0..nl-1, with
// Xi = T_{i,0} = [R | p]: f_i = R f, m_i = R m + p x f_i (kernel.py's _load_lanes).
RNEA_INLINE void load_lanes(const double* RNEA_RESTRICT Xi, const double* RNEA_RESTRICT fe,
                            double* RNEA_RESTRICT Fi, int nl) {
    RNEA_LANES
    for (int r = 0; r < nl; ++r) {
        const double x[6] = {fe[3 * B + r], fe[4 * B + r], fe[5 * B + r],
                             fe[0 * B + r], fe[1 * B + r], fe[2 * B + r]};
        double o[6];
        ad_t(Xi, r, x, o);
        Fi[0 * B + r] = -o[3];
        Fi[1 * B + r] = -o[4];
        Fi[2 * B + r] = -o[5];
        Fi[3 * B + r] = -o[0];
        Fi[4 * B + r] = -o[1];
        Fi[5 * B + r] = -o[2];
    }
}

// The recursion on lanes 0..nl-1 of W (kernel.py's _newton_euler): reads q, qd, qdd,
// T[n+1], V[0], Vd[0], F[n+1] and, with loads, Fe; writes T, V, Vd, F at slots 1..n, tau
// (and X with loads). A floating base (m.Gb): reads X[0] too, writes F[0].
RNEA_INLINE void newton_euler_lanes(const Chain& m, Workspace& W, int nl, bool loads) {
    const int n = m.n;
    const bool floating = m.Gb != nullptr;
    for (int i = 1; i <= n; ++i) {
        const int j = i - 1;
        const int p = m.parent[j] + 1;
        double* Ti = W.Ti(i);
        sincos_lanes(m.k[j], W.q + j * B, W.s, W.c, nl);
        transform_lanes(m.C + 48 * j, W.s, W.c, W.q + j * B, Ti, nl);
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
    // Backward (see kernel.py): accumulators start as minus the loads, or with their first
    // contribution; links nothing contributes to start at zero.
    if (loads) {
        for (int j = 0; j < n; ++j) load_lanes(W.Xi(j + 1), W.Fej(j), W.Fi(j + 1), nl);
        if (floating) load_lanes(W.Xi(0), W.Fb, W.Fi(0), nl);
    } else {
        for (int j : m.bare) {
            double* f = W.Fi(j + 1);
            for (int e = 0; e < 6; ++e)
                for (int r = 0; r < nl; ++r) f[e * B + r] = 0.0;
        }
    }
    {
        const double* Ft = W.Fi(n + 1);
        const double* Tt = W.Ti(n + 1);
        double* Fo = W.Fi(m.tip + 1);
        for (int r = 0; r < nl; ++r) {
            double x[6], o[6];
            for (int e = 0; e < 6; ++e) x[e] = Ft[e * B + r];
            ad_t_transpose(Tt, r, x, o);
            if (loads)
                for (int e = 0; e < 6; ++e) Fo[e * B + r] += o[e];
            else
                for (int e = 0; e < 6; ++e) Fo[e * B + r] = o[e];
        }
    }
    // The inertia product and the push are chosen per link, outside the loops over lanes.
    for (int i = n; i >= 1; --i) {
        const int j = i - 1;
        const int p = m.parent[j] + 1;
        const int push = (p == 0 && !floating) ? NO_PUSH : (m.first[j] && !loads) ? ASSIGN : ADD;
        const double* Gj = m.G + 36 * j;
        if (m.com >> j & 1)
            backward_link(ComInertia(Gj), m.A + 6 * j, push, W, i, p, W.tau + j * B, nl);
        else
            backward_link(FullInertia(Gj), m.A + 6 * j, push, W, i, p, W.tau + j * B, nl);
    }
    if (floating) {  // the base last: its accumulator has all of the root links' shares
        if (m.base_com)
            base_lanes(ComInertia(m.Gb), W.Vi(0), W.Vdi(0), W.Fi(0), nl);
        else
            base_lanes(FullInertia(m.Gb), W.Vi(0), W.Vdi(0), W.Fi(0), nl);
    }
}

}  // namespace rnea
