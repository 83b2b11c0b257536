// mms/terrain.hpp — umbrella header of the terrain area: elevation grids, exact segment queries,
// the embedded synthetic valley, DEM readers/writers (.hgt, .asc) and WGS84 geodesy.
#pragma once

#include "mms/terrain/elevation_grid.hpp"
#include "mms/terrain/segment_query.hpp"
#include "mms/terrain/synthetic_valley.hpp"
