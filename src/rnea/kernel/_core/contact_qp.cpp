// The per-row contact QP of rows of point and free contacts (contact_qp.hpp): the numpy
// code's steps (rnea.kernel.contact_qp._points, _dual) on one row at a time, its data in
// a thread's scratch (a few kB).
#include "contact_qp.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "parallel.hpp"

namespace rnea {

namespace {

// x = H^-1 g, H (6, 6) row-major (overwritten): LU with partial pivoting, as LAPACK's
// dgesv (numpy.linalg.solve).
void solve6(double* H, const double* g, double* x) {
    double r[6];
    for (int i = 0; i < 6; ++i) r[i] = g[i];
    for (int k = 0; k < 6; ++k) {
        int p = k;
        double best = std::fabs(H[k * 6 + k]);
        for (int i = k + 1; i < 6; ++i)
            if (std::fabs(H[i * 6 + k]) > best) best = std::fabs(H[i * 6 + k]), p = i;
        if (p != k) {
            for (int j = 0; j < 6; ++j) std::swap(H[k * 6 + j], H[p * 6 + j]);
            std::swap(r[k], r[p]);
        }
        const double d = H[k * 6 + k];
        if (d == 0.0) continue;
        for (int i = k + 1; i < 6; ++i) {
            const double l = H[i * 6 + k] / d;
            H[i * 6 + k] = l;
            for (int j = k + 1; j < 6; ++j) H[i * 6 + j] -= l * H[k * 6 + j];
            r[i] -= l * r[k];
        }
    }
    for (int i = 5; i >= 0; --i) {
        double s = r[i];
        for (int j = i + 1; j < 6; ++j) s -= H[i * 6 + j] * x[j];
        x[i] = s / H[i * 6 + i];
    }
}

double norm6(const double* v) {
    double s = 0.0;
    for (int i = 0; i < 6; ++i) s += v[i] * v[i];
    return std::sqrt(s);
}

// |Aw u - b| of a row.
double residual(const double* Aw, const double* b, const double* u, int m) {
    double r[6];
    for (int i = 0; i < 6; ++i) {
        double s = 0.0;
        for (int j = 0; j < m; ++j) s += Aw[i * m + j] * u[j];
        r[i] = s - b[i];
    }
    return norm6(r);
}

// One cone's state at lam: z = (B^T lam)'s local force, |z_t|, s, inside, polar.
struct ConeState {
    double z[3], t, s;
    bool inside, polar;
};

// A thread's scratch and the call's constants.
struct Row {
    const PointRows& P;
    int m, q, nf;
    std::vector<int> free;  // the columns of u outside the cones
    std::vector<double> Bt, c0, y, cy, Hf, X, ur, ua;
    std::vector<ConeState> cs, cc;
    const double* Aw = nullptr;
    const double* b = nullptr;
    const double* R = nullptr;

    explicit Row(const PointRows& P_) : P(P_), m(P_.m), q(P_.q) {
        std::vector<bool> cone(size_t(m), false);
        for (int j = 0; j < q; ++j)
            for (int r = 0; r < 3; ++r) cone[size_t(P.cols[j] + r)] = true;
        for (int j = 0; j < m; ++j)
            if (!cone[size_t(j)]) free.push_back(j);
        nf = int(free.size());
        Bt.resize(size_t(6 * m));
        c0.resize(size_t(m));
        y.resize(size_t(m));
        cy.resize(size_t(m));
        Hf.resize(36);
        X.resize(size_t(18));
        ur.resize(size_t(m));
        ua.resize(size_t(m));
        cs.resize(size_t(q));
        cc.resize(size_t(q));
    }

    // p = Pi(B^T lam + c0) (the cones' local forces, then the free columns) and the cones'
    // states.
    void project(const double* lam, double* p, ConeState* st) const {
        for (int j = 0; j < m; ++j) {
            double a = 0.0;
            for (int i = 0; i < 6; ++i) a += lam[i] * Bt[size_t(i * m + j)];
            p[j] = a + c0[size_t(j)];
        }
        for (int c = 0; c < q; ++c) {
            const double mu = P.mu[c], mu2 = 1 + mu * mu;
            ConeState& k = st[c];
            double* z = p + 3 * c;
            k.z[0] = z[0], k.z[1] = z[1], k.z[2] = z[2];
            k.t = std::hypot(z[0], z[1]);
            const double zn = z[2];
            k.inside = k.t <= mu * zn;
            k.polar = mu * k.t <= -zn;
            k.s = k.inside || k.polar ? 0.0 : (mu * k.t + zn) / mu2;
            const double f = k.inside ? 1.0 : mu * k.s / (k.t > 0 ? k.t : 1.0);
            z[0] *= f;
            z[1] *= f;
            z[2] = k.inside ? zn : k.s;
        }
    }

    // D(lam) and its gradient b - B p - eps lam.
    double value(const double* lam, const double* p, double eps, double* grad) const {
        double D = 0.0, pp = 0.0;
        for (int i = 0; i < 6; ++i) {
            double a = 0.0;
            for (int j = 0; j < m; ++j) a += Bt[size_t(i * m + j)] * p[j];
            grad[i] = b[i] - a - eps * lam[i];
            D += lam[i] * (b[i] - eps * lam[i] / 2);
        }
        for (int j = 0; j < m; ++j) pp += p[j] * p[j];
        return D - pp / 2;
    }

    // Semismooth Newton on the dual (contact_qp._dual) from lam (updated), eps >= 0,
    // center (nullptr: 0); u out; true when converged.
    bool dual(double* lam, double eps, double tol, int maxit, const double* center, double* u) {
        for (int c = 0; c < q; ++c) {
            const double* Rc = R + 9 * c;
            for (int i = 0; i < 6; ++i)
                for (int a = 0; a < 3; ++a) {
                    double s = 0.0;
                    for (int r = 0; r < 3; ++r) s += Aw[i * m + P.cols[c] + r] * Rc[r * 3 + a];
                    Bt[size_t(i * m + 3 * c + a)] = s;
                }
            for (int a = 0; a < 3; ++a) {
                double s = 0.0;
                if (center)
                    for (int r = 0; r < 3; ++r) s += Rc[r * 3 + a] * center[P.cols[c] + r];
                c0[size_t(3 * c + a)] = s;
            }
        }
        for (int f = 0; f < nf; ++f) {
            for (int i = 0; i < 6; ++i) Bt[size_t(i * m + 3 * q + f)] = Aw[i * m + free[size_t(f)]];
            c0[size_t(3 * q + f)] = center ? center[free[size_t(f)]] : 0.0;
        }
        double tr = 0.0;
        for (int e = 0; e < 6 * m; ++e) tr += Bt[size_t(e)] * Bt[size_t(e)];
        for (int i = 0; i < 6; ++i)
            for (int k = 0; k < 6; ++k) {
                double s = 0.0;
                for (int f = 0; f < nf; ++f)
                    s += Bt[size_t(i * m + 3 * q + f)] * Bt[size_t(k * m + 3 * q + f)];
                Hf[size_t(i * 6 + k)] = s;
            }
        const double lev = 1e-12 * (tr > 0 ? tr : 1.0);
        const double bn = std::max(norm6(b), 1e-300);

        bool converged = false;
        double grad[6], cg[6], step[6], cand[6], H[36];
        project(lam, y.data(), cs.data());
        double D = value(lam, y.data(), eps, grad);
        double last = std::numeric_limits<double>::infinity();
        for (int it = 0; it <= 3 * maxit; ++it) {
            const double gn = norm6(grad);
            if (gn <= tol * bn) {
                converged = true;
                break;
            }
            // past maxit only while the gradient at least halves per step
            if (it >= maxit && gn > 0.5 * last) break;
            last = gn;
            if (it == 3 * maxit) break;
            for (int e = 0; e < 36; ++e) H[e] = 0.0;
            for (int c = 0; c < q; ++c) {
                const ConeState& k = cs[size_t(c)];
                const double mu = P.mu[c], mu2 = 1 + mu * mu;
                const bool edge = !k.inside && !k.polar;
                const double tt = k.t > 0 ? k.t : 1.0;
                const double th0 = k.z[0] / tt, th1 = k.z[1] / tt;
                const double ca = edge ? 1 / std::sqrt(mu2) : 0.0;
                const double ce = std::sqrt(edge ? mu * k.s / tt : 0.0);
                const double in = k.inside ? 1.0 : 0.0;
                double Y[9] = {in, 0.0, 0.0, 0.0, in, 0.0, 0.0, 0.0, in};
                Y[0] += mu * th0 * ca;
                Y[3] += mu * th1 * ca;
                Y[6] += ca;
                Y[1] -= th1 * ce;
                Y[4] += th0 * ce;
                // X = (B Y)^T, three rows of six
                for (int r = 0; r < 3; ++r)
                    for (int i = 0; i < 6; ++i) {
                        double s = 0.0;
                        for (int a = 0; a < 3; ++a) s += Y[a * 3 + r] * Bt[size_t(i * m + 3 * c + a)];
                        X[size_t(r * 6 + i)] = s;
                    }
                for (int i = 0; i < 6; ++i)
                    for (int j = 0; j < 6; ++j) {
                        double s = 0.0;
                        for (int r = 0; r < 3; ++r) s += X[size_t(r * 6 + i)] * X[size_t(r * 6 + j)];
                        H[i * 6 + j] += s;
                    }
            }
            const double ridge = eps > 0 ? eps : lev * (1 + 1e6 * gn / bn);
            for (int i = 0; i < 6; ++i) {
                for (int j = 0; j < 6; ++j) H[i * 6 + j] += Hf[size_t(i * 6 + j)];
                H[i * 7] += ridge;
            }
            solve6(H, grad, step);
            double slope = 0.0;
            for (int i = 0; i < 6; ++i) slope += grad[i] * step[i];
            double alpha = 1.0;
            bool taken = false;
            for (int ls = 0; ls < 30; ++ls) {
                for (int i = 0; i < 6; ++i) cand[i] = lam[i] + alpha * step[i];
                project(cand, cy.data(), cc.data());
                const double cD = value(cand, cy.data(), eps, cg);
                double g2 = 0.0;
                for (int i = 0; i < 6; ++i) g2 += cg[i] * cg[i];
                // near the optimum D's increase is below its rounding: a step that halves
                // the gradient is taken too
                if (cD >= D + 1e-4 * alpha * slope || g2 <= 0.25 * (gn * gn)) {
                    for (int i = 0; i < 6; ++i) lam[i] = cand[i], grad[i] = cg[i];
                    D = cD;
                    std::swap(cs, cc);
                    taken = true;
                    break;
                }
                // the maximum of the parabola through D(0), D'(0) and D(alpha), within
                // [0.1, 0.5] alpha
                const double curv = (cD - D - alpha * slope) / (alpha * alpha);
                const double best = -slope / std::min(2 * curv, -1e-300);
                alpha = std::min(std::max(best, 0.1 * alpha), 0.5 * alpha);
            }
            if (!taken) break;  // stalled at rounding
        }
        project(lam, y.data(), cs.data());
        for (int c = 0; c < q; ++c) {
            const double* Rc = R + 9 * c;
            for (int r = 0; r < 3; ++r) {
                double s = 0.0;
                for (int a = 0; a < 3; ++a) s += Rc[r * 3 + a] * y[size_t(3 * c + a)];
                u[P.cols[c] + r] = s;
            }
        }
        for (int f = 0; f < nf; ++f) u[free[size_t(f)]] = y[size_t(3 * q + f)];
        return converged;
    }

    // contact_qp._points of one row.
    bool solve(int64_t n, double* u) {
        Aw = P.Aw + n * 6 * m;
        b = P.b + n * 6;
        R = P.R + n * 9 * q;
        double gram[36], lam0[6], lam[6];
        for (int i = 0; i < 6; ++i)
            for (int k = 0; k < 6; ++k) {
                double s = 0.0;
                for (int j = 0; j < m; ++j) s += Aw[i * m + j] * Aw[k * m + j];
                gram[i * 6 + k] = s;
            }
        double tr = 0.0;
        for (int i = 0; i < 6; ++i) tr += gram[i * 7];
        // a tiny Tikhonov term: the solve stays defined when the contacts cannot produce
        // some base direction
        const double delta = 1e-13 * (tr > 0 ? tr : 1.0);
        for (int i = 0; i < 6; ++i) gram[i * 7] += delta;
        solve6(gram, b, lam0);
        for (int j = 0; j < m; ++j) {
            double s = 0.0;
            for (int i = 0; i < 6; ++i) s += Aw[i * m + j] * lam0[i];
            u[j] = s;
        }
        const double bn = norm6(b);
        bool ok = residual(Aw, b, u, m) <= P.tol * bn;
        if (!q) return ok;
        double un = 0.0;
        for (int j = 0; j < m; ++j) un += u[j] * u[j];
        const double scale = std::max(std::sqrt(un), 1e-300);
        double gap = -std::numeric_limits<double>::infinity();
        for (int c = 0; c < q; ++c) {
            const double* Rc = R + 9 * c;
            const double* x = u + P.cols[c];
            double f[3];
            for (int a = 0; a < 3; ++a) f[a] = Rc[a] * x[0] + Rc[3 + a] * x[1] + Rc[6 + a] * x[2];
            gap = std::max(gap, (std::hypot(f[0], f[1]) - P.mu[c] * f[2]) / scale);
        }
        if (gap > 0) {
            for (int i = 0; i < 6; ++i) lam[i] = lam0[i];
            ok = dual(lam, 0.0, 0.1 * P.tol, P.newton, nullptr, u);
        }
        if (ok) return true;
        // proximal steps u_k+1 = argmin |Aw u - b|^2 + eps_k |u - u_k|^2 over the cones
        const double sc = (tr > 0 ? tr : 1.0) / m;
        for (int i = 0; i < 6; ++i) lam[i] = lam0[i];
        std::fill(ur.begin(), ur.end(), 0.0);
        for (int k = 0; k < P.nprox; ++k) {
            if (k)
                for (int i = 0; i < 6; ++i) lam[i] = lam[i] * (P.prox[k - 1] / P.prox[k]);
            dual(lam, P.prox[k] * sc, 1e-10, P.prox_newton, ur.data(), ua.data());
            std::swap(ur, ua);
        }
        // a row the proximal steps nearly explain is feasible, or at the edge of it
        if (residual(Aw, b, ur.data(), m) <= 1e-3 * bn) {
            for (int i = 0; i < 6; ++i) lam[i] = lam0[i];
            if (dual(lam, 0.0, 0.1 * P.tol, 50, nullptr, ua.data())) std::swap(ur, ua);
        }
        std::copy(ur.begin(), ur.end(), u);
        return residual(Aw, b, u, m) <= P.tol * bn;
    }
};

}  // namespace

void contact_qp_points(const PointRows& rows, double* u, uint8_t* ok, int threads) {
    parallel_blocks(rows.N, threads, 4096, [&](int, int64_t lo, int64_t hi) {
        Row row(rows);
        for (int64_t n = lo; n < hi; ++n) ok[n] = row.solve(n, u + n * rows.m) ? 1 : 0;
    });
}

}  // namespace rnea
