// Analytic derivatives of inverse dynamics by forward-mode propagation (derivatives.hpp).
//
// With T_{i,p}(q_i + e) = exp(-[A_i] e) T_{i,p}(q_i) (spatial.hpp's screw transforms), the
// recursion V_i = Ad_{T_i} V_p + A_i qd_i, Vdot_i = Ad_{T_i} Vdot_p + ad_{V_i} A_i qd_i +
// A_i qdd_i, F_i = sum_c Ad_{T_c}^T F_c + G_i Vdot_i - ad_{V_i}^T G_i V_i - L_i (L_i the
// load in {i}), tau_i = F_i . A_i differentiates, for a direction at joint j, into
//   head (i = j):  q_j:   dV = ad_{V_j} A_j,  dVdot = ad_{(Ad_{T_j} Vdot_p + qd_j dV)} A_j
//                  qd_j:  dV = A_j,           dVdot = ad_{V_j} A_j
//                  qdd_j: dV = 0,             dVdot = A_j
//   below j:       dV_i = Ad_{T_i} dV_p,  dVdot_i = Ad_{T_i} dVdot_p + qd_i ad_{dV_i} A_i
//   backward:      dF_i = sum_c (pushes) + G_i dVdot_i - ad_{dV_i}^T G_i V_i
//                         - ad_{V_i}^T G_i dV_i - dL_i,   d tau_i = dF_i . A_i,
//                  the push of j itself for q_j gaining Ad_{T_j}^T (-ad_{A_j}^T F_j);
//   loads (q_j):   X_i = T_{i,0} turns by Y_i = A_j carried into {i}, dL_i = ad_{Y_i}^T L_i.
// A floating base's coordinates are heads at the base slot (every link below them): its
// pose by a body twist xi (T_sb exp([xi] e)) turns gravity and the loads, its twist and
// its twist's derivative enter as V_0 and Vdot_0 do.
#include "derivatives.hpp"

#include "lanes.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <memory>
#include <vector>

namespace rnea {

namespace {

// The subtree (ascending, j first) and the ancestors (parent first) of each link.
struct Plan {
    std::vector<std::vector<int>> sub, anc;
    std::vector<int> all;
    explicit Plan(const Chain& m) : sub(m.n), anc(m.n) {
        for (int i = 0; i < m.n; ++i) {
            all.push_back(i);
            for (int p = i; p >= 0; p = m.parent[p]) sub[p].push_back(i);
            for (int p = m.parent[i]; p >= 0; p = m.parent[p]) anc[i].push_back(p);
        }
    }
};

// Per-thread derivative workspace: slots as Workspace's (0 the base, i = link i - 1).
struct DWork {
    std::vector<double> mem;
    double *dV, *dVd, *dF, *Y, *L;
    explicit DWork(int n) : mem(size_t(5) * (n + 2) * 6 * LANES + ALIGN_SPARE, 0.0) {
        const size_t s = size_t(n + 2) * 6 * LANES;
        dV = cache_aligned(mem.data());
        dVd = dV + s;
        dF = dVd + s;
        Y = dF + s;
        L = Y + s;
    }
    static size_t at(int slot) { return size_t(slot) * 6 * LANES; }
};


enum Kind { KQ = 0, KQD = 1, KQDD = 2 };

// The head of a joint direction at link slot s (parent slot ps).
template <int KIND>
RNEA_INLINE void head_joint(const Workspace& Wc, DWork& D, const double* a, int s, int ps,
                            const double* qd, bool loads, int nl) {
    Workspace& W = const_cast<Workspace&>(Wc);
    const double* Ts = W.Ti(s);
    const double *Vs = W.Vi(s), *Vdp = W.Vdi(ps);
    double *dV = D.dV + D.at(s), *dVd = D.dVd + D.at(s), *Y = D.Y + D.at(s);
    const double A[6] = {a[0], a[1], a[2], a[3], a[4], a[5]};
    RNEA_LANES
    for (int r = 0; r < nl; ++r) {
        double V[6], d[6], dd[6];
        if (KIND == KQ) {
            get6(Vs, r, V);
            ad_v(V, A, d);
            double x[6], u[6];
            get6(Vdp, r, x);
            ad_t(Ts, r, x, u);
            const double w = qd[r];
            for (int e = 0; e < 6; ++e) u[e] += w * d[e];
            ad_v(u, A, dd);
            if (loads) put6(Y, r, A);
        } else if (KIND == KQD) {
            get6(Vs, r, V);
            for (int e = 0; e < 6; ++e) d[e] = A[e];
            ad_v(V, A, dd);
        } else {
            for (int e = 0; e < 6; ++e) {
                d[e] = 0.0;
                dd[e] = A[e];
            }
        }
        put6(dV, r, d);
        put6(dVd, r, dd);
    }
}

// A link below the head: dV, dVdot (VEL: dV may be non-zero) and Y (TURN) carried down.
template <bool VEL, bool TURN>
RNEA_INLINE void carry(Workspace& W, DWork& D, const double* a, int s, int ps,
                       const double* qd, int nl) {
    const double* Ts = W.Ti(s);
    const double *dVp = D.dV + D.at(ps), *dVdp = D.dVd + D.at(ps), *Yp = D.Y + D.at(ps);
    double *dV = D.dV + D.at(s), *dVd = D.dVd + D.at(s), *Y = D.Y + D.at(s);
    const double A[6] = {a[0], a[1], a[2], a[3], a[4], a[5]};
    RNEA_LANES
    for (int r = 0; r < nl; ++r) {
        double x[6], d[6], dd[6];
        get6(dVdp, r, x);
        ad_t(Ts, r, x, dd);
        if (VEL) {
            get6(dVp, r, x);
            ad_t(Ts, r, x, d);
            double c[6];
            ad_v(d, A, c);
            const double w = qd[r];
            for (int e = 0; e < 6; ++e) dd[e] += w * c[e];
            put6(dV, r, d);
        }
        put6(dVd, r, dd);
        if (TURN) {
            get6(Yp, r, x);
            ad_t(Ts, r, x, d);
            put6(Y, r, d);
        }
    }
}

// Lane r's dF of a body: the pushes gathered in dF plus its own terms, G dVd, the
// velocity products' derivative (VEL) and the loads' turn (TURN).
template <class Inertia, bool VEL, bool TURN>
RNEA_INLINE void own_dF(const Inertia& G, const double* dF, const double* dVd, const double* Vs,
                        const double* dV, const double* Y, const double* L, int r, double* f) {
    double x[6], g[6];
    get6(dF, r, f);
    get6(dVd, r, x);
    G.apply(x, g);
    for (int e = 0; e < 6; ++e) f[e] += g[e];
    if (VEL) {
        double V[6], d[6], P[6];
        get6(Vs, r, V);
        get6(dV, r, d);
        G.apply(V, P);
        add_cross_force(d, P, f);
        G.apply(d, P);
        add_cross_force(V, P, f);
    }
    if (TURN) {  // -dL = -ad_Y^T L = ad_Y^T (-L), D.L holding -L
        double y[6], l[6], t[6] = {0, 0, 0, 0, 0, 0};
        get6(Y, r, y);
        get6(L, r, l);
        add_cross_force(y, l, t);
        for (int e = 0; e < 6; ++e) f[e] -= t[e];
    }
}

// The backward step of a link in the direction's subtree (slot s): dF from its pushes,
// its own terms, d tau into out (stride per lane), the push into slot ps (PUSH).
// HEADQ: the head of a q direction (its transform turns too).
template <class Inertia, bool VEL, bool TURN, bool HEADQ, bool PUSH>
RNEA_INLINE void back_sub(const Inertia& G, Workspace& W, DWork& D, const double* a, int s,
                          int ps, double* out, int64_t stride, int nl) {
    const double* Ts = W.Ti(s);
    const double *Vs = W.Vi(s), *Fs = W.Fi(s);
    const double *dV = D.dV + D.at(s), *dVd = D.dVd + D.at(s), *Y = D.Y + D.at(s),
                 *L = D.L + D.at(s);
    const double* dFs = D.dF + D.at(s);
    double* dFp = D.dF + D.at(ps);
    const double A[6] = {a[0], a[1], a[2], a[3], a[4], a[5]};
    RNEA_LANES
    for (int r = 0; r < nl; ++r) {
        double f[6];
        own_dF<Inertia, VEL, TURN>(G, dFs, dVd, Vs, dV, Y, L, r, f);
        out[r * stride] = dot6(f, A);
        if (PUSH) {
            if (HEADQ) {
                double F[6];
                get6(Fs, r, F);
                add_cross_force(A, F, f);
            }
            push_wrench(Ts, r, f, dFp);
        }
    }
}

// An ancestor of the head (slot s): only the push of its child on the path.
template <bool PUSH>
RNEA_INLINE void back_path(Workspace& W, DWork& D, const double* a, int s, int ps, double* out,
                           int64_t stride, int nl) {
    const double* dFs = D.dF + D.at(s);
    const double A[6] = {a[0], a[1], a[2], a[3], a[4], a[5]};
    RNEA_LANES
    for (int r = 0; r < nl; ++r) {
        double f[6];
        get6(dFs, r, f);
        out[r * stride] = dot6(f, A);
        if (PUSH) push_wrench(W.Ti(s), r, f, D.dF + D.at(ps));
    }
}

// The floating base's own terms (slot 0) and its six outputs.
template <class Inertia, bool VEL, bool TURN>
RNEA_INLINE void back_base(const Inertia& G, Workspace& W, DWork& D, double* out,
                           int64_t stride, int64_t row_stride, int nl) {
    const double* Vs = W.Vi(0);
    const double *dV = D.dV, *dVd = D.dVd, *Y = D.Y, *L = D.L, *dF = D.dF;
    RNEA_LANES
    for (int r = 0; r < nl; ++r) {
        double f[6];
        own_dF<Inertia, VEL, TURN>(G, dF, dVd, Vs, dV, Y, L, r, f);
        for (int e = 0; e < 6; ++e) out[r * stride + e * row_stride] = f[e];
    }
}

// The base's dF pushes only (a joint direction's): its six outputs.
RNEA_INLINE void base_path(DWork& D, double* out, int64_t stride, int64_t row_stride, int nl) {
    for (int e = 0; e < 6; ++e)
        for (int r = 0; r < nl; ++r) out[r * stride + e * row_stride] = D.dF[e * B + r];
}

template <bool VEL, bool TURN, bool HEADQ, bool PUSH>
RNEA_INLINE void back_sub_link(const Chain& m, Workspace& W, DWork& D, int j, int ps,
                               double* out, int64_t stride, int nl) {
    const double* Gj = m.G + 36 * j;
    if (m.com >> j & 1)
        back_sub<ComInertia, VEL, TURN, HEADQ, PUSH>(ComInertia(Gj), W, D, m.A + 6 * j, j + 1,
                                                    ps, out, stride, nl);
    else
        back_sub<FullInertia, VEL, TURN, HEADQ, PUSH>(FullInertia(Gj), W, D, m.A + 6 * j,
                                                     j + 1, ps, out, stride, nl);
}

template <bool VEL, bool TURN, bool HEADQ>
RNEA_INLINE void back_sub_any(const Chain& m, Workspace& W, DWork& D, int j, double* out,
                              int64_t stride, int nl, bool push = true) {
    const int ps = m.parent[j] + 1;
    if (push && (ps > 0 || m.Gb != nullptr))
        back_sub_link<VEL, TURN, HEADQ, true>(m, W, D, j, ps, out, stride, nl);
    else
        back_sub_link<VEL, TURN, HEADQ, false>(m, W, D, j, ps, out, stride, nl);
}

RNEA_INLINE void zero_slot(double* p, int nl) {
    for (int e = 0; e < 6; ++e)
        for (int r = 0; r < nl; ++r) p[e * B + r] = 0.0;
}

// One direction's backward pass over `sub` (descending) then `anc`, outputs of column c
// of `out` (rows b.., (nv, nv) each); `head` the first of sub (HEADQ applies to it).
// PATH false: the subtree's outputs only (the head pushes nothing; the caller fills the
// path's outputs by symmetry).
template <bool VEL, bool TURN, bool HEADQ, bool PATH = true>
RNEA_INLINE void backward_direction(const Chain& m, Workspace& W, DWork& D,
                                    const std::vector<int>& sub, const std::vector<int>& anc,
                                    bool base_head, double* out, int nv, int nl) {
    const int o = nv - m.n;
    const int64_t stride = int64_t(nv) * nv;
    for (int j : sub) zero_slot(D.dF + D.at(j + 1), nl);
    if (PATH) {
        for (int j : anc) zero_slot(D.dF + D.at(j + 1), nl);
        if (m.Gb != nullptr) zero_slot(D.dF, nl);
    }
    for (size_t k = sub.size(); k-- > 0;) {
        const int j = sub[k];
        double* col = out + int64_t(o + j) * nv;
        if (HEADQ && k == 0 && !base_head)
            back_sub_any<VEL, TURN, true>(m, W, D, j, col, stride, nl);
        else
            back_sub_any<VEL, TURN, false>(m, W, D, j, col, stride, nl, PATH || k > 0);
    }
    if (!PATH) return;
    for (int j : anc) {
        const int ps = m.parent[j] + 1;
        double* col = out + int64_t(o + j) * nv;
        if (ps > 0 || m.Gb != nullptr)
            back_path<true>(W, D, m.A + 6 * j, j + 1, ps, col, stride, nl);
        else
            back_path<false>(W, D, m.A + 6 * j, j + 1, ps, col, stride, nl);
    }
    if (m.Gb != nullptr) {
        if (!base_head)
            base_path(D, out, stride, nv, nl);
        else if (m.base_com)
            back_base<ComInertia, VEL, TURN>(ComInertia(m.Gb), W, D, out, stride, nv, nl);
        else
            back_base<FullInertia, VEL, TURN>(FullInertia(m.Gb), W, D, out, stride, nv, nl);
    }
}

// The forward pass below a head over `sub` (sub[0] the head itself when skip_first).
template <bool VEL, bool TURN>
RNEA_INLINE void carry_down(const Chain& m, Workspace& W, DWork& D, const std::vector<int>& sub,
                            bool skip_first, int nl) {
    for (size_t k = skip_first ? 1 : 0; k < sub.size(); ++k) {
        const int j = sub[k];
        carry<VEL, TURN>(W, D, m.A + 6 * j, j + 1, m.parent[j] + 1, W.qd + j * B, nl);
    }
}

// Joint j's three directions; columns o + j of dq, dqd, dqdd (pointers at row b).
RNEA_INLINE void joint_directions(const Chain& m, const Plan& P, Workspace& W, DWork& D, int j,
                                  bool loads, double* dq, double* dqd, double* dqdd, int nv,
                                  int nl) {
    const int s = j + 1, ps = m.parent[j] + 1, o = nv - m.n;
    const double* a = m.A + 6 * j;
    const double* qd = W.qd + j * B;
    const std::vector<int>&sub = P.sub[j], &anc = P.anc[j];
    head_joint<KQ>(W, D, a, s, ps, qd, loads, nl);
    if (loads) {
        carry_down<true, true>(m, W, D, sub, true, nl);
        backward_direction<true, true, true>(m, W, D, sub, anc, false, dq + o + j, nv, nl);
    } else {
        carry_down<true, false>(m, W, D, sub, true, nl);
        backward_direction<true, false, true>(m, W, D, sub, anc, false, dq + o + j, nv, nl);
    }
    head_joint<KQD>(W, D, a, s, ps, qd, false, nl);
    carry_down<true, false>(m, W, D, sub, true, nl);
    backward_direction<true, false, false>(m, W, D, sub, anc, false, dqd + o + j, nv, nl);
    // M is symmetric: the subtree's column here, the path's entries from its rows.
    head_joint<KQDD>(W, D, a, s, ps, qd, false, nl);
    carry_down<false, false>(m, W, D, sub, true, nl);
    backward_direction<false, false, false, false>(m, W, D, sub, anc, false, dqdd + o + j, nv,
                                                   nl);
}

// The entries of M above the subtrees' columns: M[a][j] = M[j][a] for a on j's path (and
// the base's rows of a floating base), after every direction.
RNEA_INLINE void mirror_path(const Chain& m, const Plan& P, double* dqdd, int nv, int nl) {
    const int o = nv - m.n;
    const int64_t nv2 = int64_t(nv) * nv;
    for (int r = 0; r < nl; ++r) {
        double* M = dqdd + r * nv2;
        for (int j = 0; j < m.n; ++j) {
            for (int a : P.anc[j]) M[(o + a) * nv + o + j] = M[(o + j) * nv + o + a];
            for (int e = 0; e < o; ++e) M[e * nv + o + j] = M[(o + j) * nv + e];
        }
    }
}

// A floating base's 3 x 6 directions (columns 0..5); g (3,) gravity in {s}.
RNEA_INLINE void base_directions(const Chain& m, const Plan& P, Workspace& W, DWork& D,
                                 bool loads, const double* g, double* dq, double* dqd,
                                 double* dqdd, int nv, int nl) {
    static const std::vector<int> none;
    const double* X0 = W.Xi(0);
    for (int k = 0; k < 6; ++k) {
        // The pose turned by xi = e_k: Vdot_0 gains (0, xi_w x R^T g), the loads turn.
        for (int r = 0; r < nl; ++r) {
            double xi[6] = {0, 0, 0, 0, 0, 0};
            xi[k] = 1.0;
            double Rg[3];
            for (int a = 0; a < 3; ++a)
                Rg[a] = X0[(4 * a) * B + r] * g[0] + X0[(4 * a + 1) * B + r] * g[1] +
                        X0[(4 * a + 2) * B + r] * g[2];
            const double dd[6] = {0.0, 0.0, 0.0, xi[1] * Rg[2] - xi[2] * Rg[1],
                                  xi[2] * Rg[0] - xi[0] * Rg[2], xi[0] * Rg[1] - xi[1] * Rg[0]};
            const double z[6] = {0, 0, 0, 0, 0, 0};
            put6(D.dV, r, z);
            put6(D.dVd, r, dd);
            put6(D.Y, r, xi);
        }
        if (loads) {
            carry_down<false, true>(m, W, D, P.all, false, nl);
            backward_direction<false, true, false>(m, W, D, P.all, none, true, dq + k, nv, nl);
        } else {
            carry_down<false, false>(m, W, D, P.all, false, nl);
            backward_direction<false, false, false>(m, W, D, P.all, none, true, dq + k, nv, nl);
        }
        // The twist's component k.
        for (int r = 0; r < nl; ++r)
            for (int e = 0; e < 6; ++e) {
                D.dV[e * B + r] = e == k ? 1.0 : 0.0;
                D.dVd[e * B + r] = 0.0;
            }
        carry_down<true, false>(m, W, D, P.all, false, nl);
        backward_direction<true, false, false>(m, W, D, P.all, none, true, dqd + k, nv, nl);
        // Its derivative's component k.
        for (int r = 0; r < nl; ++r)
            for (int e = 0; e < 6; ++e) {
                D.dV[e * B + r] = 0.0;
                D.dVd[e * B + r] = e == k ? 1.0 : 0.0;
            }
        carry_down<false, false>(m, W, D, P.all, false, nl);
        backward_direction<false, false, false>(m, W, D, P.all, none, true, dqdd + k, nv, nl);
    }
}

// Rows lo..hi-1, LANES at a time (loaded as the inverse dynamics' are).
RNEA_INLINE void derivatives_body(NeLanes lanes, const Rows& a, const JointTerms& jt,
                                  const Plan& P, double* dq, double* dqd, double* dqdd,
                                  int64_t lo, int64_t hi, Workspace& W, DWork& D) {
    const Chain& m = a.m;
    const int n = m.n;
    const bool loads = a.fext != nullptr;
    const bool floating = m.Gb != nullptr;
    const int nv = a.nv(), o = nv - n;
    const int64_t nv2 = int64_t(nv) * nv;
    set_call_ends(a, W);
    for (int64_t b = lo; b < hi; b += LANES) {
        const int nl = int(std::min<int64_t>(LANES, hi - b));
        set_call_rows(a, W, b, nl);
        lanes(m, W, nl, loads, nullptr, true);
        // With loads, -L_i (the loads in {i}) as the recursion started its accumulators;
        // the poses X_i are there only with loads.
        if (loads) {
            for (int j = 0; j < n; ++j) load_lanes(W.Xi(j + 1), W.Fej(j), D.L + D.at(j + 1), nl);
            if (floating) load_lanes(W.Xi(0), W.Fb, D.L, nl);
        }
        double *oq = dq + b * nv2, *oqd = dqd + b * nv2, *oqdd = dqdd + b * nv2;
        std::memset(oq, 0, sizeof(double) * size_t(nl) * nv2);
        std::memset(oqd, 0, sizeof(double) * size_t(nl) * nv2);
        std::memset(oqdd, 0, sizeof(double) * size_t(nl) * nv2);
        for (int j = 0; j < n; ++j) joint_directions(m, P, W, D, j, loads, oq, oqd, oqdd, nv, nl);
        if (floating) base_directions(m, P, W, D, loads, a.g, oq, oqd, oqdd, nv, nl);
        mirror_path(m, P, oqdd, nv, nl);
        // The joint terms, on the diagonals.
        RNEA_SCALAR_LIBM
        for (int r = 0; r < nl; ++r)
            for (int j = 0; j < n; ++j) {
                const int64_t d = r * nv2 + int64_t(o + j) * (nv + 1);
                const double qd = W.qd[j * B + r], x = qd / jt.vscale[j];
                const double ch = std::cosh(x);
                const double c = qd >= 0.0 ? jt.coulomb[j] : jt.coulomb_neg[j];
                oqd[d] += jt.viscous[j] + c / jt.vscale[j] / (ch * ch);
                oqdd[d] += jt.armature[j];
            }
    }
}

using Body = void (*)(const Rows&, const JointTerms&, const Plan&, double*, double*, double*,
                      int64_t, int64_t, Workspace&, DWork&);

#define RNEA_DERIVATIVES(SET, ATTR)                                                         \
    ATTR void derivatives_##SET(const Rows& a, const JointTerms& jt, const Plan& P,         \
                                double* dq, double* dqd, double* dqdd, int64_t lo,          \
                                int64_t hi, Workspace& W, DWork& D) {                       \
        derivatives_body(newton_euler_lanes_##SET, a, jt, P, dq, dqd, dqdd, lo, hi, W, D);  \
    }
RNEA_FOR_ISAS(RNEA_DERIVATIVES)
#undef RNEA_DERIVATIVES

#define RNEA_DERIVATIVES_ENTRY(SET, ATTR) derivatives_##SET,
const Body TABLE[] = {RNEA_FOR_ISAS(RNEA_DERIVATIVES_ENTRY)};
#undef RNEA_DERIVATIVES_ENTRY

// Rows per block handed to a thread, at most (a row's derivatives are n times its torques').
constexpr int64_t BLOCK_ROWS = 1024;

}  // namespace

// One thread's workspaces: the recursion's and the directions'.
struct DerivWork {
    Workspace W;
    DWork D;
    explicit DerivWork(int n) : W(n), D(n) {}
};

void id_derivatives(const Rows& a, const JointTerms& jt, double* dq, double* dqd, double* dqdd,
                    int threads, Workspaces& ws) {
    const Body body = TABLE[isa_index()];
    const Plan P(a.m);
    parallel_blocks(
        a.N, threads, BLOCK_ROWS, ws.deriv, [&] { return std::make_shared<DerivWork>(a.m.n); },
        [&](DerivWork& w, int64_t lo, int64_t hi) {
            body(a, jt, P, dq, dqd, dqdd, lo, hi, w.W, w.D);
        });
}

}  // namespace rnea
