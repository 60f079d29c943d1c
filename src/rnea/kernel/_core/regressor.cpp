// The joint-torque regressor, row by row: each body's wrench F = G Vdot - ad_V^T G V is
// K(Vdot) pi - ad_V^T K(V) pi with G V = K(V) pi (ten parameters, Pinocchio's order m, mc,
// Ixx, Ixy, Iyy, Ixz, Iyz, Izz); its 6 x 10 matrix is carried to every ancestor by Ad^T and
// projected on each joint's screw there (rnea.kernel.regressor says the same in numpy).
#include "regressor.hpp"

#include "parallel.hpp"
#include "spatial.hpp"

namespace rnea {
namespace {

// The I entries' (row, column), in the order of the parameters 4..9.
constexpr int IR[6] = {0, 0, 1, 0, 1, 2};
constexpr int IC[6] = {0, 1, 1, 2, 2, 2};

// K(V) (6 x 10, row-major) with G V = K(V) pi.
inline void momentum(const double* w, const double* v, double K[6][10]) {
    for (int d = 0; d < 6; ++d)
        for (int c = 0; c < 10; ++c) K[d][c] = 0.0;
    for (int d = 0; d < 3; ++d) K[3 + d][0] = v[d];  // m v
    for (int a = 0; a < 3; ++a) {
        double e[3] = {0.0, 0.0, 0.0}, t[3];
        e[a] = 1.0;
        cross3(e, v, t);  // h x v
        for (int d = 0; d < 3; ++d) K[d][1 + a] = t[d];
        cross3(w, e, t);  // w x h
        for (int d = 0; d < 3; ++d) K[3 + d][1 + a] = t[d];
    }
    for (int k = 0; k < 6; ++k) {  // I w
        K[IR[k]][4 + k] += w[IC[k]];
        if (IR[k] != IC[k]) K[IC[k]][4 + k] += w[IR[k]];
    }
}

RNEA_INLINE void rows_span(const double* T, const double* V, const double* Vd, const double* A,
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
                cross3(w, top, a);
                cross3(v, bot, b);
                cross3(w, bot, e);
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
                // Ad_T^T, T = T_{i,parent(i)} (the dump's lanes: stride N).
                for (int c = 0; c < 10; ++c) {
                    const double x[6] = {X[0][c], X[1][c], X[2][c], X[3][c], X[4][c], X[5][c]};
                    double o[6];
                    ad_t_transpose(T + int64_t(i) * 12 * N, N, r, x, o);
                    for (int d = 0; d < 6; ++d) X[d][c] = o[d];
                }
                i = up;
            }
        }
    }
}

using Body = void (*)(const double*, const double*, const double*, const double*,
                      const int32_t*, int, int, int64_t, int64_t, double*, int64_t, int64_t);

#define RNEA_REGRESSOR(SET, ATTR)                                                          \
    ATTR void rows_##SET(const double* T, const double* V, const double* Vd, const double* A, \
                         const int32_t* parent, int slots, int fb, int64_t N, int64_t P,     \
                         double* Y, int64_t lo, int64_t hi) {                                \
        rows_span(T, V, Vd, A, parent, slots, fb, N, P, Y, lo, hi);                          \
    }
RNEA_FOR_ISAS(RNEA_REGRESSOR)
#undef RNEA_REGRESSOR

#define RNEA_REGRESSOR_ENTRY(SET, ATTR) rows_##SET,
const Body TABLE[] = {RNEA_FOR_ISAS(RNEA_REGRESSOR_ENTRY)};
#undef RNEA_REGRESSOR_ENTRY

}  // namespace

void regressor_rows(const double* T, const double* V, const double* Vd, const double* A,
                    const int32_t* parent, int slots, int fb, int64_t N, int64_t P, double* Y,
                    int threads) {
    const Body body = TABLE[isa_index()];
    parallel_blocks(N, threads, 4096, [&](int, int64_t lo, int64_t hi) {
        body(T, V, Vd, A, parent, slots, fb, N, P, Y, lo, hi);
    });
}

}  // namespace rnea
