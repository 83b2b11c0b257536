// mms/testing.hpp — the contract kits a user runs on their own plug-ins (header-only, no test
// framework): check_vehicle_model, check_dynamics, check_optimizer, and the allocation counter.
// Not included by mms/mms.hpp: test-only code stays out of users' production builds. The
// allocation counter's installer, <mms/testing/count_allocations.hpp>, is included by hand in
// exactly one .cpp of a test program (it defines the program's malloc).
#pragma once

#include "mms/testing/allocation_counter.hpp"
#include "mms/testing/dynamics_contract.hpp"
#include "mms/testing/optimizer_contract.hpp"
#include "mms/testing/report.hpp"
#include "mms/testing/vehicle_model_contract.hpp"
