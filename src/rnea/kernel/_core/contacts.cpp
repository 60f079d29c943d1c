// Contact wrenches over rows (contacts.hpp): rnea.kernel.contacts' numpy equations, row
// by row (the same numbers to rounding). The frames' poses come from kinematics() on
// blocks of rows small enough to stay in cache.
#include "contacts.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

namespace rnea {

namespace {

// Rows per block: the poses of a few frames for these rows stay in L2.
constexpr int64_t CONTACT_ROWS = 256;

inline void cross(const double* a, const double* b, double* o) {
    o[0] = a[1] * b[2] - a[2] * b[1];
    o[1] = a[2] * b[0] - a[0] * b[2];
    o[2] = a[0] * b[1] - a[1] * b[0];
}

inline double norm3(const double* v) { return std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]); }

inline double norm6(const double* v) {
    double s = 0.0;
    for (int e = 0; e < 6; ++e) s += v[e] * v[e];
    return std::sqrt(s);
}

// R v and R^T v of a pose T (4, 4) row-major.
inline void rotate(const double* T, const double* v, double* o) {
    for (int i = 0; i < 3; ++i) o[i] = T[4 * i] * v[0] + T[4 * i + 1] * v[1] + T[4 * i + 2] * v[2];
}

inline void rotate_back(const double* T, const double* v, double* o) {
    for (int i = 0; i < 3; ++i) o[i] = T[i] * v[0] + T[4 + i] * v[1] + T[8 + i] * v[2];
}

// The minimum-norm wrenches x (k, 6) of one row whose active contacts have no
// constraint: one 6-D contact alone, f = b_f, m = b_m - d x f; else the closed form of
// contacts._full_rank (a 6-D contact, or three points not on a line), else zeros. inv_w2
// (k,): 1 / w_c^2.
void solve_row(const ContactSpec& s, const double* inv_w2, const uint8_t* act, const double* d,
               const double* b, double* x) {
    const int k = s.k;
    std::fill(x, x + 6 * k, 0.0);
    int count = 0, six = 0, points = 0;
    for (int c = 0; c < k; ++c) {
        count += act[c] != 0;
        six += act[c] && s.kind[c] != 1;
        points += act[c] && s.kind[c] == 1;
    }
    if (count == 1 && six == 1) {
        for (int c = 0; c < k; ++c)
            if (act[c]) {
                double* xc = x + 6 * c;
                xc[3] = b[3];
                xc[4] = b[4];
                xc[5] = b[5];
                double dxf[3];
                cross(d + 3 * c, xc + 3, dxf);
                for (int e = 0; e < 3; ++e) xc[e] = b[e] - dxf[e];
            }
        return;
    }
    if (!(six > 0 || points >= 3)) return;
    // Products by reciprocals where numpy divides: the same numbers to rounding, a
    // fraction of the divisions' time.
    double sum = 0.0, diag = 0.0, qv[3] = {0, 0, 0}, dd[6] = {0, 0, 0, 0, 0, 0};
    static constexpr int I[6] = {0, 0, 0, 1, 1, 2}, J[6] = {0, 1, 2, 1, 2, 2};
    for (int c = 0; c < k; ++c) {
        const double a = act[c] ? inv_w2[c] : 0.0;
        sum += a;
        if (s.kind[c] != 1) diag += a;
    }
    const double inv_sum = 1.0 / sum;
    for (int c = 0; c < k; ++c) {
        const double a = act[c] ? inv_w2[c] : 0.0;
        const double* dc = d + 3 * c;
        const double ad[3] = {a * dc[0], a * dc[1], a * dc[2]};
        for (int e = 0; e < 3; ++e) qv[e] += ad[e];
        diag += ad[0] * dc[0] + ad[1] * dc[1] + ad[2] * dc[2];
        for (int e = 0; e < 6; ++e) dd[e] += ad[I[e]] * dc[J[e]];
    }
    diag -= (qv[0] * qv[0] + qv[1] * qv[1] + qv[2] * qv[2]) * inv_sum;
    double m[6];
    for (int e = 0; e < 6; ++e) m[e] = qv[I[e]] * qv[J[e]] * inv_sum - dd[e];
    const double m00 = m[0] + diag, m01 = m[1], m02 = m[2], m11 = m[3] + diag, m12 = m[4],
                 m22 = m[5] + diag;
    double qb[3], rhs[3];
    cross(qv, b + 3, qb);
    for (int e = 0; e < 3; ++e) rhs[e] = b[e] - qb[e] * inv_sum;
    const double c00 = m11 * m22 - m12 * m12, c01 = m02 * m12 - m01 * m22,
                 c02 = m01 * m12 - m02 * m11;
    const double c11 = m00 * m22 - m02 * m02, c12 = m01 * m02 - m00 * m12,
                 c22 = m00 * m11 - m01 * m01;
    const double det = m00 * c00 + m01 * c01 + m02 * c02;
    const double scale = (m00 + m11 + m22) / 3;
    if (!(std::fabs(det) > 1e-10 * (scale * scale * scale))) return;  // points on a line
    const double inv_det = 1.0 / det;
    const double lam_m[3] = {(c00 * rhs[0] + c01 * rhs[1] + c02 * rhs[2]) * inv_det,
                             (c01 * rhs[0] + c11 * rhs[1] + c12 * rhs[2]) * inv_det,
                             (c02 * rhs[0] + c12 * rhs[1] + c22 * rhs[2]) * inv_det};
    double ql[3], lam_f[3];
    cross(qv, lam_m, ql);
    for (int e = 0; e < 3; ++e) lam_f[e] = (b[3 + e] + ql[e]) * inv_sum;
    for (int c = 0; c < k; ++c) {
        const double inv = act[c] ? inv_w2[c] : 0.0;
        double* xc = x + 6 * c;
        double ld[3];
        cross(lam_m, d + 3 * c, ld);
        for (int e = 0; e < 3; ++e) xc[3 + e] = inv * (ld[e] + lam_f[e]);
        if (s.kind[c] != 1)
            for (int e = 0; e < 3; ++e) xc[e] = inv * lam_m[e];
    }
}

// The carriers' screws in {0} of one row: angular R_j a_j and linear R_j l_j (a_j, l_j
// the halves of A_j, their zero components skipped, as contacts._subtract_loads sums them),
// each part (a, 3) in wa, wl; a part of A_j that is zero is left unset (its use skipped).
void world_screws(const ContactSpec& s, int a, const double* Tcarriers, double* wa, double* wl) {
    for (int j = 0; j < a; ++j) {
        const double* Tj = Tcarriers + 16 * j;
        for (int part = 0; part < 2; ++part) {
            const double* sc = s.screw + 6 * j + 3 * part;
            double* s0 = (part == 0 ? wa : wl) + 3 * j;
            bool first = true;
            for (int i = 0; i < 3; ++i) {
                if (sc[i] == 0.0) continue;
                for (int e = 0; e < 3; ++e) {
                    const double t = Tj[4 * e + i] * sc[i];
                    s0[e] = first ? t : s0[e] + t;
                }
                first = false;
            }
        }
    }
}

inline bool zero3(const double* v) { return v[0] == 0.0 && v[1] == 0.0 && v[2] == 0.0; }

// tau (6 + n,) -= J^T x of one row: the base's rows the wrenches moved to {b}'s origin and
// axes, joint j its screw in {0} (wa, wl) against each wrench it carries
// (contacts._subtract_loads).
void subtract_loads(const ContactSpec& s, int a, const double* T, const double* wa,
                    const double* wl, const double* x, const double* pc, double* tau) {
    const int k = s.k;
    const double* Tb = T + 16 * k;
    const double pb[3] = {Tb[3], Tb[7], Tb[11]};
    double moment[3] = {0, 0, 0}, force[3] = {0, 0, 0};
    for (int c = 0; c < k; ++c) {
        const double* xc = x + 6 * c;
        const double r[3] = {pc[3 * c] - pb[0], pc[3 * c + 1] - pb[1], pc[3 * c + 2] - pb[2]};
        double rf[3];
        cross(r, xc + 3, rf);
        for (int e = 0; e < 3; ++e) {
            moment[e] += xc[e] + rf[e];
            force[e] += xc[3 + e];
        }
    }
    double back[3];
    rotate_back(Tb, moment, back);
    for (int e = 0; e < 3; ++e) tau[e] -= back[e];
    rotate_back(Tb, force, back);
    for (int e = 0; e < 3; ++e) tau[3 + e] -= back[e];
    for (int c = 0; c < k; ++c) {
        const double *xc = x + 6 * c, *p = pc + 3 * c;
        for (int j = 0; j < a; ++j) {
            if (!s.carries[c * a + j]) continue;
            const double* Tj = T + 16 * (k + 1 + j);
            const double* A = s.screw + 6 * j;
            double power = 0.0;
            if (!zero3(A)) {
                const double r[3] = {p[0] - Tj[3], p[1] - Tj[7], p[2] - Tj[11]};
                double against[3];
                cross(r, xc + 3, against);
                for (int e = 0; e < 3; ++e) against[e] = xc[e] + against[e];
                const double* s0 = wa + 3 * j;
                power += s0[0] * against[0] + s0[1] * against[1] + s0[2] * against[2];
            }
            if (!zero3(A + 3)) {
                const double* s0 = wl + 3 * j;
                power += s0[0] * xc[3] + s0[1] * xc[4] + s0[2] * xc[5];
            }
            tau[6 + s.joint[j]] -= power;
        }
    }
}

// The speed in {0} of contact c's point p of one row, from the base's body twist (w, v)
// and the joints that carry it: R_b v + (R_b w) x (p - p_b) + sum_j (R_j l_j qd_j +
// (R_j a_j qd_j) x (p - p_j)); the twist the frame kinematics would give, at p.
double point_speed(const ContactSpec& s, int a, int c, const double* T, const double* wa,
                   const double* wl, const double* twist, const double* qd,
                   const int32_t* column, const double* p) {
    const int k = s.k;
    const double* Tb = T + 16 * k;
    double w[3], v[3], r[3], wr[3];
    rotate(Tb, twist, w);
    rotate(Tb, twist + 3, v);
    for (int e = 0; e < 3; ++e) r[e] = p[e] - Tb[4 * e + 3];
    cross(w, r, wr);
    for (int e = 0; e < 3; ++e) v[e] += wr[e];
    for (int j = 0; j < a; ++j) {
        if (!s.carries[c * a + j]) continue;
        const double* A = s.screw + 6 * j;
        const double u = qd[column[j]];
        if (!zero3(A + 3))
            for (int e = 0; e < 3; ++e) v[e] += wl[3 * j + e] * u;
        if (!zero3(A)) {
            const double* Tj = T + 16 * (k + 1 + j);
            const double wj[3] = {wa[3 * j] * u, wa[3 * j + 1] * u, wa[3 * j + 2] * u};
            for (int e = 0; e < 3; ++e) r[e] = p[e] - Tj[4 * e + 3];
            cross(wj, r, wr);
            for (int e = 0; e < 3; ++e) v[e] += wr[e];
        }
    }
    return norm3(v);
}

void block(const Rows& rows, const KinFrames& f, const ContactSpec& s, const ContactOut& out,
           Workspaces& ws, int64_t lo, int64_t hi, std::vector<double>& buf) {
    const int k = s.k, F = f.k, n = rows.m.n, a = F - k - 1;
    const int64_t N = hi - lo;
    // With the carriers' poses at hand the points' speeds come from their screws; else
    // from the frames' twists (a second pass of the kinematics).
    const bool twists = out.find_active && a == 0;
    buf.resize(size_t(N) * F * (16 + (twists ? 6 : 0)));
    const int64_t width = s.qcol ? s.qwidth : n;  // the rows' columns
    Rows sub(rows);
    sub.N = N;
    sub.q = rows.q + lo * n;
    sub.qd = rows.qd && twists ? rows.qd + lo * n : nullptr;
    std::vector<double> gathered;
    if (s.qcol) {  // the chain's columns of the rows
        gathered.resize(size_t(N) * n * (twists ? 2 : 1));
        for (int64_t i = 0; i < N; ++i)
            for (int j = 0; j < n; ++j) {
                gathered[size_t(i * n + j)] = rows.q[(lo + i) * width + s.qcol[j]];
                if (twists) gathered[size_t((N + i) * n + j)] = rows.qd[(lo + i) * width + s.qcol[j]];
            }
        sub.q = gathered.data();
        sub.qd = twists ? gathered.data() + N * n : nullptr;
    }
    sub.qdd = nullptr;
    sub.pose = rows.pose + lo * 7;
    sub.twist = rows.twist + lo * 6;
    sub.dtwist = rows.dtwist ? rows.dtwist + lo * 6 : nullptr;
    KinOut o;
    o.T = buf.data();
    o.V = twists ? buf.data() + size_t(N) * F * 16 : nullptr;
    kinematics(sub, f, KinBodies{}, o, 1, ws);
    std::vector<double> d(size_t(3) * k), xs(size_t(6) * k), inv_w2(static_cast<size_t>(k));
    std::vector<double> wa(size_t(3) * a), wl(size_t(3) * a);
    std::vector<int32_t> column(static_cast<size_t>(a));
    for (int j = 0; j < a; ++j) {  // carrier j's column of the rows
        const int32_t joint = f.slot[k + 1 + j] - 1;
        column[size_t(j)] = s.qcol ? s.qcol[joint] : joint;
    }
    for (int c = 0; c < k; ++c) inv_w2[size_t(c)] = 1.0 / (s.weight[c] * s.weight[c]);
    bool any_point = false;
    for (int e = 0; e < 3 * k; ++e) any_point = any_point || s.point[e] != 0.0;
    for (int64_t i = 0; i < N; ++i) {
        const int64_t row = lo + i;
        const double* T = o.T + i * F * 16;
        double* pc = out.pc + row * k * 3;
        uint8_t* act = out.active + row * k;
        if (a) world_screws(s, a, T + 16 * (k + 1), wa.data(), wl.data());
        for (int c = 0; c < k; ++c) {
            const double* Tc = T + 16 * c;
            double arm[3] = {0, 0, 0};
            if (any_point) rotate(Tc, s.point + 3 * c, arm);
            for (int e = 0; e < 3; ++e) pc[3 * c + e] = Tc[4 * e + 3] + arm[e];
            if (!out.find_active) continue;
            double speed;
            if (twists) {
                const double* V = o.V + (i * F + c) * 6;
                double wa_[3], vp[3];
                cross(V, arm, wa_);
                for (int e = 0; e < 3; ++e) vp[e] = V[3 + e] + wa_[e];
                speed = norm3(vp);
            } else {
                speed = point_speed(s, a, c, T, wa.data(), wl.data(), rows.twist + row * 6,
                                    rows.qd + row * width, column.data(), pc + 3 * c);
            }
            act[c] = uint8_t(pc[3 * c + 2] <= s.height && speed <= s.speed);
        }
        double* tau = out.tau + row * out.tau_cols;
        const double* Tb = T + 16 * k;
        double b[6];
        rotate(Tb, tau, b);
        rotate(Tb, tau + 3, b + 3);
        for (int c = 0; c < k; ++c)
            for (int e = 0; e < 3; ++e) d[3 * c + e] = pc[3 * c + e] - Tb[4 * e + 3];
        if (out.d) std::copy(d.begin(), d.end(), out.d + row * k * 3);
        if (out.b) std::copy(b, b + 6, out.b + row * 6);
        if (out.R)
            for (int c = 0; c < k; ++c)
                for (int e = 0; e < 9; ++e)
                    out.R[(row * k + c) * 9 + e] = T[16 * c + 4 * (e / 3) + e % 3];
        double* x = out.x ? out.x + row * k * 6 : xs.data();
        if (out.solve) {
            bool qp = false;
            for (int c = 0; c < k; ++c) qp = qp || (act[c] && s.kind[c] != 0);
            out.qp[row] = uint8_t(qp);
            if (qp) {
                std::fill(x, x + 6 * k, 0.0);
                continue;
            }
            solve_row(s, inv_w2.data(), act, d.data(), b, x);
        }
        if (out.apply) {
            const double r = norm6(tau);
            subtract_loads(s, a, T, wa.data(), wl.data(), x, pc, tau);
            const double scale = std::max(r, s.scale);
            out.ok[row] = uint8_t(norm6(tau) <= s.rtol * (scale > 0 ? scale : 1.0));
        }
    }
}

}  // namespace

void contact_rows(const Rows& rows, const KinFrames& frames, const ContactSpec& spec,
                  const ContactOut& out, int threads, Workspaces& ws) {
    std::vector<std::vector<double>> bufs(size_t(std::max(threads, 1)));
    parallel_blocks(rows.N, threads, CONTACT_ROWS, [&](int t, int64_t lo, int64_t hi) {
        block(rows, frames, spec, out, ws, lo, hi, bufs[size_t(t)]);
    });
}

}  // namespace rnea
