// sin and cos as rnea.kernel.spatial.sincos, operation for operation: Cody-Waite reduction
// by pi/2 in three parts, fdlibm's polynomials on [-pi/4, pi/4], and libm's sin/cos beyond
// SINCOS_LIMIT (the libm Python's math.sin calls). Straight-line arithmetic with selects,
// so that the loop over lanes vectorises.
#pragma once

#include <cmath>
#include <cstdint>
#include <cstring>

#include "platform.hpp"

namespace rnea {

constexpr double SINCOS_LIMIT = 1e5;
constexpr double PIO2_1 = 1.57079632673412561417e+00;  // pi/2 = PIO2_1 + PIO2_2 + PIO2_2T
constexpr double PIO2_2 = 6.07710050630396597660e-11;
constexpr double PIO2_2T = 2.02226624879595063154e-21;
constexpr double INVPIO2 = 6.36619772367581382433e-01;

RNEA_INLINE uint64_t bits_of(double x) {
    uint64_t u;
    std::memcpy(&u, &x, 8);
    return u;
}
RNEA_INLINE double of_bits(uint64_t u) {
    double x;
    std::memcpy(&x, &u, 8);
    return x;
}

// (sin x, cos x) for |x| <= SINCOS_LIMIT, branch-free.
RNEA_INLINE void sincos_reduced(double x, double& s_out, double& c_out) {
    const double n = std::floor(x * INVPIO2 + 0.5);
    const double r = x - n * PIO2_1;
    const double w = n * PIO2_2;
    double y = r - w;
    y = y - (n * PIO2_2T - ((r - y) - w));
    const double z = y * y;
    const double sp = y + y * z * (-1.66666666666666324348e-01 + z * (
        8.33333333332248946124e-03 + z * (-1.98412698298579493134e-04 + z * (
            2.75573137070700676789e-06 + z * (-2.50507602534068634195e-08 + z *
                                              1.58969099521155010221e-10)))));
    const double cp = 1.0 - 0.5 * z + z * z * (4.16666666666666019037e-02 + z * (
        -1.38888888888741095749e-03 + z * (2.48015872894767294178e-05 + z * (
            -2.75573143513906633035e-07 + z * (2.08757232129817482790e-09 + z *
                                               -1.13596475577881948265e-11)))));
    // int(n) & 3 of the reference from n + 1.5 2^52 (exact for |n| < 2^51: n mod 4 in the
    // low bits of its mantissa), and the reference's negations as flips of the sign bit:
    // integer operations on the lanes, no conversion (AVX2 has no double -> int64 one).
    const uint64_t quadrant = bits_of(n + 6755399441055744.0);
    const bool odd = quadrant & 1;
    const double s = odd ? cp : sp, c = odd ? sp : cp;
    s_out = of_bits(bits_of(s) ^ ((quadrant & 2) << 62));
    c_out = of_bits(bits_of(c) ^ (((quadrant + 1) & 2) << 62));
}

// s[r], c[r] = sin(k q[r]), cos(k q[r]) for r < nl.
RNEA_INLINE void sincos_lanes(double k, const double* RNEA_RESTRICT q, double* RNEA_RESTRICT s,
                              double* RNEA_RESTRICT c, int nl) {
    int64_t beyond = 0;  // lanes past SINCOS_LIMIT (or not finite): rare, then fixed below
    RNEA_LANES
    for (int r = 0; r < nl; ++r) {
        const double x = k * q[r];
        const bool in = std::fabs(x) <= SINCOS_LIMIT;
        sincos_reduced(in ? x : 0.0, s[r], c[r]);
        beyond |= in ? 0 : 1;
    }
    if (!beyond) return;
    RNEA_SCALAR_LIBM
    for (int r = 0; r < nl; ++r) {  // a loop of its own: the one above stays branch-free
        const double x = k * q[r];
        if (!(std::fabs(x) <= SINCOS_LIMIT)) {
            if (std::isfinite(x)) {
                s[r] = std::sin(x);
                c[r] = std::cos(x);
            } else {  // inf or NaN: NaN, as from libm
                s[r] = c[r] = std::nan("");
            }
        }
    }
}

}  // namespace rnea
