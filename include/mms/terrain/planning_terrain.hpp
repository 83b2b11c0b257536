// mms/terrain/planning_terrain.hpp — a DEM file loaded for planning: the grid the planner searches
// on (conservative: on or above the source everywhere, see conservative_grid.hpp) together with
// the source surface itself, against which a path's clearance is measured at the source's own
// resolution (paper section 5: the path must clear the real DEM).
#pragma once

#include <algorithm>
#include <filesystem>
#include <optional>
#include <sstream>
#include <string>
#include <utility>

#include "mms/core/error.hpp"
#include "mms/terrain/conservative_grid.hpp"
#include "mms/terrain/dem_file.hpp"
#include "mms/terrain/source_surface.hpp"

namespace mms::terrain {

struct PlanningTerrain {
    ElevationGrid grid;                   ///< what the planner searches on (>= source everywhere)
    SourceSurface source;                 ///< the DEM as read, for verification
    std::optional<LocalTangentPlane> geo; ///< set for .hgt: the map frame's origin
    std::string description;              ///< what was loaded and how
    VoidReport voids;
};

/// Loads `file` like load_terrain (same options: crop_latlon / origin for .hgt, crop_metric,
/// spacing_m of the planning grid, 0 = native) but builds the planning grid with
/// conservative_local_grid / conservative_resample. Throws mms::Error naming the file.
inline PlanningTerrain load_planning_terrain(const std::filesystem::path& file,
                                             const TerrainLoadOptions& options = {})
{
    detail::DemSource s = detail::read_dem_source(file, options);
    auto named = [&](auto&& op) { return detail::with_file_name(file, op); };
    std::ostringstream d;
    d.precision(10);
    d << s.description;
    PlanningTerrain out;
    out.geo = s.geo;
    out.voids = std::move(s.voids);
    if (s.geographic) {
        double spacing = options.spacing_m;
        if (spacing == 0.0) {
            double sn = 0.0, se = 0.0;
            native_spacing_m(*s.geographic, sn, se);
            spacing = std::min(sn, se);
        }
        out.grid = named([&] { return conservative_local_grid(*s.geographic, *out.geo, spacing); });
        d << ", conservative " << spacing << " m planning grid";
        if (options.crop_metric) out.grid = named([&] { return crop(out.grid, *options.crop_metric); });
        out.source = SourceSurface(std::move(*s.geographic), *out.geo);
    } else {
        ElevationGrid& g = *s.metric;
        if (options.spacing_m > 0.0 && options.spacing_m != g.geometry().spacing_east_m) {
            out.grid = named([&] { return conservative_resample(g, options.spacing_m); });
            d << ", conservative " << options.spacing_m << " m planning grid";
        } else {
            out.grid = g;
        }
        out.source = SourceSurface(std::move(g));
    }
    out.description = d.str() + detail::describe_metric_crop(options);
    return out;
}

} // namespace mms::terrain
