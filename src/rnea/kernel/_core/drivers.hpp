// The drivers over trajectory rows: the spans of the recursion (tau and dumps) and the
// quantities derived from it (kernel.py's mass_matrix_rows, forward_dynamics_rows,
// simulate_rows), each split over threads. Shapes as in kernel.py; arrays C-contiguous.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "kernel.hpp"

namespace rnea {

struct Rows {
    Chain m;
    int64_t N;
    const double* q;      // (N, n)
    const double* qd;     // (N, n)
    const double* qdd;    // (N, n) (tau for forward dynamics)
    const double* vdot0;  // (6,)
    const double* ftip;   // (nftip, 6), nftip 1 or N
    int64_t nftip;
    const double* fext;   // (nfext, n, 6), nfext 1 or N; nullptr (nfext 0): no loads
    int64_t nfext;
    // Row r's tip wrench (6,) and loads (n, 6) or nullptr.
    const double* ftip_row(int64_t r) const { return nftip > 1 ? ftip + r * 6 : ftip; }
    const double* fext_row(int64_t r) const {
        return fext == nullptr ? nullptr : nfext > 1 ? fext + r * 6 * m.n : fext;
    }
};

// Joint terms: armature, viscous, coulomb, coulomb velocity (n,).
struct JointTerms {
    const double* armature;
    const double* viscous;
    const double* coulomb;
    const double* vscale;
};

// tau (N, n); with dump, T (n, 12, N) and V, Vd, F (n, 6, N).
void newton_euler(const Rows& rows, double* tau, bool dump, double* T, double* V, double* Vd,
                  double* F, int threads);
// Mq (N, n, n) = M(q) + diag(armature).
void mass_matrix(const Rows& rows, const double* armature, double* Mq, int threads);
// qdd (N, n) from (q, qd, tau = rows.qdd, ftip, fext); ok[r] = 0 and qdd[r] = NaN where M is not
// positive definite.
void forward_dynamics(const Rows& rows, const JointTerms& jt, double* qdd, uint8_t* ok,
                      int threads);

struct SimResult {
    int status;
    int64_t row;
    double time;
};
// kernel.py's simulate_rows: rows.qdd is tau (K, n), rows.N = K; t (K,); q, qd, qdd (K, n)
// with q[0], qd[0] the initial state.
SimResult simulate(const Rows& rows, const JointTerms& jt, const double* t, double dt,
                   double* q, double* qd, double* qdd);

// The instruction set the drivers run with ("avx512f", "avx2" or "default": the build's
// baseline, the only one off x86-64 GCC/Clang).
const char* isa();
// The sets this CPU can run, and a switch to one of them (false if it can't): for tests,
// which check that every set gives the same bits. Not thread-safe against running calls.
std::vector<std::string> isas();
bool use_isa(const std::string& name);

}  // namespace rnea
