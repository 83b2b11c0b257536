// mms/dynamics/fixed_wing_lanes.hpp — FixedWing's batch kernels (derivative_batch, rk4_step_batch,
// air_data_batch on lanes: detail/fixed_wing_lanes.inl) compiled once per instruction set
// (detail/lanes_foreach_isa.hpp), beside the scalar model of fixed_wing_model.hpp they follow.
// The library's propulsion policies' and the atmosphere's lane forms come in with their headers.
#pragma once

#include "mms/dynamics/fixed_wing_model.hpp"

#define MMS_LANES_PASS "mms/dynamics/detail/fixed_wing_lanes.inl"
#include "mms/dynamics/detail/lanes_foreach_isa.hpp"
