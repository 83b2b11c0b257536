// mms/terrain.hpp — umbrella header of the terrain area: elevation grids, exact segment queries,
// the embedded synthetic valley, DEM readers/writers (.hgt, .asc), WGS84 geodesy, geographic
// grids and their conversion to the local frame, and load_terrain.
#pragma once

#include "mms/terrain/dem_file.hpp"
#include "mms/terrain/conservative_grid.hpp"
#include "mms/terrain/elevation_grid.hpp"
#include "mms/terrain/esri_ascii.hpp"
#include "mms/terrain/geo_grid.hpp"
#include "mms/terrain/geodesy.hpp"
#include "mms/terrain/grid_resample.hpp"
#include "mms/terrain/planning_terrain.hpp"
#include "mms/terrain/segment_query.hpp"
#include "mms/terrain/source_surface.hpp"
#include "mms/terrain/srtm_hgt.hpp"
#include "mms/terrain/synthetic_valley.hpp"
#include "mms/terrain/void_fill.hpp"
