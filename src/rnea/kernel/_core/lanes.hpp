// The recursion on a block of lanes (kernel.hpp's newton_euler_lanes) as one out-of-line
// function per instruction set (lanes.cpp), which every driver of that set calls: inlined
// into each driver instead, its joint kinds' instances made the build take minutes. A call
// per block of LANES rows costs nothing beside the block's work.
#pragma once

#include <cstdint>

#include "kernel.hpp"
#include "parallel.hpp"

namespace rnea {

// newton_euler_lanes(m, W, nl, loads, flags, poses) of one instruction set.
using NeLanes = void (*)(const Chain& m, Workspace& W, int nl, bool loads, const uint8_t* flags,
                         bool poses);

#define RNEA_LANES_DECL(SET, ATTR)                                                         \
    ATTR void newton_euler_lanes_##SET(const Chain& m, Workspace& W, int nl, bool loads, \
                                       const uint8_t* flags, bool poses);
RNEA_FOR_ISAS(RNEA_LANES_DECL)
RNEA_ISA_3(RNEA_LANES_DECL)
RNEA_ISA_4(RNEA_LANES_DECL)
#undef RNEA_LANES_DECL

// The fused multiply-add build of the recursion of the set drivers run with
// (isa_index()), nullptr where this build or CPU has none (drivers.cpp).
NeLanes fma_lanes();

}  // namespace rnea
