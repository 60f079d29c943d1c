// newton_euler_lanes of lanes.hpp for one instruction set, RNEA_ISA (the build compiles
// this file once per set of RNEA_FOR_ISAS). Each joint kind's forward and backward steps
// are functions of their own (Steps): one function holding all of them took GCC minutes.
#include "lanes.hpp"

namespace rnea {

#define RNEA_LANES_DEF(SET, ATTR)                                                            \
    namespace isa_##SET {                                                                    \
    namespace {                                                                              \
    template <int K, int ROT>                                                                \
    ATTR RNEA_NOINLINE bool fused(double k, const double* Cj, const double* q,               \
                                  const double* Vp, const double* Vdp, const double* a,      \
                                  const double* qd, const double* qdd, double* Ti,           \
                                  double* Vo, double* Vdo, int nl) {                         \
        return fused_forward_lanes<K, ROT>(k, Cj, q, Vp, Vdp, a, qd, qdd, Ti, Vo, Vdo, nl);  \
    }                                                                                        \
    template <int K>                                                                         \
    ATTR RNEA_NOINLINE void forward(const double* Ti, const double* Vp, const double* Vdp,   \
                                    const double* a, const double* qd, const double* qdd,    \
                                    double* Vo, double* Vdo, int nl) {                       \
        forward_lanes<K>(Ti, Vp, Vdp, a, qd, qdd, Vo, Vdo, nl);                              \
    }                                                                                        \
    template <class Inertia, int K, bool KEEP>                                               \
    ATTR RNEA_NOINLINE void backward(const Inertia& G, const double* a, int push,            \
                                     Workspace& W, int i, int p, double* tau, int nl) {      \
        backward_link<Inertia, K, KEEP>(G, a, push, W, i, p, tau, nl);                       \
    }                                                                                        \
    struct Steps {                                                                           \
        template <int K, int ROT>                                                            \
        RNEA_INLINE_MEMBER static bool fused(double k, const double* Cj, const double* q,    \
                                             const double* Vp, const double* Vdp,            \
                                             const double* a, const double* qd,              \
                                             const double* qdd, double* Ti, double* Vo,      \
                                             double* Vdo, int nl) {                          \
            return isa_##SET::fused<K, ROT>(k, Cj, q, Vp, Vdp, a, qd, qdd, Ti, Vo, Vdo, nl); \
        }                                                                                    \
        template <int K>                                                                     \
        RNEA_INLINE_MEMBER static void forward(const double* Ti, const double* Vp,           \
                                               const double* Vdp, const double* a,           \
                                               const double* qd, const double* qdd,          \
                                               double* Vo, double* Vdo, int nl) {            \
            isa_##SET::forward<K>(Ti, Vp, Vdp, a, qd, qdd, Vo, Vdo, nl);                     \
        }                                                                                    \
        template <class Inertia, int K, bool KEEP>                                           \
        RNEA_INLINE_MEMBER static void backward(const Inertia& G, const double* a, int push, \
                                                Workspace& W, int i, int p, double* tau,     \
                                                int nl) {                                    \
            isa_##SET::backward<Inertia, K, KEEP>(G, a, push, W, i, p, tau, nl);             \
        }                                                                                    \
    };                                                                                       \
    }                                                                                        \
    }                                                                                        \
    ATTR void newton_euler_lanes_##SET(const Chain& m, Workspace& W, int nl, bool loads,     \
                                       const uint8_t* flags, bool poses) {                   \
        newton_euler_lanes<isa_##SET::Steps>(m, W, nl, loads, flags, poses);                 \
    }
RNEA_FOR_THIS_ISA(RNEA_LANES_DEF)
#undef RNEA_LANES_DEF

}  // namespace rnea
