// The spatial algebra every algorithm of the core is written with (Modern Robotics ch. 3
// and 8; Featherstone ch. 2): twists V = (w, v), wrenches F = (m, f), transforms
// T = [R | p] (row-major, 12 numbers) taking a frame's coordinates to the next one's.
//   Ad_T V    = (R w, p x R w + R v)                  a twist seen in the other frame
//   Ad_T^T F  = (R^T (m - p x f), R^T f)              a wrench carried back
//   ad_V a    = (w x a_w, w x a_v + v x a_w)          the twist cross product (crm)
//   -ad_V^T P = (w x P_m + v x P_f, w x P_f)          the wrench cross product (crf)
//   G V                                               a spatial inertia's product
//   T(q) = C0 + sin(k q) C1 + cos(k q) C2 + q C3      exp of a joint's screw, composed
//   exp, dexp^-1 on SE(3) for a floating base's chart.
// Arrays on lanes are structures of arrays: component e of lane r at [e * B + r]. Each
// function fixes its order of operations: with -ffp-contract=off every caller, every ISA,
// every lane gives the same bits.
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>

#include "platform.hpp"
#include "sincos.hpp"

namespace rnea {

// 72, not 64: one lane's components are then 576 bytes apart (9 cache lines), which
// spreads them over every set of the L1 cache; at 512 bytes they met in an eighth of
// the sets and pushed each other out (the one-lane calls of simulate most of all).
constexpr int LANES = 72;
constexpr int B = LANES;  // the lane stride of the workspaces

// Doubles a workspace allocates beyond its size, and the first 64-byte boundary in its
// memory: every lane row (LANES doubles, 9 cache lines) then starts on a cache line, so
// that no vector load straddles two, whichever allocation a kept workspace got.
constexpr size_t ALIGN_SPARE = 8;
inline double* cache_aligned(double* p) {
    return reinterpret_cast<double*>((reinterpret_cast<uintptr_t>(p) + 63) & ~uintptr_t(63));
}

// x (6,) = lane r of p (6, B); p's lane r = x.
RNEA_INLINE void get6(const double* RNEA_RESTRICT p, int r, double* x) {
    RNEA_UNROLL
    for (int e = 0; e < 6; ++e) x[e] = p[e * B + r];
}
RNEA_INLINE void put6(double* RNEA_RESTRICT p, int r, const double* x) {
    RNEA_UNROLL
    for (int e = 0; e < 6; ++e) p[e * B + r] = x[e];
}

// o = a x b (3,).
RNEA_INLINE void cross3(const double* a, const double* b, double* o) {
    o[0] = a[1] * b[2] - a[2] * b[1];
    o[1] = a[2] * b[0] - a[0] * b[2];
    o[2] = a[0] * b[1] - a[1] * b[0];
}

// o = Ad_T^T x for lane r of T = [R | p] (component stride S), x = (m, f):
// (R^T (m - p x f), R^T f).
RNEA_INLINE void ad_t_transpose(const double* RNEA_RESTRICT T, int64_t S, int64_t r,
                                const double* x, double* o) {
    const double x0 = x[0], x1 = x[1], x2 = x[2], f0 = x[3], f1 = x[4], f2 = x[5];
    const double p0 = T[3 * S + r], p1 = T[7 * S + r], p2 = T[11 * S + r];
    const double u0 = x0 - (p1 * f2 - p2 * f1);
    const double u1 = x1 - (p2 * f0 - p0 * f2);
    const double u2 = x2 - (p0 * f1 - p1 * f0);
    const double t0 = T[0 * S + r], t1 = T[1 * S + r], t2 = T[2 * S + r];
    const double t4 = T[4 * S + r], t5 = T[5 * S + r], t6 = T[6 * S + r];
    const double t8 = T[8 * S + r], t9 = T[9 * S + r], t10 = T[10 * S + r];
    o[0] = t0 * u0 + t4 * u1 + t8 * u2;
    o[1] = t1 * u0 + t5 * u1 + t9 * u2;
    o[2] = t2 * u0 + t6 * u1 + t10 * u2;
    o[3] = t0 * f0 + t4 * f1 + t8 * f2;
    o[4] = t1 * f0 + t5 * f1 + t9 * f2;
    o[5] = t2 * f0 + t6 * f1 + t10 * f2;
}

// Ad_T^T x for lane r of a workspace's T (stride B).
RNEA_INLINE void ad_t_transpose(const double* RNEA_RESTRICT T, int r, const double* x,
                                double* o) {
    ad_t_transpose(T, B, r, x, o);
}

// Joint kinds: which entries of a joint's screw A and transform T_{i,p} are exact zeros
// whatever q, found once per model (kernel.hpp, joint_kind). Kind 0: none known, every
// product taken. Kind 1 + 9 z + 3 a + c (a, c < 3, z < 2): A = (w_a e_a, v) with v_a = 0
// (a revolute joint about axis a of its link's frame, wherever the frame's origin is),
// v = 0 too where z = 1 (the axis through the origin), and T_{i,p}'s rotation zero in
// row a but at column c and in column c but at row a (the home rotation takes axis a to
// an axis of the parent's frame). The *_k operations below leave out the products by
// those zeros: the same numbers as the full ones but for the sign of a zero result
// (x + 0 = x, 0 - x = -x) and for non-finite inputs (0 inf).
constexpr int JOINT_KINDS = 19;
constexpr int kind_axis(int K) { return (K - 1) % 9 / 3; }
constexpr bool t_nz(int K, int row, int col) {
    return K == 0 || ((row == kind_axis(K)) == (col == (K - 1) % 3));
}
constexpr bool a_nz(int K, int e) {
    return K == 0 || (e < 3 ? e == kind_axis(K) : K <= 9 && e - 3 != kind_axis(K));
}
// Component e of ad_V A has a term with a kept entry of A (ad_v's terms).
constexpr bool adv_nz(int K, int e) {
    return e == 0   ? a_nz(K, 2) || a_nz(K, 1)
           : e == 1 ? a_nz(K, 0) || a_nz(K, 2)
           : e == 2 ? a_nz(K, 1) || a_nz(K, 0)
           : e == 3 ? a_nz(K, 5) || a_nz(K, 4) || a_nz(K, 2) || a_nz(K, 1)
           : e == 4 ? a_nz(K, 3) || a_nz(K, 5) || a_nz(K, 0) || a_nz(K, 2)
                    : a_nz(K, 4) || a_nz(K, 3) || a_nz(K, 1) || a_nz(K, 0);
}

// A sum left to right without its structurally zero terms (nz false, a constant once
// inlined): the first kept term starts it, negated for a difference, as 0 + x and 0 - x.
struct Sum {
    double v;
    bool any;
};
RNEA_INLINE Sum plus(Sum s, bool nz, double x) {
    return !nz ? s : Sum{s.any ? s.v + x : x, true};
}
RNEA_INLINE Sum minus(Sum s, bool nz, double x) {
    return !nz ? s : Sum{s.any ? s.v - x : -x, true};
}
RNEA_INLINE double total(Sum s) { return s.any ? s.v : 0.0; }

// Row `row` of R (entries t0, t1, t2) times x, the kind's zeros left out.
template <int K, int ROW>
RNEA_INLINE double row_k(double t0, double t1, double t2, const double* x) {
    Sum s{0.0, false};
    s = plus(s, t_nz(K, ROW, 0), t0 * x[0]);
    s = plus(s, t_nz(K, ROW, 1), t1 * x[1]);
    s = plus(s, t_nz(K, ROW, 2), t2 * x[2]);
    return total(s);
}

// Column `col` of R (entries t0, t4, t8) times x, the kind's zeros left out.
template <int K, int COL>
RNEA_INLINE double col_k(double t0, double t4, double t8, const double* x) {
    Sum s{0.0, false};
    s = plus(s, t_nz(K, 0, COL), t0 * x[0]);
    s = plus(s, t_nz(K, 1, COL), t4 * x[1]);
    s = plus(s, t_nz(K, 2, COL), t8 * x[2]);
    return total(s);
}

// ad_t of a joint of kind K on one lane's T = [R | p] (t, 12 entries).
template <int K>
RNEA_INLINE void ad_t_vals(const double* t, const double* x, double* o) {
    const double a0 = row_k<K, 0>(t[0], t[1], t[2], x), b0 = row_k<K, 0>(t[0], t[1], t[2], x + 3);
    const double a1 = row_k<K, 1>(t[4], t[5], t[6], x), b1 = row_k<K, 1>(t[4], t[5], t[6], x + 3);
    const double a2 = row_k<K, 2>(t[8], t[9], t[10], x),
                 b2 = row_k<K, 2>(t[8], t[9], t[10], x + 3);
    const double p0 = t[3], p1 = t[7], p2 = t[11];
    o[0] = a0;
    o[1] = a1;
    o[2] = a2;
    o[3] = p1 * a2 - p2 * a1 + b0;
    o[4] = p2 * a0 - p0 * a2 + b1;
    o[5] = p0 * a1 - p1 * a0 + b2;
}

// t (12,) = lane r of T (stride B), the entries a joint of kind K has zero not read.
template <int K>
RNEA_INLINE void load_t(const double* RNEA_RESTRICT T, int r, double* t) {
    RNEA_UNROLL
    for (int e = 0; e < 12; ++e) t[e] = e % 4 == 3 || t_nz(K, e / 4, e % 4) ? T[e * B + r] : 0.0;
}

// o = Ad_T x for lane r of T = [R | p] (component stride S): (R x_w, p x R x_w + R x_v).
RNEA_INLINE void ad_t(const double* RNEA_RESTRICT T, int64_t S, int64_t r, const double* x,
                      double* o) {
    double t[12];
    RNEA_UNROLL
    for (int e = 0; e < 12; ++e) t[e] = T[e * S + r];
    ad_t_vals<0>(t, x, o);
}

// Ad_T x for lane r of a workspace's T (stride B).
RNEA_INLINE void ad_t(const double* RNEA_RESTRICT T, int r, const double* x, double* o) {
    ad_t(T, B, r, x, o);
}

// ad_t_transpose of a joint of kind K (lane r of T, stride B).
template <int K>
RNEA_INLINE void ad_t_transpose_k(const double* RNEA_RESTRICT T, int r, const double* x,
                                  double* o) {
    if constexpr (K == 0) {
        ad_t_transpose(T, B, r, x, o);
    } else {
        const double f0 = x[3], f1 = x[4], f2 = x[5];
        const double p0 = T[3 * B + r], p1 = T[7 * B + r], p2 = T[11 * B + r];
        const double u[3] = {x[0] - (p1 * f2 - p2 * f1), x[1] - (p2 * f0 - p0 * f2),
                             x[2] - (p0 * f1 - p1 * f0)};
        const double t0 = T[0 * B + r], t1 = T[1 * B + r], t2 = T[2 * B + r];
        const double t4 = T[4 * B + r], t5 = T[5 * B + r], t6 = T[6 * B + r];
        const double t8 = T[8 * B + r], t9 = T[9 * B + r], t10 = T[10 * B + r];
        o[0] = col_k<K, 0>(t0, t4, t8, u);
        o[1] = col_k<K, 1>(t1, t5, t9, u);
        o[2] = col_k<K, 2>(t2, t6, t10, u);
        o[3] = col_k<K, 0>(t0, t4, t8, x + 3);
        o[4] = col_k<K, 1>(t1, t5, t9, x + 3);
        o[5] = col_k<K, 2>(t2, t6, t10, x + 3);
    }
}

// ad_v(V, A) for the A of a joint of kind K (its zero entries left out).
template <int K>
RNEA_INLINE void ad_v_k(const double* V, const double* a, double* o) {
    o[0] = total(minus(plus({0.0, false}, a_nz(K, 2), V[1] * a[2]), a_nz(K, 1), V[2] * a[1]));
    o[1] = total(minus(plus({0.0, false}, a_nz(K, 0), V[2] * a[0]), a_nz(K, 2), V[0] * a[2]));
    o[2] = total(minus(plus({0.0, false}, a_nz(K, 1), V[0] * a[1]), a_nz(K, 0), V[1] * a[0]));
    o[3] = total(minus(plus(minus(plus({0.0, false}, a_nz(K, 5), V[1] * a[5]), a_nz(K, 4), V[2] * a[4]),
                            a_nz(K, 2), V[4] * a[2]),
                       a_nz(K, 1), V[5] * a[1]));
    o[4] = total(minus(plus(minus(plus({0.0, false}, a_nz(K, 3), V[2] * a[3]), a_nz(K, 5), V[0] * a[5]),
                            a_nz(K, 0), V[5] * a[0]),
                       a_nz(K, 2), V[3] * a[2]));
    o[5] = total(minus(plus(minus(plus({0.0, false}, a_nz(K, 4), V[0] * a[4]), a_nz(K, 3), V[1] * a[3]),
                            a_nz(K, 1), V[3] * a[1]),
                       a_nz(K, 0), V[4] * a[0]));
}

// a . A for the A of a joint of kind K, left to right, its zero entries left out.
template <int K>
RNEA_INLINE double dot6_k(const double* a, const double* A) {
    Sum s{0.0, false};
    RNEA_UNROLL
    for (int e = 0; e < 6; ++e) s = plus(s, a_nz(K, e), a[e] * A[e]);
    return total(s);
}

// o = ad_V a = [V] a (the twist cross product).
RNEA_INLINE void ad_v(const double* V, const double* a, double* o) {
    o[0] = V[1] * a[2] - V[2] * a[1];
    o[1] = V[2] * a[0] - V[0] * a[2];
    o[2] = V[0] * a[1] - V[1] * a[0];
    o[3] = V[1] * a[5] - V[2] * a[4] + V[4] * a[2] - V[5] * a[1];
    o[4] = V[2] * a[3] - V[0] * a[5] + V[5] * a[0] - V[3] * a[2];
    o[5] = V[0] * a[4] - V[1] * a[3] + V[3] * a[1] - V[4] * a[0];
}

// o = s + (-ad_V^T P) with START (s added first, then term by term), else o = -ad_V^T P:
// the wrench cross product (w x P_m + v x P_f, w x P_f).
template <bool START>
RNEA_INLINE void cross_force(const double* V, const double* P, const double* s, double* o) {
    const double w0 = V[0], w1 = V[1], w2 = V[2], v0 = V[3], v1 = V[4], v2 = V[5];
    if constexpr (START) {
        o[0] = s[0] + w1 * P[2] - w2 * P[1] + v1 * P[5] - v2 * P[4];
        o[1] = s[1] + w2 * P[0] - w0 * P[2] + v2 * P[3] - v0 * P[5];
        o[2] = s[2] + w0 * P[1] - w1 * P[0] + v0 * P[4] - v1 * P[3];
        o[3] = s[3] + w1 * P[5] - w2 * P[4];
        o[4] = s[4] + w2 * P[3] - w0 * P[5];
        o[5] = s[5] + w0 * P[4] - w1 * P[3];
    } else {
        o[0] = w1 * P[2] - w2 * P[1] + v1 * P[5] - v2 * P[4];
        o[1] = w2 * P[0] - w0 * P[2] + v2 * P[3] - v0 * P[5];
        o[2] = w0 * P[1] - w1 * P[0] + v0 * P[4] - v1 * P[3];
        o[3] = w1 * P[5] - w2 * P[4];
        o[4] = w2 * P[3] - w0 * P[5];
        o[5] = w0 * P[4] - w1 * P[3];
    }
}

// a . b (6,), summed left to right: a wrench's power on a twist, tau_i = F_i . A_i.
RNEA_INLINE double dot6(const double* a, const double* b) {
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2] + a[3] * b[3] + a[4] * b[4] + a[5] * b[5];
}

// Fp (6, B) += Ad_T^T f for lane r: a child's wrench pushed into its parent's.
RNEA_INLINE void push_wrench(const double* RNEA_RESTRICT T, int r, const double* f,
                             double* RNEA_RESTRICT Fp) {
    double o[6];
    ad_t_transpose(T, r, f, o);
    RNEA_UNROLL
    for (int e = 0; e < 6; ++e) Fp[e * B + r] += o[e];
}

// o += -ad_V^T P.
RNEA_INLINE void add_cross_force(const double* V, const double* P, double* o) {
    double t[6];
    cross_force<false>(V, P, nullptr, t);
    RNEA_UNROLL
    for (int e = 0; e < 6; ++e) o[e] += t[e];
}

// G x for G = diag(I, m 1) (a body's inertia about its centre of mass).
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

// G x for G = diag(I, m 1) with I diagonal (ComInertia without its zero products).
struct DiagInertia {
    double g00, g11, g22, m;
    explicit DiagInertia(const double* G) : g00(G[0]), g11(G[7]), g22(G[14]), m(G[21]) {}
    RNEA_INLINE_MEMBER void apply(const double* x, double* o) const {
        o[0] = g00 * x[0];
        o[1] = g11 * x[1];
        o[2] = g22 * x[2];
        o[3] = m * x[3];
        o[4] = m * x[4];
        o[5] = m * x[5];
    }
};

// G x for any 6x6 G (row-major).
struct FullInertia {
    double g[36];
    explicit FullInertia(const double* G) {
        RNEA_UNROLL
        for (int e = 0; e < 36; ++e) g[e] = G[e];
    }
    RNEA_INLINE_MEMBER void apply(const double* x, double* o) const {
        RNEA_UNROLL
        for (int a = 0; a < 6; ++a) {
            const double* row = g + 6 * a;
            o[a] = row[0] * x[0] + row[1] * x[1] + row[2] * x[2] + row[3] * x[3] +
                   row[4] * x[4] + row[5] * x[5];
        }
    }
};

// s + G Vdot - ad_V^T (G V) for lane r: a body's wrench (Newton-Euler), s what the rest
// contributes (children, tip, loads).
template <class Inertia>
RNEA_INLINE void body_wrench(const Inertia& G, const double* RNEA_RESTRICT Vi,
                             const double* RNEA_RESTRICT Vdi, int r, const double* s,
                             double* o) {
    double v[6], P[6], x[6], g[6];
    get6(Vi, r, v);
    G.apply(v, P);
    get6(Vdi, r, x);
    G.apply(x, g);
    double t[6];
    cross_force<true>(v, P, g, t);
    RNEA_UNROLL
    for (int e = 0; e < 6; ++e) o[e] = s[e] + t[e];
}

// Fp (6, B) = Ad_T^T Fc (ADD: +=) on lanes 0..nl-1, T and Fc on lanes: the tip's wrench
// F_{n+1} carried into the link that holds it.
template <bool ADD>
RNEA_INLINE void carry_wrench_lanes(const double* RNEA_RESTRICT T, const double* RNEA_RESTRICT Fc,
                                    double* RNEA_RESTRICT Fp, int nl) {
    RNEA_LANES
    for (int r = 0; r < nl; ++r) {
        double x[6], o[6];
        get6(Fc, r, x);
        ad_t_transpose(T, r, x, o);
        RNEA_UNROLL
        for (int e = 0; e < 6; ++e) {
            if (ADD)
                Fp[e * B + r] += o[e];
            else
                Fp[e * B + r] = o[e];
        }
    }
}

// Lane r of Fi (6, B) becomes Fi + G Vdot - ad_V^T (G V) (body_wrench), also in w.
template <class Inertia>
RNEA_INLINE void body_wrench_lane(const Inertia& G, const double* RNEA_RESTRICT Vi,
                                  const double* RNEA_RESTRICT Vdi, double* RNEA_RESTRICT Fi,
                                  int r, double* w) {
    double s[6];
    get6(Fi, r, s);
    body_wrench(G, Vi, Vdi, r, s, w);
    put6(Fi, r, w);
}

// out[r] = c0 + x[r] k on lanes 0..nl-1 (x[r] k alone where c0 = 0: 0 + y = y).
RNEA_INLINE void affine_lanes(double c0, const double* RNEA_RESTRICT x, double k,
                              double* RNEA_RESTRICT out, int nl) {
    if (c0 == 0.0) {
        RNEA_LANES
        for (int r = 0; r < nl; ++r) out[r] = x[r] * k;
    } else {
        RNEA_LANES
        for (int r = 0; r < nl; ++r) out[r] = c0 + x[r] * k;
    }
}

// T_{i,p}(q) = C0 + sin(k q) C1 + cos(k q) C2 + q C3 on lanes 0..nl-1, s and c the sines
// and cosines of k q (sincos_lanes): the exp of the joint's screw composed with the
// link's home transform, in the form Model.kernel_constants gives.
RNEA_INLINE void screw_transform_lanes(const double* RNEA_RESTRICT Cj,
                                       const double* RNEA_RESTRICT s,
                                       const double* RNEA_RESTRICT c,
                                       const double* RNEA_RESTRICT q, double* RNEA_RESTRICT Ti,
                                       int nl) {
    // Entry by entry, the terms with a zero coefficient left out (x + 0 = x but for the
    // sign of a zero): a revolute joint has no q term, and most entries lack a sine or a
    // cosine term or both. A constant entry keeps s * 0, NaN where q is not finite, as in
    // the full sum (s and c are NaN together).
    for (int e = 0; e < 12; ++e) {
        const double c0 = Cj[e], c1 = Cj[12 + e], c2 = Cj[24 + e], c3 = Cj[36 + e];
        double* RNEA_RESTRICT out = Ti + e * B;
        if (c3 != 0.0) {
            RNEA_LANES
            for (int r = 0; r < nl; ++r) out[r] = c0 + s[r] * c1 + c[r] * c2 + q[r] * c3;
        } else if (c1 == 0.0 && c2 == 0.0) {
            RNEA_LANES
            for (int r = 0; r < nl; ++r) out[r] = c0 + s[r] * 0.0;
        } else if (c2 == 0.0) {
            affine_lanes(c0, s, c1, out, nl);
        } else if (c1 == 0.0) {
            affine_lanes(c0, c, c2, out, nl);
        } else if (c0 == 0.0) {
            RNEA_LANES
            for (int r = 0; r < nl; ++r) out[r] = s[r] * c1 + c[r] * c2;
        } else {
            RNEA_LANES
            for (int r = 0; r < nl; ++r) out[r] = c0 + s[r] * c1 + c[r] * c2;
        }
    }
}

// Xi = Ti Xp on lanes 0..nl-1: (R_T R_X, R_T p_X + p_T).
RNEA_INLINE void compose_lanes(const double* RNEA_RESTRICT Ti, const double* RNEA_RESTRICT Xp,
                               double* RNEA_RESTRICT Xi, int nl) {
    RNEA_UNROLL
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
// Xi = T_{i,0} = [R | p]: f_i = R f, m_i = R m + p x f_i (Ad_X applied to (f, m)).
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

// R (row-major, 9) of the unit quaternion (qw, qx, qy, qz).
RNEA_INLINE void quat_rotation(double qw, double qx, double qy, double qz, double* R) {
    R[0] = 1.0 - 2.0 * (qy * qy + qz * qz);
    R[1] = 2.0 * (qx * qy - qz * qw);
    R[2] = 2.0 * (qx * qz + qy * qw);
    R[3] = 2.0 * (qx * qy + qz * qw);
    R[4] = 1.0 - 2.0 * (qx * qx + qz * qz);
    R[5] = 2.0 * (qy * qz - qx * qw);
    R[6] = 2.0 * (qx * qz - qy * qw);
    R[7] = 2.0 * (qy * qz + qx * qw);
    R[8] = 1.0 - 2.0 * (qx * qx + qy * qy);
}

// out (7,) = p0 exp([xi]) for a pose p0 (x, y, z, qw, qx, qy, qz) and a body twist xi
// (w, v), the quaternion renormalised (Modern Robotics 3.88 and the quaternion's exp).
RNEA_INLINE void exp_pose(const double* p0, const double* xi, double* out) {
    const double w0 = xi[0], w1 = xi[1], w2 = xi[2], v0 = xi[3], v1 = xi[4], v2 = xi[5];
    const double th2 = w0 * w0 + w1 * w1 + w2 * w2;
    double s, c, a, b;
    if (th2 < 1e-4) {
        s = 0.5 - th2 / 48.0 + th2 * th2 / 3840.0;
        c = 1.0 - th2 / 8.0 + th2 * th2 / 384.0;
        a = 0.5 - th2 / 24.0 + th2 * th2 / 720.0;
        b = 1.0 / 6.0 - th2 / 120.0 + th2 * th2 / 5040.0;
    } else {
        const double th = std::sqrt(th2);
        s = std::sin(0.5 * th) / th;
        c = std::cos(0.5 * th);
        a = (1.0 - std::cos(th)) / th2;
        b = (th - std::sin(th)) / (th2 * th);
    }
    const double c0 = w1 * v2 - w2 * v1, c1 = w2 * v0 - w0 * v2, c2 = w0 * v1 - w1 * v0;
    const double d0 = w1 * c2 - w2 * c1, d1 = w2 * c0 - w0 * c2, d2 = w0 * c1 - w1 * c0;
    const double e0 = v0 + a * c0 + b * d0, e1 = v1 + a * c1 + b * d1, e2 = v2 + a * c2 + b * d2;
    const double qw = p0[3], qx = p0[4], qy = p0[5], qz = p0[6];
    double R[9];
    quat_rotation(qw, qx, qy, qz, R);
    const double x = p0[0] + (R[0] * e0 + R[1] * e1 + R[2] * e2);
    const double y = p0[1] + (R[3] * e0 + R[4] * e1 + R[5] * e2);
    const double z = p0[2] + (R[6] * e0 + R[7] * e1 + R[8] * e2);
    const double sw0 = s * w0, sw1 = s * w1, sw2 = s * w2;
    const double nw = qw * c - (qx * sw0 + qy * sw1 + qz * sw2);
    const double nx = qw * sw0 + c * qx + (qy * sw2 - qz * sw1);
    const double ny = qw * sw1 + c * qy + (qz * sw0 - qx * sw2);
    const double nz = qw * sw2 + c * qz + (qx * sw1 - qy * sw0);
    const double d = std::sqrt(nw * nw + nx * nx + ny * ny + nz * nz);
    out[0] = x;
    out[1] = y;
    out[2] = z;
    out[3] = nw / d;
    out[4] = nx / d;
    out[5] = ny / d;
    out[6] = nz / d;
}

// out (nv,) = (dexp^-1_{-xi} V_b, qd) for x = (xi, q), u = (V_b, qd): the rate of a
// floating base's chart coordinates (to second order in xi: 1 + ad/2 + ad^2/12).
RNEA_INLINE void position_rate(const double* x, const double* u, double* out, int nv) {
    const double w0 = x[0], w1 = x[1], w2 = x[2], v0 = x[3], v1 = x[4], v2 = x[5];
    const double p0 = u[0], p1 = u[1], p2 = u[2], r0 = u[3], r1 = u[4], r2 = u[5];
    const double a0 = w1 * p2 - w2 * p1, a1 = w2 * p0 - w0 * p2, a2 = w0 * p1 - w1 * p0;
    const double a3 = (w1 * r2 - w2 * r1) + (v1 * p2 - v2 * p1);
    const double a4 = (w2 * r0 - w0 * r2) + (v2 * p0 - v0 * p2);
    const double a5 = (w0 * r1 - w1 * r0) + (v0 * p1 - v1 * p0);
    const double b0 = w1 * a2 - w2 * a1, b1 = w2 * a0 - w0 * a2, b2 = w0 * a1 - w1 * a0;
    const double b3 = (w1 * a5 - w2 * a4) + (v1 * a2 - v2 * a1);
    const double b4 = (w2 * a3 - w0 * a5) + (v2 * a0 - v0 * a2);
    const double b5 = (w0 * a4 - w1 * a3) + (v0 * a1 - v1 * a0);
    out[0] = p0 + 0.5 * a0 + b0 / 12.0;
    out[1] = p1 + 0.5 * a1 + b1 / 12.0;
    out[2] = p2 + 0.5 * a2 + b2 / 12.0;
    out[3] = r0 + 0.5 * a3 + b3 / 12.0;
    out[4] = r1 + 0.5 * a4 + b4 / 12.0;
    out[5] = r2 + 0.5 * a5 + b5 / 12.0;
    for (int i = 6; i < nv; ++i) out[i] = u[i];
}

}  // namespace rnea
