// mms/mms.hpp — umbrella header: every unit of mms. Include a unit's own header
// (mms/terrain.hpp, mms/planning.hpp, ...) or single headers to compile less.
// The optional pieces are not here: mms/io/ (needs nlohmann-json, target mms::io) and
// mms/optim/adapters/ (need pagmo2 / NLopt).
#pragma once

#include "mms/control.hpp"
#include "mms/core.hpp"
#include "mms/dynamics.hpp"
#include "mms/guidance.hpp"
#include "mms/mission.hpp"
#include "mms/optim.hpp"
#include "mms/planning.hpp"
#include "mms/sensing.hpp"
#include "mms/terrain.hpp"
