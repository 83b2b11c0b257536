// mms/terrain/dem_file.hpp — one call from a DEM file to an ElevationGrid in the local frame:
// load_terrain dispatches on the extension (.hgt: geographic SRTM tile, cropped to a lat/lon
// window and resampled into the map frame about a WGS84 origin; .asc: metric grid), so examples
// and users get the terrain of the paper's section 5 from their own data.
#pragma once

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <optional>
#include <sstream>
#include <string>

#include "mms/core/error.hpp"
#include "mms/terrain/elevation_grid.hpp"
#include "mms/terrain/esri_ascii.hpp"
#include "mms/terrain/geo_grid.hpp"
#include "mms/terrain/geodesy.hpp"
#include "mms/terrain/grid_resample.hpp"
#include "mms/terrain/srtm_hgt.hpp"

namespace mms::terrain {

/// Options of load_terrain.
struct TerrainLoadOptions {
    /// .hgt only: keep this lat/lon window of the tile (sample-aligned, covering it).
    std::optional<LatLonWindow> crop_latlon;
    /// .hgt only: origin of the local frame; default the centre of crop_latlon, else of the tile.
    std::optional<Geodetic> origin;
    /// Then keep this window of the local frame (metres; for .asc, easting/northing of the file).
    std::optional<MetricWindow> crop_metric;
    /// Square spacing of the result; 0 = native (.hgt: its finest spacing; .asc: its cellsize).
    double spacing_m = 0.0;
    VoidPolicy voids = VoidPolicy::reject;
};

/// A loaded terrain: the grid, its link to WGS84 (for geographic sources), a description.
struct LoadedTerrain {
    ElevationGrid grid;
    std::optional<LocalTangentPlane> geo; ///< set for .hgt: the map frame's origin
    std::string source;                   ///< what was loaded and how (file, crop, origin, spacing)
    VoidReport voids;                     ///< voids met (and filled, under VoidPolicy::fill)
};

/// Loads `file` (.hgt or .asc, case-insensitive). Throws mms::Error naming the file on any problem.
inline LoadedTerrain load_terrain(const std::filesystem::path& file,
                                  const TerrainLoadOptions& options = {})
{
    std::string ext = file.extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(),
                   [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    MMS_CHECK(options.spacing_m == 0.0 || (options.spacing_m > 0.0 && std::isfinite(options.spacing_m)),
              file.string(), ": TerrainLoadOptions::spacing_m must be 0 (native) or positive, got ",
              options.spacing_m);
    std::ostringstream src;
    src.precision(10);
    LoadedTerrain out;
    // Errors of the grid operations get the file name in front.
    auto named = [&](auto&& op) {
        try {
            return op();
        } catch (const Error& e) {
            fail(file.string(), ": ", e.what());
        }
    };
    if (ext == ".hgt") {
        HgtReadOptions ro;
        ro.voids = options.voids;
        HgtTile tile = read_hgt(file, ro);
        src << file.string() << " (SRTM " << tile.grid.rows() << "x" << tile.grid.cols() << ")";
        GeoGrid g = std::move(tile.grid);
        if (options.crop_latlon) {
            const LatLonWindow& w = *options.crop_latlon;
            g = named([&] { return crop(g, w); });
            src << ", crop lat [" << w.lat_min_deg << ", " << w.lat_max_deg << "] lon ["
                << w.lon_min_deg << ", " << w.lon_max_deg << "]";
        }
        const Geodetic origin = options.origin.value_or(
            Geodetic{0.5 * (g.lat_min() + g.lat_max()), 0.5 * (g.lon_min() + g.lon_max()), 0.0});
        named([&] { return out.geo.emplace(origin); });
        out.grid = named([&] { return to_local_grid(g, *out.geo, LocalGridOptions{options.spacing_m}); });
        src << ", origin (" << origin.lat_deg << ", " << origin.lon_deg << ") deg, spacing "
            << out.grid.geometry().spacing_north_m << " m";
        out.voids = std::move(tile.voids);
        if (options.crop_metric) out.grid = named([&] { return crop(out.grid, *options.crop_metric); });
    } else if (ext == ".asc") {
        MMS_CHECK(!options.crop_latlon && !options.origin, file.string(),
                  ": an .asc grid is metric and has no geographic reference; use crop_metric, "
                  "not crop_latlon / origin");
        EsriAsciiReadOptions ro;
        ro.voids = options.voids;
        EsriAsciiGrid a = read_esri_ascii(file, ro);
        src << file.string() << " (ESRI ASCII " << a.grid.cols() << "x" << a.grid.rows() << ", cellsize "
            << a.grid.geometry().spacing_east_m << " m)";
        out.grid = std::move(a.grid);
        out.voids = std::move(a.voids);
        if (options.crop_metric) out.grid = named([&] { return crop(out.grid, *options.crop_metric); });
        if (options.spacing_m > 0.0 && options.spacing_m != out.grid.geometry().spacing_east_m) {
            out.grid = named([&] { return resample(out.grid, options.spacing_m); });
            src << ", resampled to " << options.spacing_m << " m";
        }
    } else {
        fail(file.string(), ": unsupported terrain file extension '", ext,
             "' (expected .hgt or .asc)");
    }
    if (options.crop_metric) {
        const MetricWindow& w = *options.crop_metric;
        src << ", metric crop [" << w.north_min_m << ", " << w.north_max_m << "] x ["
            << w.east_min_m << ", " << w.east_max_m << "] m";
    }
    out.source = src.str();
    return out;
}

} // namespace mms::terrain
