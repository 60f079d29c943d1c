// Contact wrenches of a floating base's rows (rnea.kernel.contacts): per row, from the
// frame kinematics of the contact frames, the base and the joints that carry the contacts
// (kinematics.hpp, on blocks of rows that stay in cache), the contact points in {0}, which
// contacts touch (the points' speeds from the carriers' screws and qd, or from the frames'
// twists when there are none), the base residual in {0}'s axes, the closed-form
// minimum-norm wrenches of the rows whose active contacts are all free, and the joint
// torques with them (tau -= J^T x). The numpy code's formulas (the same numbers to
// rounding); the rows with a point or surface contact active are left to the per-row QP
// (contact_qp.py).
#pragma once

#include <cstdint>

#include "drivers.hpp"
#include "kinematics.hpp"

namespace rnea {

// The contacts of a call. frames (kinematics.hpp's, reference "aligned"): the k contacts'
// frames, then the base (slot 0, M the identity), then the a joints that carry contacts
// (M the identity), a = frames.k - k - 1. The rows' chain may be the robot's or the part
// of it that carries the contacts (its joints' constants, in the robot's order): joint
// tells the column of tau of each carrier.
struct ContactSpec {
    int k = 0;
    const int32_t* kind = nullptr;     // (k,) 0 free (6-D, no constraint), 1 point, 2 surface
    const double* point = nullptr;     // (k, 3) the contact point in its frame's axes (m)
    const double* weight = nullptr;    // (k,) w_c: the wrench costs w_c^2 |x_c|^2
    const double* screw = nullptr;     // (a, 6) each carrier's screw A_j in its link
    const int32_t* joint = nullptr;    // (a,) each carrier's column of tau, less 6
    const uint8_t* carries = nullptr;  // (k, a) 1 where carrier j carries contact c
    double height = 0.0, speed = 0.0;  // the activity test (m, m/s)
    double scale = 0.0;                // the robot's weight (N): the floor of ok's scale
    double rtol = 0.0;                 // ok: |residual| <= rtol * max(|r|, scale)
    // The rows' columns: nullptr, the chain's own (q, qd (N, n)); else q, qd (N, qwidth),
    // the chain's joint j their column qcol[j].
    const int32_t* qcol = nullptr;
    int64_t qwidth = 0;
};

// What a call does and gives, row-major over the N rows (nullptr: not asked):
//   tau (N, tau_cols): in, inverse dynamics' tau, the base residual r first (on {b} in
//     {b});
//     out with apply, minus J^T x on the solved rows;
//   active (N, k): in (find_active false) or out;
//   x (N, k, 6): the wrenches (m, f) in {0}'s axes about the points: out with solve
//     (zeros where not solved), else in;
//   pc (N, k, 3) the contact points in {0}; ok (N,) with apply; qp (N,) with solve: 1
//     where a point or surface contact is active (not solved, tau left as it is);
//   d (N, k, 3) the points from the base's origin, b (N, 6) the residual in {0}'s axes
//     about it, R (N, k, 9) the contact frames' rotations (for the QP).
struct ContactOut {
    bool find_active = false, solve = false, apply = false;
    double* tau = nullptr;
    int64_t tau_cols = 0;  // tau's columns (>= 6; with apply 6 + the robot's n)
    uint8_t* active = nullptr;
    double* x = nullptr;
    double* pc = nullptr;
    uint8_t* ok = nullptr;
    uint8_t* qp = nullptr;
    double* d = nullptr;
    double* b = nullptr;
    double* R = nullptr;
};

// rows: q, qd (for the activity test; else nullptr) as ContactSpec's qcol says, a
// floating base's pose, twist, dtwist; frames as ContactSpec says.
void contact_rows(const Rows& rows, const KinFrames& frames, const ContactSpec& spec,
                  const ContactOut& out, int threads, Workspaces& ws);

}  // namespace rnea
