// mms/terrain/planning_terrain.hpp — a DEM file loaded for planning: the grid the planner searches
// on (conservative: on or above the source everywhere, see conservative_grid.hpp) together with
// the source surface itself, against which a path's clearance is measured at the source's own
// resolution (paper section 5: the path must clear the real DEM).
#pragma once

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <optional>
#include <sstream>
#include <string>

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
    std::string ext = file.extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(),
                   [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    MMS_CHECK(options.spacing_m == 0.0 || (options.spacing_m > 0.0 && std::isfinite(options.spacing_m)),
              file.string(), ": spacing_m must be 0 (native) or positive, got ", options.spacing_m);
    auto named = [&](auto&& op) {
        try {
            return op();
        } catch (const Error& e) {
            fail(file.string(), ": ", e.what());
        }
    };
    std::ostringstream d;
    d.precision(10);
    PlanningTerrain out;
    if (ext == ".hgt") {
        HgtReadOptions ro;
        ro.voids = options.voids;
        HgtTile tile = read_hgt(file, ro);
        d << file.string() << " (SRTM " << tile.grid.rows() << "x" << tile.grid.cols() << ")";
        GeoGrid g = std::move(tile.grid);
        if (options.crop_latlon) {
            const LatLonWindow& w = *options.crop_latlon;
            g = named([&] { return crop(g, w); });
            d << ", crop lat [" << w.lat_min_deg << ", " << w.lat_max_deg << "] lon ["
              << w.lon_min_deg << ", " << w.lon_max_deg << "]";
        }
        const Geodetic origin = options.origin.value_or(
            Geodetic{0.5 * (g.lat_min() + g.lat_max()), 0.5 * (g.lon_min() + g.lon_max()), 0.0});
        named([&] { return out.geo.emplace(origin); });
        double spacing = options.spacing_m;
        if (spacing == 0.0) {
            double sn = 0.0, se = 0.0;
            native_spacing_m(g, sn, se);
            spacing = std::min(sn, se);
        }
        out.grid = named([&] { return conservative_local_grid(g, *out.geo, spacing); });
        d << ", origin (" << origin.lat_deg << ", " << origin.lon_deg << ") deg, conservative "
          << spacing << " m planning grid";
        out.voids = std::move(tile.voids);
        out.source = SourceSurface(std::move(g), *out.geo);
    } else if (ext == ".asc") {
        MMS_CHECK(!options.crop_latlon && !options.origin, file.string(),
                  ": an .asc grid is metric and has no geographic reference; use crop_metric, "
                  "not crop_latlon / origin");
        EsriAsciiReadOptions ro;
        ro.voids = options.voids;
        EsriAsciiGrid a = read_esri_ascii(file, ro);
        d << file.string() << " (ESRI ASCII " << a.grid.cols() << "x" << a.grid.rows()
          << ", cellsize " << a.grid.geometry().spacing_east_m << " m)";
        ElevationGrid g = std::move(a.grid);
        out.voids = std::move(a.voids);
        if (options.crop_metric) g = named([&] { return crop(g, *options.crop_metric); });
        if (options.spacing_m > 0.0 && options.spacing_m != g.geometry().spacing_east_m) {
            out.grid = named([&] { return conservative_resample(g, options.spacing_m); });
            d << ", conservative " << options.spacing_m << " m planning grid";
        } else {
            out.grid = g;
        }
        out.source = SourceSurface(std::move(g));
    } else {
        fail(file.string(), ": unsupported terrain file extension '", ext,
             "' (expected .hgt or .asc)");
    }
    if (options.crop_metric) {
        const MetricWindow& w = *options.crop_metric;
        if (ext == ".hgt") out.grid = named([&] { return crop(out.grid, w); });
        d << ", metric crop [" << w.north_min_m << ", " << w.north_max_m << "] x ["
          << w.east_min_m << ", " << w.east_max_m << "] m";
    }
    out.description = d.str();
    return out;
}

} // namespace mms::terrain
