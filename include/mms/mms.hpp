// mms/mms.hpp — umbrella header: every unit of mms. Include a unit's own header
// (mms/terrain.hpp, mms/planning.hpp, ...) or single headers to compile less.
#pragma once

#include "mms/core.hpp"
#include "mms/terrain/elevation_grid.hpp"
