// The joint-torque regressor over trajectory rows (rnea.kernel.regressor): Y with
// tau = Y pi, from the kernel's dump of the forward pass. Shapes as in rnea.kernel.regressor.
#pragma once

#include <cstdint>

namespace rnea {

// Y (N, off + n, P) receives, in columns 10 k .. 10 k + 9 of each slot k (the links, after
// the floating base's slot 0 when fb = 1), the regressor of the rigid bodies; the other
// entries are left as they are (zero from the caller; the joint terms go after 10 slots).
//   T  (slots, 12, N)  T_{k,parent(k)} as [R | p] row-major (the kernel's dump)
//   V, Vd (slots, 6, N) twists and accelerations (w, v) in {k}
//   A  (n, 6)          joint screws in {i}
//   parent (slots,)    parent slot, -1 at a root (the base on a floating model)
// off = 6 fb: the base's rows, its whole wrench in {b}, come first.
void regressor_rows(const double* T, const double* V, const double* Vd, const double* A,
                    const int32_t* parent, int slots, int fb, int64_t N, int64_t P, double* Y,
                    int threads);

}  // namespace rnea
