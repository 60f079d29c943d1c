// Analytic derivatives of inverse dynamics: d tau / d q, d tau / d qd and
// d tau / d qdd = M + diag(armature), by forward-mode propagation of directional
// derivatives through the recursion of kernel.hpp, LANES rows side by side.
//
// Direction j (joint j, or a base coordinate): the forward pass changes only the subtree
// of j (every link for a base coordinate), the backward pass that subtree and the path
// from j to the root. Friction and armature are added on the diagonals.
#pragma once

#include "drivers.hpp"

namespace rnea {

// dq, dqd, dqdd (N, nv, nv), row-major: [r][i][j] = d tau_i / d x_j of row r, i the output
// (with a floating base, 0..5 the base's residual wrench (m, f)) and j the coordinate
// (0..5 the base: a body-frame twist xi = (w, v) right-multiplying its pose for dq, the
// components of its body twist for dqd, of its derivative for dqdd).
void id_derivatives(const Rows& rows, const JointTerms& jt, double* dq, double* dqd,
                    double* dqdd, int threads, Workspaces& ws);

}  // namespace rnea
