// mms/control.hpp — the Flight Management System's controller unit (paper section 4, eq. 10-20):
// the command profile (eq. 12-17), composable cost terms (eq. 10-11) and the NMPC over any
// Dynamics and any Optimizer.
#pragma once

#include "mms/control/command_profile.hpp"
#include "mms/control/cost_terms.hpp"
#include "mms/control/feature_term.hpp"
#include "mms/control/flight_sample.hpp"
#include "mms/control/nmpc.hpp"
#include "mms/control/presets.hpp"
#include "mms/control/reference_window.hpp"
