// mms/terrain/dem_file.hpp — one call from a DEM file to an ElevationGrid in the local frame:
// load_terrain dispatches on the extension (.hgt: geographic SRTM tile, cropped to a lat/lon
// window and resampled into the map frame about a WGS84 origin; .asc: metric grid), so examples
// and users get the terrain of the paper's section 5 from their own data.
//
// Not for planning: the grid samples the source at its nodes and misses the peaks between them
// (21.6 m on the Aosta tile at 90 m); plan on load_planning_terrain (planning_terrain.hpp).
#pragma once

#include <algorithm>
#include <cctype>
#include <cmath>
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

namespace detail {

/// Runs `op`; an mms::Error it throws comes back with the file name in front.
template <class Op>
auto with_file_name(const std::filesystem::path& file, Op&& op)
{
    try {
        return op();
    } catch (const Error& e) {
        fail(file.string(), ": ", e.what());
    }
}

/// A DEM file as read, before any resampling: the step load_terrain and load_planning_terrain
/// share (they differ only in how they build the grid). A .hgt tile is geographic, cropped to
/// crop_latlon, with the local frame's origin; an .asc grid is metric, already cropped to
/// crop_metric.
struct DemSource {
    std::optional<GeoGrid> geographic;    ///< .hgt
    std::optional<ElevationGrid> metric;  ///< .asc
    std::optional<LocalTangentPlane> geo; ///< .hgt: the map frame's origin
    VoidReport voids;
    std::string description; ///< file, size, lat/lon crop, origin
};

inline DemSource read_dem_source(const std::filesystem::path& file, const TerrainLoadOptions& options)
{
    std::string ext = file.extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(),
                   [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    MMS_CHECK(options.spacing_m == 0.0 || (options.spacing_m > 0.0 && std::isfinite(options.spacing_m)),
              file.string(), ": TerrainLoadOptions::spacing_m must be 0 (native) or positive, got ",
              options.spacing_m);
    std::ostringstream d;
    d.precision(10);
    DemSource s;
    if (ext == ".hgt") {
        HgtReadOptions ro;
        ro.voids = options.voids;
        HgtTile tile = read_hgt(file, ro);
        d << file.string() << " (SRTM " << tile.grid.rows() << "x" << tile.grid.cols() << ")";
        GeoGrid g = std::move(tile.grid);
        if (options.crop_latlon) {
            const LatLonWindow& w = *options.crop_latlon;
            g = with_file_name(file, [&] { return crop(g, w); });
            d << ", crop lat [" << w.lat_min_deg << ", " << w.lat_max_deg << "] lon [" << w.lon_min_deg
              << ", " << w.lon_max_deg << "]";
        }
        const Geodetic origin = options.origin.value_or(
            Geodetic{0.5 * (g.lat_min() + g.lat_max()), 0.5 * (g.lon_min() + g.lon_max()), 0.0});
        with_file_name(file, [&] { return s.geo.emplace(origin); });
        d << ", origin (" << origin.lat_deg << ", " << origin.lon_deg << ") deg";
        s.voids = std::move(tile.voids);
        s.geographic.emplace(std::move(g));
    } else if (ext == ".asc") {
        MMS_CHECK(!options.crop_latlon && !options.origin, file.string(),
                  ": an .asc grid is metric and has no geographic reference; use crop_metric, "
                  "not crop_latlon / origin");
        EsriAsciiReadOptions ro;
        ro.voids = options.voids;
        EsriAsciiGrid a = read_esri_ascii(file, ro);
        d << file.string() << " (ESRI ASCII " << a.grid.cols() << "x" << a.grid.rows() << ", cellsize "
          << a.grid.geometry().spacing_east_m << " m)";
        s.voids = std::move(a.voids);
        if (options.crop_metric) a.grid = with_file_name(file, [&] { return crop(a.grid, *options.crop_metric); });
        s.metric.emplace(std::move(a.grid));
    } else {
        fail(file.string(), ": unsupported terrain file extension '", ext, "' (expected .hgt or .asc)");
    }
    s.description = d.str();
    return s;
}

/// The description's last part: the metric crop, when there is one.
inline std::string describe_metric_crop(const TerrainLoadOptions& options)
{
    if (!options.crop_metric) return {};
    const MetricWindow& w = *options.crop_metric;
    std::ostringstream d;
    d.precision(10);
    d << ", metric crop [" << w.north_min_m << ", " << w.north_max_m << "] x [" << w.east_min_m << ", "
      << w.east_max_m << "] m";
    return d.str();
}

} // namespace detail

/// Loads `file` (.hgt or .asc, case-insensitive). Throws mms::Error naming the file on any problem.
inline LoadedTerrain load_terrain(const std::filesystem::path& file,
                                  const TerrainLoadOptions& options = {})
{
    detail::DemSource s = detail::read_dem_source(file, options);
    auto named = [&](auto&& op) { return detail::with_file_name(file, op); };
    std::ostringstream d;
    d.precision(10);
    d << s.description;
    LoadedTerrain out;
    out.geo = s.geo;
    out.voids = std::move(s.voids);
    if (s.geographic) {
        out.grid = named([&] { return to_local_grid(*s.geographic, *out.geo, LocalGridOptions{options.spacing_m}); });
        d << ", spacing " << out.grid.geometry().spacing_north_m << " m";
        if (options.crop_metric) out.grid = named([&] { return crop(out.grid, *options.crop_metric); });
    } else {
        out.grid = std::move(*s.metric);
        if (options.spacing_m > 0.0 && options.spacing_m != out.grid.geometry().spacing_east_m) {
            out.grid = named([&] { return resample(out.grid, options.spacing_m); });
            d << ", resampled to " << options.spacing_m << " m";
        }
    }
    out.source = d.str() + detail::describe_metric_crop(options);
    return out;
}

} // namespace mms::terrain
