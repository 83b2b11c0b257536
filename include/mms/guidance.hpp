// mms/guidance.hpp — the guidance unit (paper section 2 and 5): the receding reference window
// taken from the planned path (the one local -> NED conversion of the reference).
#pragma once

#include "mms/guidance/avoidance_modes.hpp"
#include "mms/guidance/reference.hpp"
