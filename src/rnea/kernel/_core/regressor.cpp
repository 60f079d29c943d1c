// The joint-torque regressor, row by row: each body's wrench F = G Vdot - ad_V^T G V is
// K(Vdot) pi - ad_V^T K(V) pi with G V = K(V) pi (ten parameters, Pinocchio's order m, mc,
// Ixx, Ixy, Iyy, Ixz, Iyz, Izz); its 6 x 10 matrix is carried to every ancestor by Ad^T and
// projected on each joint's screw there (regressor.py says the same in numpy).
#include "regressor.hpp"

#include <algorithm>
#include <thread>
#include <vector>

namespace rnea {
namespace {

// The I entries' (row, column), in the order of the parameters 4..9.
constexpr int IR[6] = {0, 0, 1, 0, 1, 2};
constexpr int IC[6] = {0, 1, 1, 2, 2, 2};

inline void cross(const double* a, const double* b, double* out) {
    out[0] = a[1] * b[2] - a[2] * b[1];
    out[1] = a[2] * b[0] - a[0] * b[2];
    out[2] = a[0] * b[1] - a[1] * b[0];
}

// K(V) (6 x 10, row-major) with G V = K(V) pi.
void momentum(const double* w, const double* v, double K[6][10]) {
    for (int d = 0; d < 6; ++d)
        for (int c = 0; c < 10; ++c) K[d][c] = 0.0;
    for (int d = 0; d < 3; ++d) K[3 + d][0] = v[d];  // m v
    for (int a = 0; a < 3; ++a) {
        double e[3] = {0.0, 0.0, 0.0}, t[3];
        e[a] = 1.0;
        cross(e, v, t);  // h x v
        for (int d = 0; d < 3; ++d) K[d][1 + a] = t[d];
        cross(w, e, t);  // w x h
        for (int d = 0; d < 3; ++d) K[3 + d][1 + a] = t[d];
    }
    for (int k = 0; k < 6; ++k) {  // I w
        K[IR[k]][4 + k] += w[IC[k]];
        if (IR[k] != IC[k]) K[IC[k]][4 + k] += w[IR[k]];
    }
}

void rows_span(const double* T, const double* V, const double* Vd, const double* A,
               const int32_t* parent, int slots, int fb, int64_t N, int64_t P, double* Y,
               int64_t lo, int64_t hi) {
    const int off = 6 * fb;
    const int64_t nrows = off + (slots - fb);
    for (int64_t r = lo; r < hi; ++r) {
        double* Yr = Y + r * nrows * P;
        for (int k = 0; k < slots; ++k) {
            double w[3], v[3], dw[3], dv[3];
            for (int d = 0; d < 3; ++d) {
                w[d] = V[(int64_t(k) * 6 + d) * N + r];
                v[d] = V[(int64_t(k) * 6 + 3 + d) * N + r];
                dw[d] = Vd[(int64_t(k) * 6 + d) * N + r];
                dv[d] = Vd[(int64_t(k) * 6 + 3 + d) * N + r];
            }
            double KV[6][10], X[6][10];
            momentum(w, v, KV);
            momentum(dw, dv, X);
            // X = K(Vdot) - ad_V^T K(V): top += w x K_top + v x K_bot, bottom += w x K_bot.
            for (int c = 0; c < 10; ++c) {
                double top[3] = {KV[0][c], KV[1][c], KV[2][c]};
                double bot[3] = {KV[3][c], KV[4][c], KV[5][c]};
                double a[3], b[3], e[3];
                cross(w, top, a);
                cross(v, bot, b);
                cross(w, bot, e);
                for (int d = 0; d < 3; ++d) {
                    X[d][c] += a[d] + b[d];
                    X[3 + d][c] += e[d];
                }
            }
            int i = k;
            while (true) {
                if (i < fb) {
                    for (int d = 0; d < 6; ++d)
                        for (int c = 0; c < 10; ++c) Yr[d * P + 10 * k + c] = X[d][c];
                } else {
                    const double* Ai = A + 6 * (i - fb);
                    double* row = Yr + (off + i - fb) * P + 10 * k;
                    for (int c = 0; c < 10; ++c) {
                        double s = 0.0;
                        for (int d = 0; d < 6; ++d) s += Ai[d] * X[d][c];
                        row[c] = s;
                    }
                }
                const int up = parent[i];
                if (up < 0) break;
                // Ad_T^T, T = T_{i,parent(i)} = [R | p]: (R^T (m - p x f), R^T f).
                double R[3][3], p[3];
                for (int a = 0; a < 3; ++a) {
                    for (int b = 0; b < 3; ++b) R[a][b] = T[(int64_t(i) * 12 + 4 * a + b) * N + r];
                    p[a] = T[(int64_t(i) * 12 + 4 * a + 3) * N + r];
                }
                for (int c = 0; c < 10; ++c) {
                    double m[3] = {X[0][c], X[1][c], X[2][c]};
                    double f[3] = {X[3][c], X[4][c], X[5][c]};
                    double pf[3];
                    cross(p, f, pf);
                    for (int d = 0; d < 3; ++d) m[d] -= pf[d];
                    for (int a = 0; a < 3; ++a) {
                        X[a][c] = R[0][a] * m[0] + R[1][a] * m[1] + R[2][a] * m[2];
                        X[3 + a][c] = R[0][a] * f[0] + R[1][a] * f[1] + R[2][a] * f[2];
                    }
                }
                i = up;
            }
        }
    }
}

}  // namespace

void regressor_rows(const double* T, const double* V, const double* Vd, const double* A,
                    const int32_t* parent, int slots, int fb, int64_t N, int64_t P, double* Y,
                    int threads) {
    threads = int(std::max<int64_t>(1, std::min<int64_t>(threads, N / 64)));
    if (threads == 1) {
        rows_span(T, V, Vd, A, parent, slots, fb, N, P, Y, 0, N);
        return;
    }
    std::vector<std::thread> pool;
    const int64_t step = (N + threads - 1) / threads;
    for (int k = 1; k < threads; ++k) {
        const int64_t lo = k * step, hi = std::min<int64_t>(N, lo + step);
        if (lo < hi)
            pool.emplace_back(rows_span, T, V, Vd, A, parent, slots, fb, N, P, Y, lo, hi);
    }
    rows_span(T, V, Vd, A, parent, slots, fb, N, P, Y, 0, std::min<int64_t>(N, step));
    for (auto& t : pool) t.join();
}

}  // namespace rnea
