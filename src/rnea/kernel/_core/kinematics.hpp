// Frame kinematics over trajectory rows (rnea.kernel.kinematics): the poses in {0} of
// frames fixed to links, their Jacobians, twists and spatial accelerations in a chosen
// reference, the centre of mass with its velocity, the centroidal momentum and its matrix.
// One forward pass per row (gravity off) on the lanes of drivers.cpp, split over threads
// by parallel_blocks, compiled for every instruction set of RNEA_FOR_ISAS.
#pragma once

#include <cstdint>

#include "drivers.hpp"

namespace rnea {

// The frames of a call: k frames, each fixed to a slot (0 the base: {0} of a fixed base,
// {b} of a floating one; i = j + 1 for kernel joint j) at the constant pose M (12,)
// ([R | p] row-major) in that slot's frame. reference: 0 "local" (in the frame), 1
// "world" (spatial, in {0}), 2 "aligned" (at the frame's origin in {0}'s axes).
struct KinFrames {
    int k = 0;
    const int32_t* slot = nullptr;  // (k,)
    const double* M = nullptr;      // (k, 12)
    int reference = 0;
};

// The bodies with mass for the centroidal quantities: nb of them, slot (nb,) as
// KinFrames', and per body (nb, 10): m, its centre of mass c (3,) in {slot}, its
// rotational inertia about c in {slot} (Ixx, Ixy, Ixz, Iyy, Iyz, Izz); mass their sum.
// G (nb, 36) each body's spatial inertia in {slot} (its momentum G V).
struct KinBodies {
    int nb = 0;
    const int32_t* slot = nullptr;
    const double* body = nullptr;
    const double* G = nullptr;
    double mass = 0.0;
};

// The outputs, each nullptr when not asked for (row-major, N the rows, nv = n (+ 6)):
//   T (N, k, 4, 4) T_{0,f};  Q (N, k, 7) the same as (x, y, z, qw, qx, qy, qz), qw >= 0;
//   J (N, k, 6, nv) twist = J qd in the reference (nv the
//   columns above);
//   V, A (N, k, 6) twist and spatial acceleration (d/dt of the body twist) in it;
//   com, vcom (N, 3) in {0};  h (N, 6) = (k_G, l) the centroidal momentum;
//   Ag (N, 6, nv) the centroidal momentum matrix, h = Ag qd.
struct KinOut {
    // The velocity columns of J and Ag: nullptr, the kernel's nv; else the user's, o + nu
    // (o = 6 for a floating base's twist, first) with qd_kernel = P v, P (n, nu).
    const double* P = nullptr;
    int nu = 0;
    double* T = nullptr;
    double* Q = nullptr;
    double* J = nullptr;
    double* V = nullptr;
    double* A = nullptr;
    double* com = nullptr;
    double* vcom = nullptr;
    double* h = nullptr;
    double* Ag = nullptr;
};

// rows: q (N, n); qd, qdd (N, n) or nullptr (zeros); a floating base's pose, twist,
// dtwist (dtwist nullptr: zero); its g, vdot0, ftip, fext are not read (no gravity).
void kinematics(const Rows& rows, const KinFrames& frames, const KinBodies& bodies,
                const KinOut& out, int threads, Workspaces& ws);

}  // namespace rnea
