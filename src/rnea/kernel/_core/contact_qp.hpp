// The per-row contact QP of rows whose active contacts are points and free wrenches
// (rnea.kernel.contact_qp's _points and _dual, row by row: the same algorithm, stopping
// rules and fallbacks, the same numbers to rounding): min |u| s.t. Aw u = b with each
// point's force in its exact friction cone |f_t| <= mu f_n (the other columns free), by
// the minimum-norm solution where it is inside the cones, else a semismooth Newton method
// on the dual of the six base equations; a row whose Newton iteration does not meet
// Aw u = b gets the least residual by proximal steps (the same Newton method with eps > 0).
#pragma once

#include <cstdint>

namespace rnea {

struct PointRows {
    int64_t N = 0;
    int m = 0;                      // u's columns
    int q = 0;                      // the exact cones
    const double* Aw = nullptr;     // (N, 6, m) the base's equations in the weighted u
    const double* b = nullptr;      // (N, 6)
    const double* R = nullptr;      // (N, q, 3, 3) each cone's contact frame in {0}
    const int32_t* cols = nullptr;  // (q,) each cone's first of its three columns in u
    const double* mu = nullptr;     // (q,) friction coefficients
    double tol = 1e-9;              // ok: |Aw u - b| <= tol |b|
    int newton = 12;                // Newton steps of the exact solve (contact_qp.NEWTON)
    int prox_newton = 15;           // and of each proximal step (PROX_NEWTON)
    const double* prox = nullptr;   // (nprox,) the proximal steps' eps (of tr / m), PROX
    int nprox = 0;
};

// u (N, m) the wrenches in the weighted variables, inside the cones; ok (N,) 1 where
// Aw u = b was met. Rows split over threads; every row's result is the same whichever.
void contact_qp_points(const PointRows& rows, double* u, uint8_t* ok, int threads);

}  // namespace rnea
