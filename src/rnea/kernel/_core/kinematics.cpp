// Frame kinematics (kinematics.hpp) on lanes: rnea.kernel.kinematics' numpy equations in
// its order of operations, over spatial.hpp's operators.
//
// Per block of rows: T_{i,p} (the kernel's joint transforms), the poses P_i = T_{0,i} =
// P_p T_{i,p}^-1 down the tree, and when a twist is asked for, V_i and Vdot_i by the
// kernel's forward pass without gravity. The Jacobian's columns are the joints' screws in
// {0}, S_j = Ad_{P_i} A_j (a floating base's: Ad_{P_0}'s columns), each carried to a
// frame's reference; the centroidal momentum matrix's columns are the momenta of the
// joints' subtrees (composite inertias about {0}'s origin) moving with S_j, about the
// centre of mass. Results go straight to the caller's row-major arrays (the Jacobians,
// the twists), or through a lane-major scratch row (A_G, the poses: one contiguous store
// per row).
#include "kinematics.hpp"

#include <algorithm>
#include <memory>
#include <vector>

#include "kernel.hpp"

namespace rnea {

// One thread's scratch, lane-major: q, qd, qdd (n, B); s, c (B); per slot (0 the base)
// T (n+1, 12, B) T_{i,p}, P (n+1, 12, B) T_{0,i}, V, Vd (n+1, 6, B); the columns S (nv,
// 6, B); a frame's pose F (12, B); a result's rows L and Lu (6 nv or 12, B) (Lu: on the
// user's columns, at most nv; a pose as 7 numbers); the subtrees' first moments hs (n+1, 3, B) and
// rotational inertias about {0}'s origin Is (n+1, 6, B).
struct KinWork {
    std::vector<double> mem;
    double *q, *qd, *qdd, *s, *c, *T, *P, *V, *Vd, *S, *F, *L, *Lu, *hs, *Is;
    KinWork(int n, int nv)
        : mem(size_t(LANES) * (3 * size_t(n) + 2 + 36 * size_t(n + 1) + 6 * size_t(nv) + 12 +
                               2 * std::max<size_t>(6 * size_t(nv), 12) + 9 * size_t(n + 1)) +
              ALIGN_SPARE) {
        double* p = cache_aligned(mem.data());
        auto take = [&p](size_t count) {
            double* r = p;
            p += count * LANES;
            return r;
        };
        q = take(size_t(n));
        qd = take(size_t(n));
        qdd = take(size_t(n));
        s = take(1);
        c = take(1);
        T = take(12 * size_t(n + 1));
        P = take(12 * size_t(n + 1));
        V = take(6 * size_t(n + 1));
        Vd = take(6 * size_t(n + 1));
        S = take(6 * size_t(nv));
        F = take(12);
        L = take(std::max<size_t>(6 * size_t(nv), 12));
        Lu = take(std::max<size_t>(6 * size_t(nv), 12));
        hs = take(3 * size_t(n + 1));
        Is = take(6 * size_t(n + 1));
    }
    double* Ti(int i) { return T + size_t(i) * 12 * B; }
    double* Pi(int i) { return P + size_t(i) * 12 * B; }
    double* Vi(int i) { return V + size_t(i) * 6 * B; }
    double* Vdi(int i) { return Vd + size_t(i) * 6 * B; }
    double* Sc(int c) { return S + size_t(c) * 6 * B; }
};

namespace {

constexpr int64_t BLOCK_ROWS = 4096;
constexpr double IDENTITY12[12] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0};

// What a call computes, worked out once: per frame its slot, M, M^-1 and whether M is
// the identity, and which of the nv kernel columns move it (cols, k x nv); each output
// column cu of J and Ag (nvo of them: nv, or o + nu on the user's coordinates) as the sum
// of kernel columns c with weights, the pairs start[cu] .. start[cu + 1] - 1 of (col,
// weight), and per frame the same restricted to the columns that move it (fstart, fcol,
// fweight); per body its constants; the subtrees' masses (n+1).
struct Plan {
    int n, nv, o, k, reference, nvo;
    bool motion, accel, columns, bodies, mapped;
    std::vector<int32_t> slot;
    std::vector<double> M, Minv;
    std::vector<uint8_t> plain, cols;
    std::vector<int> start, col, fstart, fcol;
    std::vector<double> weight, fweight;
    KinBodies b;
    std::vector<double> msub;

    Plan(const Rows& a, const KinFrames& f, const KinBodies& bd, const KinOut& out)
        : n(a.m.n), nv(a.nv()), o(a.nv() - a.m.n), k(f.k), reference(f.reference), b(bd) {
        motion = out.V || out.A || out.vcom || out.h;
        accel = out.A != nullptr;
        columns = out.J || out.Ag;
        bodies = out.com || out.vcom || out.h || out.Ag;
        slot.assign(f.slot, f.slot + k);
        M.assign(f.M, f.M + 12 * size_t(k));
        Minv.resize(12 * size_t(k));
        plain.resize(size_t(k));
        cols.assign(size_t(k) * nv, 0);
        for (int a_ = 0; a_ < k; ++a_) {
            const double* m = &M[12 * size_t(a_)];
            double* x = &Minv[12 * size_t(a_)];
            bool id = true;
            for (int e = 0; e < 12; ++e) id = id && m[e] == IDENTITY12[e];
            plain[a_] = id;
            // M^-1 = [R^T | -R^T p], as kinematics._inverse
            for (int r = 0; r < 3; ++r) {
                const double r0 = m[r], r1 = m[4 + r], r2 = m[8 + r];
                x[4 * r] = r0;
                x[4 * r + 1] = r1;
                x[4 * r + 2] = r2;
                x[4 * r + 3] = -(r0 * m[3] + r1 * m[7] + r2 * m[11]);
            }
            uint8_t* c = &cols[size_t(a_) * nv];
            if (o) std::fill(c, c + 6, uint8_t(1));
            for (int j = slot[a_] - 1; j >= 0; j = a.m.parent[j]) c[o + j] = 1;
        }
        mapped = out.P != nullptr;
        nvo = mapped ? o + out.nu : nv;
        for (int cu = 0; cu < nvo; ++cu) {
            start.push_back(int(col.size()));
            if (!mapped || cu < o) {
                col.push_back(cu);
                weight.push_back(1.0);
                continue;
            }
            for (int j = 0; j < n; ++j) {
                const double x = out.P[size_t(j) * out.nu + (cu - o)];
                if (x != 0.0) {
                    col.push_back(o + j);
                    weight.push_back(x);
                }
            }
        }
        start.push_back(int(col.size()));
        for (int a_ = 0; a_ < k; ++a_)
            for (int cu = 0; cu < nvo; ++cu) {
                fstart.push_back(int(fcol.size()));
                for (int e = start[cu]; e < start[cu + 1]; ++e)
                    if (cols[size_t(a_) * nv + col[e]]) {
                        fcol.push_back(col[e]);
                        fweight.push_back(weight[e]);
                    }
            }
        fstart.push_back(int(fcol.size()));
        msub.assign(size_t(n + 1), 0.0);
        for (int e = 0; e < b.nb; ++e) msub[b.slot[e]] = b.body[10 * e];
        for (int i = n; i >= 1; --i) msub[a.m.parent[i - 1] + 1] += msub[i];
    }
};

// Pi = Pp Ti^-1 on lanes 0..nl-1: [Rp Ri^T | pp - Rp Ri^T pi] (kinematics._compose_inverse).
RNEA_INLINE void compose_inverse_lanes(const double* RNEA_RESTRICT Pp,
                                       const double* RNEA_RESTRICT Ti, double* RNEA_RESTRICT Pi,
                                       int nl) {
    RNEA_LANES
    for (int r = 0; r < nl; ++r) {
        double R[9];
        RNEA_UNROLL
        for (int a = 0; a < 3; ++a) {
            const double x0 = Pp[(4 * a) * B + r], x1 = Pp[(4 * a + 1) * B + r],
                         x2 = Pp[(4 * a + 2) * B + r];
            RNEA_UNROLL
            for (int c = 0; c < 3; ++c)
                R[3 * a + c] = x0 * Ti[(4 * c) * B + r] + x1 * Ti[(4 * c + 1) * B + r] +
                               x2 * Ti[(4 * c + 2) * B + r];
        }
        const double p0 = Ti[3 * B + r], p1 = Ti[7 * B + r], p2 = Ti[11 * B + r];
        RNEA_UNROLL
        for (int a = 0; a < 3; ++a) {
            RNEA_UNROLL
            for (int c = 0; c < 3; ++c) Pi[(4 * a + c) * B + r] = R[3 * a + c];
            Pi[(4 * a + 3) * B + r] =
                Pp[(4 * a + 3) * B + r] - (R[3 * a] * p0 + R[3 * a + 1] * p1 + R[3 * a + 2] * p2);
        }
    }
}

// F = P M on lanes 0..nl-1 for a constant M (12,) (kinematics._compose).
RNEA_INLINE void compose_constant_lanes(const double* RNEA_RESTRICT P, const double* M,
                                        double* RNEA_RESTRICT F, int nl) {
    RNEA_UNROLL
    for (int a = 0; a < 3; ++a) {
        RNEA_UNROLL
        for (int c = 0; c < 4; ++c) {
            const double m0 = M[c], m1 = M[4 + c], m2 = M[8 + c];
            const double *x0 = P + (4 * a) * B, *x1 = P + (4 * a + 1) * B,
                         *x2 = P + (4 * a + 2) * B, *x3 = P + (4 * a + 3) * B;
            double* out = F + (4 * a + c) * B;
            if (c == 3) {
                RNEA_LANES
                for (int r = 0; r < nl; ++r)
                    out[r] = x0[r] * m0 + x1[r] * m1 + x2[r] * m2 + x3[r];
            } else {
                RNEA_LANES
                for (int r = 0; r < nl; ++r) out[r] = x0[r] * m0 + x1[r] * m1 + x2[r] * m2;
            }
        }
    }
}

// o = a spatial twist x (w, v) in {0} in reference REF at the frame of pose F (lanes):
// world x; aligned (w, v + w x p); local (R^T w, R^T (v + w x p)) (kinematics._columns_at).
template <int REF>
RNEA_INLINE void world_to(const double* RNEA_RESTRICT F, int r, const double* x, double* o) {
    if constexpr (REF == 1) {
        RNEA_UNROLL
        for (int e = 0; e < 6; ++e) o[e] = x[e];
    } else {
        const double p0 = F[3 * B + r], p1 = F[7 * B + r], p2 = F[11 * B + r];
        const double w0 = x[0], w1 = x[1], w2 = x[2];
        const double vp0 = x[3] + w1 * p2 - w2 * p1;
        const double vp1 = x[4] + w2 * p0 - w0 * p2;
        const double vp2 = x[5] + w0 * p1 - w1 * p0;
        if constexpr (REF == 2) {
            o[0] = w0;
            o[1] = w1;
            o[2] = w2;
            o[3] = vp0;
            o[4] = vp1;
            o[5] = vp2;
        } else {
            RNEA_UNROLL
            for (int c = 0; c < 3; ++c) {
                const double R0 = F[c * B + r], R1 = F[(4 + c) * B + r], R2 = F[(8 + c) * B + r];
                o[c] = R0 * w0 + R1 * w1 + R2 * w2;
                o[3 + c] = R0 * vp0 + R1 * vp1 + R2 * vp2;
            }
        }
    }
}

// o = a body twist x of the frame of pose F in reference REF: local x; world Ad_F x;
// aligned (R w, R v) (kinematics._from_local).
template <int REF>
RNEA_INLINE void local_to(const double* RNEA_RESTRICT F, int r, const double* x, double* o) {
    if constexpr (REF == 0) {
        RNEA_UNROLL
        for (int e = 0; e < 6; ++e) o[e] = x[e];
    } else if constexpr (REF == 1) {
        ad_t(F, r, x, o);
    } else {
        RNEA_UNROLL
        for (int a = 0; a < 3; ++a) {
            const double R0 = F[(4 * a) * B + r], R1 = F[(4 * a + 1) * B + r],
                         R2 = F[(4 * a + 2) * B + r];
            o[a] = R0 * x[0] + R1 * x[1] + R2 * x[2];
            o[3 + a] = R0 * x[3] + R1 * x[4] + R2 * x[5];
        }
    }
}

// The rows of L (rows, B) of lanes 0..nl-1 to out + r * stride, rows numbers each: one
// contiguous run of stores per row. (Non-temporal stores were measured no faster for
// results larger than the caches, where the writes are bound by memory bandwidth.)
RNEA_INLINE void lanes_out(const double* RNEA_RESTRICT L, int rows, int nl, double* out,
                           int64_t stride) {
    for (int r = 0; r < nl; ++r) {
        double* RNEA_RESTRICT dst = out + r * stride;
        for (int e = 0; e < rows; ++e) dst[e] = L[e * B + r];
    }
}

// R (3x3, row-major) = the rotation of lane r of a pose T = [R | p] on lanes.
RNEA_INLINE void rotation_lane(const double* RNEA_RESTRICT T, int r, double* R) {
    RNEA_UNROLL
    for (int x = 0; x < 3; ++x) {
        RNEA_UNROLL
        for (int y = 0; y < 3; ++y) R[3 * x + y] = T[(4 * x + y) * B + r];
    }
}

// Lq (7, B) = lane r's pose F as (x, y, z, qw, qx, qy, qz), qw >= 0, on lanes 0..nl-1:
// Shepperd's method as rnea.model.lie.matrix_quaternions (the largest of the four squared
// components first, no cancellation; then normalised), its choices as selects so that
// the loop over lanes vectorises.
RNEA_INLINE void quaternion_lanes(const double* RNEA_RESTRICT F, int nl, double* RNEA_RESTRICT Lq) {
    RNEA_LANES
    for (int r = 0; r < nl; ++r) {
        double R[9];
        rotation_lane(F, r, R);
        const double tr = R[0] + R[4] + R[8];
        const double s0 = 1 + tr, s1 = 1 + 2 * R[0] - tr, s2 = 1 + 2 * R[4] - tr,
                     s3 = 1 + 2 * R[8] - tr;
        // argmax, the first of equal ones
        const bool b1 = s1 > s0;
        const double m01 = b1 ? s1 : s0;
        const bool b2 = s2 > m01;
        const double m012 = b2 ? s2 : m01;
        const bool b3 = s3 > m012;
        const double top = b3 ? s3 : m012;
        const double s = std::sqrt(top > 1e-300 ? top : 1e-300);
        const double wx = R[7] - R[5], wy = R[2] - R[6], wz = R[3] - R[1];
        const double xy = R[1] + R[3], xz = R[2] + R[6], yz = R[5] + R[7];
        const double ss = s * s;
        const double d = 2.0 * s;
        const double q0 = (b3 ? wz : b2 ? wy : b1 ? wx : ss) / d;
        const double q1 = (b3 ? xz : b2 ? xy : b1 ? ss : wx) / d;
        const double q2 = (b3 ? yz : b2 ? ss : b1 ? xy : wy) / d;
        const double q3 = (b3 ? ss : b2 ? yz : b1 ? xz : wz) / d;
        const double norm = std::sqrt(q0 * q0 + q1 * q1 + q2 * q2 + q3 * q3);
        const double sign = q0 / norm < 0 ? -1.0 : 1.0;
        Lq[0 * B + r] = F[3 * B + r];
        Lq[1 * B + r] = F[7 * B + r];
        Lq[2 * B + r] = F[11 * B + r];
        Lq[3 * B + r] = sign * (q0 / norm);
        Lq[4 * B + r] = sign * (q1 / norm);
        Lq[5 * B + r] = sign * (q2 / norm);
        Lq[6 * B + r] = sign * (q3 / norm);
    }
}

// Frame a's Jacobian on lanes into its rows out + r * stride (6, nvo) of J: each
// output column the screws in {0} of the kernel columns that make it, weighted (one of
// weight 1 on the kernel's own columns), brought to the frame's reference.
template <int REF>
RNEA_INLINE void jacobian_lanes(const Plan& p, int a, KinWork& w, const double* F, int nl,
                                double* RNEA_RESTRICT out, int64_t stride) {
    const int nvo = p.nvo;
    const int* fstart = &p.fstart[size_t(a) * nvo];
    for (int c = 0; c < nvo; ++c) {
        const int first = fstart[c], last = fstart[c + 1];
        if (first == last) {
            RNEA_UNROLL
            for (int e = 0; e < 6; ++e)
                for (int r = 0; r < nl; ++r) out[r * stride + e * nvo + c] = 0.0;
            continue;
        }
        const double* S = w.Sc(p.fcol[first]);
        const double w0 = p.fweight[first];
        if (last > first + 1 || w0 != 1.0) {  // a weighted sum of kernel columns
            double* X = w.Lu;                  // (6, B): the column's twist in {0}
            RNEA_UNROLL
            for (int e = 0; e < 6; ++e)
                for (int r = 0; r < nl; ++r) X[e * B + r] = w0 * S[e * B + r];
            for (int t = first + 1; t < last; ++t) {
                const double* St = w.Sc(p.fcol[t]);
                const double wt = p.fweight[t];
                RNEA_UNROLL
                for (int e = 0; e < 6; ++e)
                    for (int r = 0; r < nl; ++r) X[e * B + r] += wt * St[e * B + r];
            }
            S = X;
        }
        RNEA_LANES
        for (int r = 0; r < nl; ++r) {
            double x[6], y[6];
            get6(S, r, x);
            world_to<REF>(F, r, x, y);
            RNEA_UNROLL
            for (int e = 0; e < 6; ++e) out[r * stride + e * nvo + c] = y[e];
        }
    }
}

// Frame a's twist or acceleration X (slot lanes, in {slot}) in REF into out (row stride
// 6 k).
template <int REF>
RNEA_INLINE void motion_lanes(const Plan& p, int a, const double* RNEA_RESTRICT X,
                              const double* F, int nl, double* RNEA_RESTRICT out) {
    const bool plain = p.plain[a];
    const double* Mi = &p.Minv[12 * size_t(a)];
    const int64_t stride = 6 * int64_t(p.k);
    RNEA_LANES
    for (int r = 0; r < nl; ++r) {
        double x[6], y[6], z[6];
        get6(X, r, x);
        if (plain) {
            local_to<REF>(F, r, x, z);
        } else {
            ad_t(Mi, 1, 0, x, y);  // in the frame: Ad_{M^-1}
            local_to<REF>(F, r, y, z);
        }
        RNEA_UNROLL
        for (int e = 0; e < 6; ++e) out[r * stride + e] = z[e];
    }
}

template <int REF>
RNEA_INLINE void frames_lanes(const Plan& p, const KinOut& out, int64_t b, int nl, KinWork& w) {
    const int k = p.k, nv = p.nvo;
    for (int a = 0; a < k; ++a) {
        const int s = p.slot[a];
        const double* F = w.Pi(s);
        if (!p.plain[a]) {
            compose_constant_lanes(w.Pi(s), &p.M[12 * size_t(a)], w.F, nl);
            F = w.F;
        }
        if (out.T) {
            for (int r = 0; r < nl; ++r) {
                double* dst = out.T + ((b + r) * k + a) * 16;
                for (int e = 0; e < 12; ++e) dst[e] = F[e * B + r];
                dst[12] = dst[13] = dst[14] = 0.0;
                dst[15] = 1.0;
            }
        }
        if (out.Q) {
            quaternion_lanes(F, nl, w.Lu);
            lanes_out(w.Lu, 7, nl, out.Q + (b * k + a) * 7, 7 * int64_t(k));
        }
        if (out.J) {
            jacobian_lanes<REF>(p, a, w, F, nl, out.J + (b * k + a) * 6 * int64_t(nv),
                                int64_t(k) * 6 * nv);
        }
        if (out.V) motion_lanes<REF>(p, a, w.Vi(s), F, nl, out.V + (b * k + a) * 6);
        if (out.A) motion_lanes<REF>(p, a, w.Vdi(s), F, nl, out.A + (b * k + a) * 6);
    }
}

// The centre of mass, its velocity, the centroidal momentum and its matrix (the
// composites in hs, Is) of lanes 0..nl-1 (kinematics' center_of_mass, centroidal_momentum,
// centroidal_map).
RNEA_INLINE void centroidal_lanes(const Rows& a, const Plan& p, const KinOut& out, int64_t b,
                                  int nl, KinWork& w) {
    const KinBodies& bd = p.b;
    const int n = p.n, nv = p.nv;
    const bool Ag = out.Ag != nullptr, h = out.h != nullptr, vcom = out.vcom != nullptr;
    double* acc = w.L;  // (12, B): m c, m cdot, the momentum about {0}'s origin
    for (int e = 0; e < 12; ++e)
        for (int r = 0; r < nl; ++r) acc[e * B + r] = 0.0;
    if (Ag)
        for (int e = 0; e < 9 * (n + 1); ++e)
            for (int r = 0; r < nl; ++r) w.hs[e * B + r] = 0.0;  // hs, Is: contiguous
    for (int e = 0; e < bd.nb; ++e) {
        const int s = bd.slot[e];
        const double* body = bd.body + 10 * e;
        const double m = body[0], cb0 = body[1], cb1 = body[2], cb2 = body[3];
        const double I00 = body[4], I01 = body[5], I02 = body[6], I11 = body[7],
                     I12 = body[8], I22 = body[9];
        const FullInertia G(bd.G + 36 * e);
        const double *P = w.Pi(s), *V = w.Vi(s);
        double *hs = w.hs + size_t(s) * 3 * B, *Is = w.Is + size_t(s) * 6 * B;
        RNEA_LANES
        for (int r = 0; r < nl; ++r) {
            double R[9];
            rotation_lane(P, r, R);
            const double pp[3] = {P[3 * B + r], P[7 * B + r], P[11 * B + r]};
            double c[3];
            RNEA_UNROLL
            for (int x = 0; x < 3; ++x)
                c[x] = (R[3 * x] * cb0 + R[3 * x + 1] * cb1 + R[3 * x + 2] * cb2) + pp[x];
            RNEA_UNROLL
            for (int x = 0; x < 3; ++x) acc[x * B + r] += m * c[x];
            if (vcom) {
                const double w0 = V[0 * B + r], w1 = V[1 * B + r], w2 = V[2 * B + r];
                const double u0 = V[3 * B + r] + (w1 * cb2 - w2 * cb1);
                const double u1 = V[4 * B + r] + (w2 * cb0 - w0 * cb2);
                const double u2 = V[5 * B + r] + (w0 * cb1 - w1 * cb0);
                RNEA_UNROLL
                for (int x = 0; x < 3; ++x)
                    acc[(3 + x) * B + r] += m * (R[3 * x] * u0 + R[3 * x + 1] * u1 +
                                                 R[3 * x + 2] * u2);
            }
            if (h) {  // G V in {s}, as a wrench about {0}'s origin: (R mo + p x R f, R f)
                double v[6], g[6], Rm[3], Rf[3];
                get6(V, r, v);
                G.apply(v, g);
                RNEA_UNROLL
                for (int x = 0; x < 3; ++x) {
                    Rm[x] = R[3 * x] * g[0] + R[3 * x + 1] * g[1] + R[3 * x + 2] * g[2];
                    Rf[x] = R[3 * x] * g[3] + R[3 * x + 1] * g[4] + R[3 * x + 2] * g[5];
                }
                double pf[3];
                cross3(pp, Rf, pf);
                RNEA_UNROLL
                for (int x = 0; x < 3; ++x) {
                    acc[(6 + x) * B + r] += Rm[x] + pf[x];
                    acc[(9 + x) * B + r] += Rf[x];
                }
            }
            if (Ag) {  // m c and R Ic R^T + m (|c|^2 1 - c c^T)
                const double Ic[9] = {I00, I01, I02, I01, I11, I12, I02, I12, I22};
                double RI[9];
                RNEA_UNROLL
                for (int x = 0; x < 3; ++x) {
                    RNEA_UNROLL
                    for (int y = 0; y < 3; ++y)
                        RI[3 * x + y] =
                            R[3 * x] * Ic[y] + R[3 * x + 1] * Ic[3 + y] + R[3 * x + 2] * Ic[6 + y];
                }
                const double cc = c[0] * c[0] + c[1] * c[1] + c[2] * c[2];
                constexpr int U[6][2] = {{0, 0}, {0, 1}, {0, 2}, {1, 1}, {1, 2}, {2, 2}};
                RNEA_UNROLL
                for (int q = 0; q < 6; ++q) {
                    const int x = U[q][0], y = U[q][1];
                    double v = RI[3 * x] * R[3 * y] + RI[3 * x + 1] * R[3 * y + 1] +
                               RI[3 * x + 2] * R[3 * y + 2] - m * (c[x] * c[y]);
                    if (x == y) v += m * cc;
                    Is[q * B + r] += v;
                }
                RNEA_UNROLL
                for (int x = 0; x < 3; ++x) hs[x * B + r] += m * c[x];
            }
        }
    }
    const int64_t row = b;
    for (int r = 0; r < nl; ++r) {
        double c[3] = {acc[0 * B + r] / bd.mass, acc[1 * B + r] / bd.mass,
                       acc[2 * B + r] / bd.mass};
        if (out.com)
            for (int x = 0; x < 3; ++x) out.com[(row + r) * 3 + x] = c[x];
        if (vcom)
            for (int x = 0; x < 3; ++x) out.vcom[(row + r) * 3 + x] = acc[(3 + x) * B + r] / bd.mass;
        if (h) {
            double l[3] = {acc[9 * B + r], acc[10 * B + r], acc[11 * B + r]}, cl[3];
            cross3(c, l, cl);
            for (int x = 0; x < 3; ++x) {
                out.h[(row + r) * 6 + x] = acc[(6 + x) * B + r] - cl[x];
                out.h[(row + r) * 6 + 3 + x] = l[x];
            }
        }
    }
    if (!Ag) return;
    for (int i = n; i >= 1; --i) {  // the composites, children first
        const int pa = a.m.parent[i - 1] + 1;
        double *hi = w.hs + size_t(i) * 3 * B, *hp = w.hs + size_t(pa) * 3 * B;
        double *Ii = w.Is + size_t(i) * 6 * B, *Ip = w.Is + size_t(pa) * 6 * B;
        for (int e = 0; e < 3; ++e)
            for (int r = 0; r < nl; ++r) hp[e * B + r] += hi[e * B + r];
        for (int e = 0; e < 6; ++e)
            for (int r = 0; r < nl; ++r) Ip[e * B + r] += Ii[e * B + r];
    }
    const double* h0 = w.hs;  // every body's: the centre of mass is h0 / mass
    double* L = w.L;
    for (int col = 0; col < nv; ++col) {
        const int s = col < p.o ? 0 : col - p.o + 1;
        const double m = p.msub[s];
        const double *hs = w.hs + size_t(s) * 3 * B, *Is = w.Is + size_t(s) * 6 * B;
        const double* S = w.Sc(col);
        RNEA_LANES
        for (int r = 0; r < nl; ++r) {
            const double w0 = S[0 * B + r], w1 = S[1 * B + r], w2 = S[2 * B + r];
            const double v0 = S[3 * B + r], v1 = S[4 * B + r], v2 = S[5 * B + r];
            const double x0 = hs[0 * B + r], x1 = hs[1 * B + r], x2 = hs[2 * B + r];
            const double i00 = Is[0 * B + r], i01 = Is[1 * B + r], i02 = Is[2 * B + r],
                         i11 = Is[3 * B + r], i12 = Is[4 * B + r], i22 = Is[5 * B + r];
            // the subtree's momentum moving with (w, v), about {0}'s origin
            const double k0 = (i00 * w0 + i01 * w1 + i02 * w2) + (x1 * v2 - x2 * v1);
            const double k1 = (i01 * w0 + i11 * w1 + i12 * w2) + (x2 * v0 - x0 * v2);
            const double k2 = (i02 * w0 + i12 * w1 + i22 * w2) + (x0 * v1 - x1 * v0);
            const double l0 = m * v0 + (w1 * x2 - w2 * x1);
            const double l1 = m * v1 + (w2 * x0 - w0 * x2);
            const double l2 = m * v2 + (w0 * x1 - w1 * x0);
            const double c0 = h0[0 * B + r] / bd.mass, c1 = h0[1 * B + r] / bd.mass,
                         c2 = h0[2 * B + r] / bd.mass;
            // about the centre of mass: k_G = k - c x l
            L[(0 * nv + col) * B + r] = k0 - (c1 * l2 - c2 * l1);
            L[(1 * nv + col) * B + r] = k1 - (c2 * l0 - c0 * l2);
            L[(2 * nv + col) * B + r] = k2 - (c0 * l1 - c1 * l0);
            L[(3 * nv + col) * B + r] = l0;
            L[(4 * nv + col) * B + r] = l1;
            L[(5 * nv + col) * B + r] = l2;
        }
    }
    if (!p.mapped) {
        lanes_out(L, 6 * nv, nl, out.Ag + b * 6 * int64_t(nv), 6 * int64_t(nv));
        return;
    }
    const int nvo = p.nvo;  // the user's columns: weighted sums of the kernel's
    double* Lu = w.Lu;
    for (int cu = 0; cu < nvo; ++cu) {
        const int first = p.start[cu], last = p.start[cu + 1];
        for (int e = 0; e < 6; ++e) {
            double* o = Lu + (e * nvo + cu) * B;
            for (int r = 0; r < nl; ++r) o[r] = 0.0;
            for (int t = first; t < last; ++t) {
                const double* x = L + (e * nv + p.col[t]) * B;
                const double wt = p.weight[t];
                for (int r = 0; r < nl; ++r) o[r] += wt * x[r];
            }
        }
    }
    lanes_out(Lu, 6 * nvo, nl, out.Ag + b * 6 * int64_t(nvo), 6 * int64_t(nvo));
}

// Rows lo..hi-1, LANES at a time.
RNEA_INLINE void kin_body(const Rows& a, const Plan& p, const KinOut& out, int64_t lo,
                          int64_t hi, KinWork& w) {
    const Chain& m = a.m;
    const int n = m.n;
    const bool floating = m.Gb != nullptr;
    for (int64_t b = lo; b < hi; b += LANES) {
        const int nl = int(std::min<int64_t>(LANES, hi - b));
        for (int r = 0; r < nl; ++r) {
            const int64_t row = (b + r) * n;
            for (int j = 0; j < n; ++j) w.q[j * B + r] = a.q[row + j];
            if (p.motion)
                for (int j = 0; j < n; ++j) {
                    w.qd[j * B + r] = a.qd ? a.qd[row + j] : 0.0;
                    w.qdd[j * B + r] = a.qdd ? a.qdd[row + j] : 0.0;
                }
        }
        // The base: {0} at rest, or the floating base's pose, twist and its derivative.
        double *P0 = w.Pi(0), *V0 = w.Vi(0), *Vd0 = w.Vdi(0);
        if (!floating) {
            for (int e = 0; e < 12; ++e)
                for (int r = 0; r < nl; ++r) P0[e * B + r] = IDENTITY12[e];
            for (int e = 0; e < 6; ++e)
                for (int r = 0; r < nl; ++r) V0[e * B + r] = Vd0[e * B + r] = 0.0;
        } else {
            for (int r = 0; r < nl; ++r) {
                const double* pose = a.pose + (b + r) * 7;
                double qw = pose[3], qx = pose[4], qy = pose[5], qz = pose[6];
                const double d = std::sqrt(qw * qw + qx * qx + qy * qy + qz * qz);
                double R[9];
                quat_rotation(qw / d, qx / d, qy / d, qz / d, R);
                for (int x = 0; x < 3; ++x) {
                    for (int y = 0; y < 3; ++y) P0[(4 * x + y) * B + r] = R[3 * x + y];
                    P0[(4 * x + 3) * B + r] = pose[x];
                }
                for (int e = 0; e < 6; ++e) {
                    V0[e * B + r] = a.twist[(b + r) * 6 + e];
                    Vd0[e * B + r] = a.dtwist ? a.dtwist[(b + r) * 6 + e] : 0.0;
                }
            }
        }
        for (int i = 1; i <= n; ++i) {
            const int j = i - 1;
            const int pa = m.parent[j] + 1;
            double* Ti = w.Ti(i);
            sincos_lanes(m.k[j], w.q + j * B, w.s, w.c, nl);
            screw_transform_lanes(m.C + 48 * j, w.s, w.c, w.q + j * B, Ti, nl);
            compose_inverse_lanes(w.Pi(pa), Ti, w.Pi(i), nl);
            if (p.motion)
                forward_lanes(Ti, w.Vi(pa), w.Vdi(pa), m.A + 6 * j, w.qd + j * B,
                              w.qdd + j * B, w.Vi(i), w.Vdi(i), nl);
        }
        if (p.columns) {  // the screws in {0}: Ad_{P_0}'s columns, Ad_{P_i} A_j
            for (int c = 0; c < p.o; ++c) {
                double* S = w.Sc(c);
                for (int r = 0; r < nl; ++r) {
                    double x[6] = {0, 0, 0, 0, 0, 0}, y[6];
                    x[c] = 1.0;
                    ad_t(P0, r, x, y);
                    put6(S, r, y);
                }
            }
            for (int j = 0; j < n; ++j) {
                const double* A = m.A + 6 * j;
                const double* Pi = w.Pi(j + 1);
                double* S = w.Sc(p.o + j);
                RNEA_LANES
                for (int r = 0; r < nl; ++r) {
                    double y[6];
                    ad_t(Pi, r, A, y);
                    put6(S, r, y);
                }
            }
        }
        if (p.k) {
            if (p.reference == 0)
                frames_lanes<0>(p, out, b, nl, w);
            else if (p.reference == 1)
                frames_lanes<1>(p, out, b, nl, w);
            else
                frames_lanes<2>(p, out, b, nl, w);
        }
        if (p.bodies) centroidal_lanes(a, p, out, b, nl, w);
    }
}

using Body = void (*)(const Rows&, const Plan&, const KinOut&, int64_t, int64_t, KinWork&);

#define RNEA_KINEMATICS(SET, ATTR)                                                        \
    ATTR void kin_##SET(const Rows& a, const Plan& p, const KinOut& out, int64_t lo,      \
                        int64_t hi, KinWork& w) {                                         \
        kin_body(a, p, out, lo, hi, w);                                                   \
    }
RNEA_FOR_ISAS(RNEA_KINEMATICS)
#undef RNEA_KINEMATICS

#define RNEA_KINEMATICS_ENTRY(SET, ATTR) kin_##SET,
const Body TABLE[] = {RNEA_FOR_ISAS(RNEA_KINEMATICS_ENTRY)};
#undef RNEA_KINEMATICS_ENTRY

}  // namespace

void kinematics(const Rows& a, const KinFrames& frames, const KinBodies& bodies,
                const KinOut& out, int threads, Workspaces& ws) {
    const Body body = TABLE[isa_index()];
    const Plan p(a, frames, bodies, out);
    parallel_blocks(
        a.N, threads, BLOCK_ROWS, ws.kin, [&] { return std::make_shared<KinWork>(p.n, p.nv); },
        [&](KinWork& w, int64_t lo, int64_t hi) { body(a, p, out, lo, hi, w); });
}

}  // namespace rnea
