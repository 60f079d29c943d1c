// Featherstone's composite-rigid-body algorithm (CRBA: M(q)) and articulated-body algorithm
// (ABA: forward dynamics) on lanes, over the tree of kernel.hpp (Chain: parent[], tip, a
// floating base Gb), in the kernel's conventions: twists (w, v), wrenches (m, f), link
// frames {i}, T_{i,p} = [R | p] taking the parent's coordinates to {i}, so that a twist
// moves as Ad_T x and a wrench as Ad_T^T w; joint screw A_i (Featherstone's S_i) in {i};
// G_i (I_i) the spatial inertia in {i}. Featherstone, Rigid Body Dynamics Algorithms
// (2008), tables 6.2 (CRBA) and 7.1 (ABA); a floating base is the root body with its
// 6-dof "joint" (section 9.3), its coordinates the body twist of {b} in {b}.
//
// Operation order is fixed (no reassociation, -ffp-contract=off), so every ISA gives the
// same bits; the results differ from the n + 1 recursions of the Newton-Euler kernel
// (M column by column) by rounding only.
#pragma once

#include <cmath>
#include <cstdint>
#include <vector>

#include "drivers.hpp"
#include "kernel.hpp"

namespace rnea {

// The 6x6 inertias (symmetric) are stored row-major in 36 slots, of which only the upper
// triangle (column >= row) is written and read: entry (a, b) is at sym(a, b).
constexpr int sym(int a, int b) { return a <= b ? 6 * a + b : 6 * b + a; }
constexpr bool upper(int e) { return e % 6 >= e / 6; }

// o (3x3) = a b, row-major.
RNEA_INLINE void mul3(const double* a, const double* b, double* o) {
    RNEA_UNROLL
    for (int i = 0; i < 3; ++i) {
        RNEA_UNROLL
        for (int j = 0; j < 3; ++j)
            o[3 * i + j] = a[3 * i] * b[j] + a[3 * i + 1] * b[3 + j] + a[3 * i + 2] * b[6 + j];
    }
}

// o (3x3) = R^T X R, row-major.
RNEA_INLINE void rotate3(const double* R, const double* X, double* o) {
    double Y[9];  // X R
    mul3(X, R, Y);
    RNEA_UNROLL
    for (int i = 0; i < 3; ++i) {
        RNEA_UNROLL
        for (int j = 0; j < 3; ++j)
            o[3 * i + j] = R[i] * Y[j] + R[3 + i] * Y[3 + j] + R[6 + i] * Y[6 + j];
    }
}

// o (3x3) = X [p]x, row-major ([p]x = [[0, -p2, p1], [p2, 0, -p0], [-p1, p0, 0]]).
RNEA_INLINE void times_cross(const double* X, double p0, double p1, double p2, double* o) {
    RNEA_UNROLL
    for (int i = 0; i < 3; ++i) {
        const double x0 = X[3 * i], x1 = X[3 * i + 1], x2 = X[3 * i + 2];
        o[3 * i] = x1 * p2 - x2 * p1;
        o[3 * i + 1] = x2 * p0 - x0 * p2;
        o[3 * i + 2] = x0 * p1 - x1 * p0;
    }
}

// o (3x3) = [p]x X, row-major.
RNEA_INLINE void cross_times(double p0, double p1, double p2, const double* X, double* o) {
    RNEA_UNROLL
    for (int j = 0; j < 3; ++j) {
        const double x0 = X[j], x1 = X[3 + j], x2 = X[6 + j];
        o[j] = p1 * x2 - p2 * x1;
        o[3 + j] = p2 * x0 - p0 * x2;
        o[6 + j] = p0 * x1 - p1 * x0;
    }
}

// o (3x3) = R^T X R for a symmetric X: the upper triangle, mirrored (exactly symmetric).
RNEA_INLINE void rotate3_symmetric(const double* R, const double* X, double* o) {
    rotate3(R, X, o);
    o[3] = o[1];
    o[6] = o[2];
    o[7] = o[5];
}

// o (6x6) = Ad_T^T I Ad_T for lane r of T = [R | p] and a symmetric I (6x6, row-major),
// Featherstone's X^T I X: the inertia I of {i} seen in the parent's frame. With
// Ad_T = [[1, 0], [P, 1]] diag(R, R), P = [p]x, and I = [[A, B], [B^T, C]]:
// [[1, -P], [0, 1]] I [[1, 0], [P, 1]] = [[A + BP + (BP)^T - PCP, B - PC], [., C]],
// then each block X becomes R^T X R (the diagonal blocks exactly symmetric: A1 and C are).
RNEA_INLINE void congruence(const double* RNEA_RESTRICT T, int r, const double* I, double* o) {
    const double R[9] = {T[0 * B + r], T[1 * B + r], T[2 * B + r],
                         T[4 * B + r], T[5 * B + r], T[6 * B + r],
                         T[8 * B + r], T[9 * B + r], T[10 * B + r]};
    const double p0 = T[3 * B + r], p1 = T[7 * B + r], p2 = T[11 * B + r];
    double A[9], Bm[9], C[9];
    RNEA_UNROLL
    for (int a = 0; a < 3; ++a) {
        RNEA_UNROLL
        for (int b = 0; b < 3; ++b) {
            A[3 * a + b] = I[sym(a, b)];
            Bm[3 * a + b] = I[6 * a + 3 + b];
            C[3 * a + b] = I[sym(3 + a, 3 + b)];
        }
    }
    double BP[9], PC[9], PCP[9];
    times_cross(Bm, p0, p1, p2, BP);
    cross_times(p0, p1, p2, C, PC);
    times_cross(PC, p0, p1, p2, PCP);
    double A1[9], B1[9];
    RNEA_UNROLL
    for (int a = 0; a < 3; ++a) {
        RNEA_UNROLL
        for (int b = 0; b < 3; ++b) {
            A1[3 * a + b] = b < a ? A1[3 * b + a]  // the upper triangle, mirrored
                                  : A[3 * a + b] + BP[3 * a + b] + BP[3 * b + a] - PCP[3 * a + b];
            B1[3 * a + b] = Bm[3 * a + b] - PC[3 * a + b];
        }
    }
    double A2[9], B2[9], C2[9];
    rotate3_symmetric(R, A1, A2);
    rotate3(R, B1, B2);
    rotate3_symmetric(R, C, C2);
    RNEA_UNROLL
    for (int a = 0; a < 3; ++a) {
        RNEA_UNROLL
        for (int b = 0; b < 3; ++b) {
            o[6 * a + b] = A2[3 * a + b];  // the lower triangle is not used
            o[6 * a + 3 + b] = B2[3 * a + b];
            o[6 * (3 + a) + b] = 0.0;
            o[6 * (3 + a) + 3 + b] = C2[3 * a + b];
        }
    }
}

// The algorithms' workspace: the kernel's (q, qd, tau, T, V, Vd, F, X, Fe, Fb and its
// set_* helpers) and, per slot (0 the base), the 6x6 inertias I (n+1, 36, B) (composite
// in the CRBA, articulated in the ABA), and for the ABA U_i = I^A_i S_i (n, 6, B),
// D_i, u_i (n, B), the velocity-product accelerations c_i (n+1, 6, B), the base's
// applied wrench (6, B) and the rows' flags ok (B).
struct AlgoWork {
    Workspace W;
    std::vector<double> mem;
    double *I, *U, *D, *u, *cv, *wb, *ok, *Fc;
    explicit AlgoWork(int n)
        : W(n), mem(size_t(LANES) * (36 * size_t(n + 1) + 8 * size_t(n) + 6 * size_t(n + 1) +
                                     6 + 1 + 6) +
                    ALIGN_SPARE) {
        double* p = cache_aligned(mem.data());
        auto take = [&p](size_t count) { double* r = p; p += count; return r; };
        I = take(size_t(n + 1) * 36 * LANES);
        U = take(size_t(n) * 6 * LANES);
        D = take(size_t(n) * LANES);
        u = take(size_t(n) * LANES);
        cv = take(size_t(n + 1) * 6 * LANES);
        wb = take(6 * LANES);
        ok = take(LANES);
        Fc = take(6 * LANES);
    }
    double* Ii(int i) { return I + size_t(i) * 36 * B; }
    double* Ui(int j) { return U + size_t(j) * 6 * B; }
    double* ci(int i) { return cv + size_t(i) * 6 * B; }
};

// T_{i,p} of every link on lanes 0..nl-1 (and X_i = T_{i,0}, T_{i,s} with a floating
// base, with loads), as the kernel computes them.
RNEA_INLINE void transforms_lanes(const Chain& m, Workspace& W, int nl, bool poses) {
    const bool floating = m.Gb != nullptr;
    for (int i = 1; i <= m.n; ++i) {
        const int j = i - 1;
        const int p = m.parent[j] + 1;
        double* Ti = W.Ti(i);
        sincos_lanes(m.k[j], W.q + j * B, W.s, W.c, nl);
        screw_transform_lanes(m.C + 48 * j, W.s, W.c, W.q + j * B, Ti, nl);
        if (poses) {
            if (p || floating)
                compose_lanes(Ti, W.Xi(p), W.Xi(i), nl);
            else
                for (int e = 0; e < 12; ++e)
                    for (int r = 0; r < nl; ++r) W.Xi(i)[e * B + r] = Ti[e * B + r];
        }
    }
}

// I (36, B) = G on lanes 0..nl-1.
RNEA_INLINE void set_inertia(const double* G, double* RNEA_RESTRICT I, int nl) {
    for (int e = 0; e < 36; ++e) {
        if (!upper(e)) continue;
        const double g = G[e];
        double* out = I + e * B;
        for (int r = 0; r < nl; ++r) out[r] = g;
    }
}

// Ip (36, B) += Ad_T^T Ii Ad_T on lanes 0..nl-1.
RNEA_INLINE void push_inertia(const double* RNEA_RESTRICT T, const double* RNEA_RESTRICT Ii,
                              double* RNEA_RESTRICT Ip, int nl) {
    RNEA_LANES
    for (int r = 0; r < nl; ++r) {
        double x[36], o[36];
        RNEA_UNROLL
        for (int e = 0; e < 36; ++e) x[e] = upper(e) ? Ii[e * B + r] : 0.0;
        congruence(T, r, x, o);
        RNEA_UNROLL
        for (int e = 0; e < 36; ++e)
            if (upper(e)) Ip[e * B + r] += o[e];
    }
}

// f = X^T F for lane r of F (6, B), T = [R | p] the child's transform: the CRBA's column
// carried into the parent's frame; F keeps f for the next step up.
RNEA_INLINE void wrench_up(const double* RNEA_RESTRICT T, double* RNEA_RESTRICT F, int r,
                           double* f) {
    double x[6];
    RNEA_UNROLL
    for (int e = 0; e < 6; ++e) x[e] = F[e * B + r];
    ad_t_transpose(T, r, x, f);
    RNEA_UNROLL
    for (int e = 0; e < 6; ++e) F[e * B + r] = f[e];
}

// A rigid body's inertia G = [[Ibar, [h]x], [[h]x^T, m 1]] as its 10 numbers on lanes:
// (m, h0, h1, h2, Ibar00, Ibar01, Ibar02, Ibar11, Ibar12, Ibar22) (10, B).
RNEA_INLINE void set_rigid(const double* g, double* RNEA_RESTRICT I, int nl) {
    const double x[10] = {g[21], g[16], g[5], g[9], g[0], g[1], g[2], g[7], g[8], g[14]};
    for (int e = 0; e < 10; ++e)
        for (int r = 0; r < nl; ++r) I[e * B + r] = x[e];
}

// Ip (10, B) += Ad_T^T Ii Ad_T for rigid-body inertias (10, B) and T = [R | p]: the mass
// stays; h' = R^T y, y = h - m p; Ibar' = R^T A1 R with A1 = Ibar + HP + PH - m PP
// (H = [h]x, P = [p]x), entry (a, b) Ibar_ab + p_a y_b + h_a p_b, plus
// m (p . p) - 2 (h . p) on the diagonal: the general congruence's blocks for this form.
RNEA_INLINE void push_rigid(const double* RNEA_RESTRICT T, const double* RNEA_RESTRICT Ii,
                            double* RNEA_RESTRICT Ip, int nl) {
    RNEA_LANES
    for (int r = 0; r < nl; ++r) {
        const double R[9] = {T[0 * B + r], T[1 * B + r], T[2 * B + r],
                             T[4 * B + r], T[5 * B + r], T[6 * B + r],
                             T[8 * B + r], T[9 * B + r], T[10 * B + r]};
        const double p0 = T[3 * B + r], p1 = T[7 * B + r], p2 = T[11 * B + r];
        const double m = Ii[0 * B + r], h0 = Ii[1 * B + r], h1 = Ii[2 * B + r],
                     h2 = Ii[3 * B + r];
        const double y0 = h0 - m * p0, y1 = h1 - m * p1, y2 = h2 - m * p2;
        const double s = m * (p0 * p0 + p1 * p1 + p2 * p2) - 2.0 * (h0 * p0 + h1 * p1 + h2 * p2);
        double A1[9], A2[9];
        A1[0] = (Ii[4 * B + r] + (p0 * y0 + h0 * p0)) + s;
        A1[1] = Ii[5 * B + r] + (p0 * y1 + h0 * p1);
        A1[2] = Ii[6 * B + r] + (p0 * y2 + h0 * p2);
        A1[4] = (Ii[7 * B + r] + (p1 * y1 + h1 * p1)) + s;
        A1[5] = Ii[8 * B + r] + (p1 * y2 + h1 * p2);
        A1[8] = (Ii[9 * B + r] + (p2 * y2 + h2 * p2)) + s;
        A1[3] = A1[1];
        A1[6] = A1[2];
        A1[7] = A1[5];
        rotate3_symmetric(R, A1, A2);
        Ip[0 * B + r] += m;
        Ip[1 * B + r] += R[0] * y0 + R[3] * y1 + R[6] * y2;
        Ip[2 * B + r] += R[1] * y0 + R[4] * y1 + R[7] * y2;
        Ip[3 * B + r] += R[2] * y0 + R[5] * y1 + R[8] * y2;
        Ip[4 * B + r] += A2[0];
        Ip[5 * B + r] += A2[1];
        Ip[6 * B + r] += A2[2];
        Ip[7 * B + r] += A2[4];
        Ip[8 * B + r] += A2[5];
        Ip[9 * B + r] += A2[8];
    }
}

// Where the CRBA puts entry e = a nv + b of lane r's M: row r's own array (out[r][e]), or
// lane-major scratch (M[e B + r]: vector stores) for the driver to copy out by rows.
struct RowsOut {
    double* const* out;
    RNEA_INLINE_MEMBER void put(int r, int e, double v) const { out[r][e] = v; }
};
struct LanesOut {
    double* RNEA_RESTRICT M;
    int S = B;  // the lane stride: B, or fewer lanes a block for a large M (drivers.cpp)
    RNEA_INLINE_MEMBER void put(int r, int e, double v) const { M[e * S + r] = v; }
};

// The CRBA's entries e1 and e2 (M_ik and M_ki) of lanes 0..nl-1: F (6, B) carried up by
// X^T of the child joint k (Tk, of kind K: wrench_up without the kind's zero products),
// then its power on the ancestor's screw a.
template <int K, class Out>
RNEA_INLINE void ancestor_lanes(const double* RNEA_RESTRICT Tk, double* RNEA_RESTRICT F,
                                const double* RNEA_RESTRICT a, Out out, int e1, int e2,
                                int nl) {
    const double A[6] = {a[0], a[1], a[2], a[3], a[4], a[5]};
    RNEA_LANES
    for (int r = 0; r < nl; ++r) {
        double x[6], f[6];
        RNEA_UNROLL
        for (int e = 0; e < 6; ++e) x[e] = F[e * B + r];
        ad_t_transpose_k<K>(Tk, r, x, f);
        RNEA_UNROLL
        for (int e = 0; e < 6; ++e) F[e * B + r] = f[e];
        const double v = A[0] * f[0] + A[1] * f[1] + A[2] * f[2] + A[3] * f[3] + A[4] * f[4] +
                         A[5] * f[5];
        out.put(r, e1, v);
        out.put(r, e2, v);
    }
}

// ancestor_lanes of a child joint of kind k (a run-time value): the kind's instance.
template <class Out, int K = 0>
RNEA_INLINE void ancestor_kind(int k, const double* Tk, double* F, const double* a, Out out,
                               int e1, int e2, int nl) {
    if constexpr (K + 1 < JOINT_KINDS) {
        if (k == K)
            ancestor_lanes<K>(Tk, F, a, out, e1, e2, nl);
        else
            ancestor_kind<Out, K + 1>(k, Tk, F, a, out, e1, e2, nl);
    } else {
        ancestor_lanes<K>(Tk, F, a, out, e1, e2, nl);
    }
}

// CRBA (Featherstone table 6.2) on lanes 0..nl-1 of A.W (q set): row r's
// M(q) + diag(armature) into out (RowsOut or LanesOut) (nv, nv), row-major, nv = n (+ 6 with a floating
// base, its body twist first). Composite inertias I^c_i = G_i + sum over the children c
// of X_c^T I^c_c X_c, in {i}; then F = I^c_i S_i, M_ii = S_i . F, and up the ancestors
// k of i: F = X^T F, M_ik = M_ki = S_k . F (zero off the ancestor pairs: the tree's
// sparsity); with a floating base, F in {b} gives the base block's column, and
// M_bb = I^c_b. With Chain::rigid the composites are rigid bodies' 10 numbers (set_rigid,
// push_rigid), else 6x6 (set_inertia, push_inertia), as rnea.kernel.crba.
template <class Out>
RNEA_INLINE void crba_lanes(const Chain& m, const double* armature, AlgoWork& A, int nl,
                            Out out) {
    Workspace& W = A.W;
    const int n = m.n;
    const bool floating = m.Gb != nullptr;
    const int o = floating ? 6 : 0, nv = n + o;
    const bool rigid = m.rigid;  // composites as 10 numbers (rigid bodies), else 6x6
    transforms_lanes(m, W, nl, false);
    for (int j = 0; j < n; ++j) {
        if (rigid)
            set_rigid(m.G + 36 * j, A.Ii(j + 1), nl);
        else
            set_inertia(m.G + 36 * j, A.Ii(j + 1), nl);
    }
    if (floating) {
        if (rigid)
            set_rigid(m.Gb, A.Ii(0), nl);
        else
            set_inertia(m.Gb, A.Ii(0), nl);
    }
    for (int i = n; i >= 1; --i) {
        const int p = m.parent[i - 1] + 1;
        if (!(p || floating)) continue;
        if (rigid)
            push_rigid(W.Ti(i), A.Ii(i), A.Ii(p), nl);
        else
            push_inertia(W.Ti(i), A.Ii(i), A.Ii(p), nl);
    }
    bool chain = true;  // every pair of joints an ancestor pair: every entry written below
    for (int j = 0; j < n; ++j) chain = chain && m.parent[j] == j - 1;
    if (!chain)
        for (int r = 0; r < nl; ++r)
            for (int e = 0; e < nv * nv; ++e) out.put(r, e, 0.0);
    double* F = A.Fc;
    for (int j = 0; j < n; ++j) {
        const double* a = m.A + 6 * j;
        const double* Ic = A.Ii(j + 1);
        const double arm = armature[j];
        const int row = o + j;
        if (rigid) {
            // F = I^c S = (Ibar S_w + h x S_v, m S_v - h x S_w).
            RNEA_LANES
            for (int r = 0; r < nl; ++r) {
                const double* g = Ic + r;
                const double mc = g[0 * B], h0 = g[1 * B], h1 = g[2 * B], h2 = g[3 * B];
                const double i00 = g[4 * B], i01 = g[5 * B], i02 = g[6 * B], i11 = g[7 * B],
                             i12 = g[8 * B], i22 = g[9 * B];
                double f[6];
                f[0] = (i00 * a[0] + i01 * a[1] + i02 * a[2]) + (h1 * a[5] - h2 * a[4]);
                f[1] = (i01 * a[0] + i11 * a[1] + i12 * a[2]) + (h2 * a[3] - h0 * a[5]);
                f[2] = (i02 * a[0] + i12 * a[1] + i22 * a[2]) + (h0 * a[4] - h1 * a[3]);
                f[3] = mc * a[3] - (h1 * a[2] - h2 * a[1]);
                f[4] = mc * a[4] - (h2 * a[0] - h0 * a[2]);
                f[5] = mc * a[5] - (h0 * a[1] - h1 * a[0]);
                RNEA_UNROLL
                for (int x = 0; x < 6; ++x) F[x * B + r] = f[x];
                out.put(r, row * nv + row, a[0] * f[0] + a[1] * f[1] + a[2] * f[2] +
                                               a[3] * f[3] + a[4] * f[4] + a[5] * f[5] + arm);
            }
        } else {
            RNEA_LANES
            for (int r = 0; r < nl; ++r) {
                double f[6];
                RNEA_UNROLL
                for (int x = 0; x < 6; ++x) {
                    const double* g = Ic + r;
                    f[x] = g[sym(x, 0) * B] * a[0] + g[sym(x, 1) * B] * a[1] +
                           g[sym(x, 2) * B] * a[2] + g[sym(x, 3) * B] * a[3] +
                           g[sym(x, 4) * B] * a[4] + g[sym(x, 5) * B] * a[5];
                    F[x * B + r] = f[x];
                }
                out.put(r, row * nv + row, a[0] * f[0] + a[1] * f[1] + a[2] * f[2] +
                                               a[3] * f[3] + a[4] * f[4] + a[5] * f[5] + arm);
            }
        }
        int root = j;
        for (int k = j; m.parent[k] >= 0; k = m.parent[k]) {  // the ancestors' entries
            const int pk = m.parent[k];
            ancestor_kind(m.kind.empty() ? 0 : m.kind[k], W.Ti(k + 1), F, m.A + 6 * pk, out,
                          row * nv + o + pk, (o + pk) * nv + row, nl);
            root = pk;
        }
        if (floating) {  // F into {b}: the base's block of column j
            const double* Tk = W.Ti(root + 1);
            RNEA_LANES
            for (int r = 0; r < nl; ++r) {
                double f[6];
                wrench_up(Tk, F, r, f);
                RNEA_UNROLL
                for (int e = 0; e < 6; ++e) {
                    out.put(r, row * nv + e, f[e]);
                    out.put(r, e * nv + row, f[e]);
                }
            }
        }
    }
    if (floating && rigid) {
        const double* c = A.Ii(0);
        for (int r = 0; r < nl; ++r) {
            const double mc = c[0 * B + r], h0 = c[1 * B + r], h1 = c[2 * B + r],
                         h2 = c[3 * B + r];
            const double I3[9] = {c[4 * B + r], c[5 * B + r], c[6 * B + r],
                                  c[5 * B + r], c[7 * B + r], c[8 * B + r],
                                  c[6 * B + r], c[8 * B + r], c[9 * B + r]};
            // [h]x; 0 - h, not -h: no negative zeros
            const double H[9] = {0.0, 0.0 - h2, h1, h2, 0.0, 0.0 - h0, 0.0 - h1, h0, 0.0};
            for (int a = 0; a < 3; ++a)
                for (int b = 0; b < 3; ++b) {
                    out.put(r, a * nv + b, I3[3 * a + b]);
                    out.put(r, a * nv + 3 + b, H[3 * a + b]);
                    out.put(r, (3 + a) * nv + b, H[3 * b + a]);
                    out.put(r, (3 + a) * nv + 3 + b, a == b ? mc : 0.0);
                }
        }
    } else if (floating) {
        for (int r = 0; r < nl; ++r)
            for (int a = 0; a < 6; ++a)
                for (int b = 0; b < 6; ++b)  // the upper triangle, mirrored
                    out.put(r, a * nv + b, A.Ii(0)[(a < b ? 6 * a + b : 6 * b + a) * B + r]);
    }
}

// F (6, B) += -ad_V^T (G V) (the velocity-product wrench) for each lane's V; I = G.
template <class Inertia>
RNEA_INLINE void bias_lanes(const Inertia& G, const double* RNEA_RESTRICT Vi,
                            double* RNEA_RESTRICT Fi, int nl) {
    RNEA_LANES
    for (int r = 0; r < nl; ++r) {
        double v[6], P[6], t[6];
        get6(Vi, r, v);
        G.apply(v, P);
        cross_force<false>(v, P, nullptr, t);
        RNEA_UNROLL
        for (int e = 0; e < 6; ++e) Fi[e * B + r] += t[e];
    }
}

template <class Inertia>
RNEA_INLINE void bias_link(const Inertia& G, const double* Vi, double* Fi, int nl) {
    bias_lanes(G, Vi, Fi, nl);
}

// V_i = Ad_T V_p + S qd and c_i = ad_{V_i} S qd (Featherstone's c_i) on lanes 0..nl-1.
RNEA_INLINE void velocity_lanes(const double* RNEA_RESTRICT Ti, const double* RNEA_RESTRICT Vp,
                                const double* RNEA_RESTRICT a, const double* RNEA_RESTRICT qd,
                                double* RNEA_RESTRICT Vo, double* RNEA_RESTRICT co, int nl) {
    const double A[6] = {a[0], a[1], a[2], a[3], a[4], a[5]};
    RNEA_LANES
    for (int r = 0; r < nl; ++r) {
        const double qdi = qd[r];
        double x[6], o[6];
        RNEA_UNROLL
        for (int e = 0; e < 6; ++e) x[e] = Vp[e * B + r];
        ad_t(Ti, r, x, o);
        double V[6], c[6];
        RNEA_UNROLL
        for (int e = 0; e < 6; ++e) V[e] = o[e] + A[e] * qdi;
        RNEA_UNROLL
        for (int e = 0; e < 6; ++e) Vo[e * B + r] = V[e];
        ad_v(V, A, c);
        RNEA_UNROLL
        for (int e = 0; e < 6; ++e) co[e * B + r] = c[e] * qdi;
    }
}

// One link's step of the ABA's second pass on lanes 0..nl-1: U = I^A S, D = S . U +
// armature (Do holds 1 / D: one division, then products), u = u - S . p^A (u holding
// tau - friction), ok &= D > 0; and, when it has a parent (or the floating base),
// I^a = I^A - (U / D) U^T (its upper triangle, mirrored), p^a = p^A + I^a c + U u / D
// pushed as X^T I^a X and X^T p^a.
template <bool PUSH>
RNEA_INLINE void articulate_lanes(const double* RNEA_RESTRICT a, double arm,
                                  const double* RNEA_RESTRICT Ti, const double* RNEA_RESTRICT Ii,
                                  const double* RNEA_RESTRICT pi, const double* RNEA_RESTRICT ci,
                                  double* RNEA_RESTRICT Uo, double* RNEA_RESTRICT Do,
                                  double* RNEA_RESTRICT uo, double* RNEA_RESTRICT ok,
                                  double* RNEA_RESTRICT Ip, double* RNEA_RESTRICT pp, int nl) {
    RNEA_LANES
    for (int r = 0; r < nl; ++r) {
        double I[36], U[6], p[6];
        RNEA_UNROLL
        for (int e = 0; e < 36; ++e) I[e] = upper(e) ? Ii[e * B + r] : 0.0;
        RNEA_UNROLL
        for (int e = 0; e < 6; ++e) p[e] = pi[e * B + r];
        RNEA_UNROLL
        for (int x = 0; x < 6; ++x) {
            U[x] = I[sym(x, 0)] * a[0] + I[sym(x, 1)] * a[1] + I[sym(x, 2)] * a[2] +
                   I[sym(x, 3)] * a[3] + I[sym(x, 4)] * a[4] + I[sym(x, 5)] * a[5];
            Uo[x * B + r] = U[x];
        }
        const double D = a[0] * U[0] + a[1] * U[1] + a[2] * U[2] + a[3] * U[3] + a[4] * U[4] +
                         a[5] * U[5] + arm;
        const double u = uo[r] - (a[0] * p[0] + a[1] * p[1] + a[2] * p[2] + a[3] * p[3] +
                                  a[4] * p[4] + a[5] * p[5]);
        const double Dinv = 1.0 / D;  // one division; products by it below
        Do[r] = Dinv;
        uo[r] = u;
        ok[r] = D > 0.0 ? ok[r] : 0.0;
        if (PUSH) {
            double Ia[36], pa[6], o[36], w[6], UD[6];
            RNEA_UNROLL
            for (int x = 0; x < 6; ++x) UD[x] = U[x] * Dinv;
            RNEA_UNROLL
            for (int x = 0; x < 6; ++x) {
                RNEA_UNROLL
                for (int y = 0; y < 6; ++y)  // the upper triangle
                    Ia[6 * x + y] = y >= x ? I[6 * x + y] - UD[x] * U[y] : 0.0;
            }
            const double ud = u * Dinv;
            double c[6];
            RNEA_UNROLL
            for (int e = 0; e < 6; ++e) c[e] = ci[e * B + r];
            RNEA_UNROLL
            for (int x = 0; x < 6; ++x) {
                pa[x] = p[x] + (Ia[sym(x, 0)] * c[0] + Ia[sym(x, 1)] * c[1] +
                                Ia[sym(x, 2)] * c[2] + Ia[sym(x, 3)] * c[3] +
                                Ia[sym(x, 4)] * c[4] + Ia[sym(x, 5)] * c[5]) +
                        U[x] * ud;
            }
            congruence(Ti, r, Ia, o);
            RNEA_UNROLL
            for (int e = 0; e < 36; ++e)
                if (upper(e)) Ip[e * B + r] += o[e];
            ad_t_transpose(Ti, r, pa, w);
            RNEA_UNROLL
            for (int e = 0; e < 6; ++e) pp[e * B + r] += w[e];
        }
    }
}

// x (6,) = I^-1 y for lane r's symmetric I (36, B) by Cholesky; false if I is not
// positive definite (x then meaningless).
RNEA_INLINE bool solve6(const double* RNEA_RESTRICT Iw, int r, const double* y, double* x) {
    double L[36];
    bool good = true;
    RNEA_UNROLL
    for (int j = 0; j < 6; ++j) {
        double s = Iw[(6 * j + j) * B + r];
        RNEA_UNROLL
        for (int p = 0; p < j; ++p) s -= L[6 * j + p] * L[6 * j + p];
        good = good && s > 0.0;
        const double d = std::sqrt(s);
        L[6 * j + j] = d;
        RNEA_UNROLL
        for (int i = j + 1; i < 6; ++i) {
            double t = Iw[sym(i, j) * B + r];
            RNEA_UNROLL
            for (int p = 0; p < j; ++p) t -= L[6 * i + p] * L[6 * j + p];
            L[6 * i + j] = t / d;
        }
    }
    RNEA_UNROLL
    for (int i = 0; i < 6; ++i) {
        double s = y[i];
        RNEA_UNROLL
        for (int p = 0; p < i; ++p) s -= L[6 * i + p] * x[p];
        x[i] = s / L[6 * i + i];
    }
    RNEA_UNROLL
    for (int i = 5; i >= 0; --i) {
        double s = x[i];
        RNEA_UNROLL
        for (int p = i + 1; p < 6; ++p) s -= L[6 * p + i] * x[p];
        x[i] = s / L[6 * i + i];
    }
    return good;
}

// viscous qd + (qd >= 0 ? coulomb_pos : coulomb_neg) tanh(qd / vscale) + offset, with
// libm's tanh (kernel.reference.joint_friction on scalars uses math.tanh, the same
// function), in its order of operations.
RNEA_INLINE double friction(double viscous, double coulomb_pos, double coulomb_neg,
                            double offset, double vscale, double qd) {
    return viscous * qd + (qd >= 0.0 ? coulomb_pos : coulomb_neg) * std::tanh(qd / vscale) +
           offset;
}

// ABA (Featherstone table 7.1; section 9.3 for a floating base) on lanes 0..nl-1 of A.W:
// reads q, qd, tau (the joint torques), T[n+1], V[0], Vd[0] (the base's acceleration:
// vdot0, or the gravity part (0, -R^T g) with a floating base), F[n+1] (F_tip), X[0],
// Fe, Fb (with loads) and A.wb (the wrench applied on a floating base, in {b}); writes
// qdd, Vd[0] = the base's total acceleration (a floating base's Vdot_b + (0, -R^T g)),
// A.wb = Vdot_b (a floating base) and A.ok (1, or 0 where some D_i <= 0 or the base's I^A is not positive definite).
//   pass 1 (out): V_i, c_i; I^A_i = G_i, p^A_i = -ad_{V_i}^T G_i V_i - (the loads on i,
//     in {i}) (+ X_tip^T F_tip on the tip link);
//   pass 2 (in): U_i, D_i, u_i = tau_i - friction_i - S_i . p^A_i; the parent gets
//     X^T I^a X and X^T p^a;
//   pass 3 (out): a'_i = X a_p + c_i, qdd_i = (u_i - U_i . a'_i) / D_i, a_i = a'_i + S qdd;
//     a floating base first: a_b = (I^A_b)^-1 (w_b - p^A_b).
RNEA_INLINE void aba_lanes(const Chain& m, const JointTerms& jt, AlgoWork& A, int nl,
                           bool loads) {
    Workspace& W = A.W;
    const int n = m.n;
    const bool floating = m.Gb != nullptr;
    transforms_lanes(m, W, nl, loads);
    for (int i = 1; i <= n; ++i) {
        const int j = i - 1;
        const int p = m.parent[j] + 1;
        velocity_lanes(W.Ti(i), W.Vi(p), m.A + 6 * j, W.qd + j * B, W.Vi(i), A.ci(i), nl);
    }
    for (int i = floating ? 0 : 1; i <= n; ++i) {
        double* Fi = W.Fi(i);
        if (loads) {
            load_lanes(W.Xi(i), i ? W.Fej(i - 1) : W.Fb, Fi, nl);
        } else {
            for (int e = 0; e < 6; ++e)
                for (int r = 0; r < nl; ++r) Fi[e * B + r] = 0.0;
        }
        const double* G = i ? m.G + 36 * (i - 1) : m.Gb;
        const bool com = i ? (m.com >> (i - 1) & 1) : m.base_com;
        if (com)
            bias_link(ComInertia(G), W.Vi(i), Fi, nl);
        else
            bias_link(FullInertia(G), W.Vi(i), Fi, nl);
        set_inertia(G, A.Ii(i), nl);
    }
    carry_wrench_lanes<true>(W.Ti(n + 1), W.Fi(n + 1), W.Fi(m.tip + 1), nl);
    for (int j = 0; j < n; ++j) {
        const double vis = jt.viscous[j], cp = jt.coulomb[j], cn = jt.coulomb_neg[j],
                     off = jt.offset ? jt.offset[j] : 0.0, vs = jt.vscale[j];
        const double *tau = W.tau + j * B, *qd = W.qd + j * B;
        double* u = A.u + j * B;
        if (cp == 0.0 && cn == 0.0) {  // no Coulomb term: no tanh call (a tenth of a row's time)
            RNEA_LANES
            for (int r = 0; r < nl; ++r) u[r] = tau[r] - (vis * qd[r] + off);
        } else {
            RNEA_SCALAR_LIBM
            for (int r = 0; r < nl; ++r) u[r] = tau[r] - friction(vis, cp, cn, off, vs, qd[r]);
        }
    }
    // A non-finite q fails the row, as the Cholesky factor of M(q) did (x - x is 0 for
    // finite x only).
    for (int r = 0; r < nl; ++r) A.ok[r] = 1.0;
    for (int j = 0; j < n; ++j) {
        const double* q = W.q + j * B;
        for (int r = 0; r < nl; ++r) A.ok[r] = q[r] - q[r] == 0.0 ? A.ok[r] : 0.0;
    }
    for (int i = n; i >= 1; --i) {
        const int j = i - 1;
        const int p = m.parent[j] + 1;
        if (p || floating)
            articulate_lanes<true>(m.A + 6 * j, jt.armature[j], W.Ti(i), A.Ii(i), W.Fi(i),
                                   A.ci(i), A.Ui(j), A.D + j * B, A.u + j * B, A.ok, A.Ii(p),
                                   W.Fi(p), nl);
        else
            articulate_lanes<false>(m.A + 6 * j, jt.armature[j], W.Ti(i), A.Ii(i), W.Fi(i),
                                    A.ci(i), A.Ui(j), A.D + j * B, A.u + j * B, A.ok, nullptr,
                                    nullptr, nl);
    }
    if (floating) {
        const double *I0 = A.Ii(0), *p0 = W.Fi(0);
        double* a0 = W.Vdi(0);
        for (int r = 0; r < nl; ++r) {
            double y[6], x[6];
            RNEA_UNROLL
            for (int e = 0; e < 6; ++e) y[e] = A.wb[e * B + r] - p0[e * B + r];
            const bool good = solve6(I0, r, y, x);
            A.ok[r] = good ? A.ok[r] : 0.0;
            RNEA_UNROLL
            for (int e = 0; e < 6; ++e) {
                const double gravity = a0[e * B + r];
                a0[e * B + r] = x[e];
                A.wb[e * B + r] = x[e] - gravity;  // Vdot_b
            }
        }
    }
    for (int i = 1; i <= n; ++i) {
        const int j = i - 1;
        const int p = m.parent[j] + 1;
        const double* a = m.A + 6 * j;
        const double *Ti = W.Ti(i), *ap = W.Vdi(p), *c = A.ci(i), *U = A.Ui(j);
        const double *D = A.D + j * B, *u = A.u + j * B;
        double *ai = W.Vdi(i), *qdd = W.qdd + j * B;
        RNEA_LANES
        for (int r = 0; r < nl; ++r) {
            double x[6], o[6];
            get6(ap, r, x);
            ad_t(Ti, r, x, o);
            RNEA_UNROLL
            for (int e = 0; e < 6; ++e) o[e] += c[e * B + r];
            const double s = U[0 * B + r] * o[0] + U[1 * B + r] * o[1] + U[2 * B + r] * o[2] +
                             U[3 * B + r] * o[3] + U[4 * B + r] * o[4] + U[5 * B + r] * o[5];
            const double qddi = (u[r] - s) * D[r];  // D holds 1 / D_i
            qdd[r] = qddi;
            RNEA_UNROLL
            for (int e = 0; e < 6; ++e) ai[e * B + r] = o[e] + a[e] * qddi;
        }
    }
}

}  // namespace rnea
