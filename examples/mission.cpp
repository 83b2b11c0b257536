// mission — the main job: the paper's Fig. 1 in one run. The Path Planner (Kinematic A*, section 2)
// plans the way out over a DEM (the embedded synthetic valley, or a .hgt / .asc / GeoTIFF given with --dem)
// within the aircraft's limits, the plan is exported for a ground station, and the result is
// written to --out DIR (default out/mission). A loaded DEM is searched on its conservative grid
// and every clearance figure (verifier, export, flight, contact) is measured on the source DEM
// (terrain::load_planning_terrain through mission::set_terrain); summary.json says so per figure.
// Outputs:
//   path.csv, path_dense.csv, terrain.csv, obstacles.csv, summary.json (status, figures, every
//   parameter, the seed), path.plan (QGroundControl), path.waypoints (QGC WPL 110), path.geojson.
// Options: flags (--help) or a JSON config (--config FILE, same keys as the flags; flags win).
// --controller l1tecs flies the plan with the L1/TECS autopilot instead of the NMPC (the same loop,
// start and wind estimate); it has no sense & avoid, so only with --no-obstacle (no default obstacle).
// Exit codes: 0 mission completed, 1 mission failed (e.g. no path), 2 bad input (one line on
// stderr, and no output left that looks like a result: files are written to a temporary folder
// inside --out and moved in place at the end).
#include <algorithm>
#include <cctype>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <unistd.h>

#include <CLI/CLI.hpp>

#include "common/example_main.hpp"
#include "common/mission_config.hpp"
#include "mms/control.hpp"
#include "mms/core/thread_pool.hpp"
#include "mms/dynamics.hpp"
#include "mms/io.hpp"
#include "mms/mission/trajectory_csv.hpp"
#include "mms/mission/mission_setup.hpp"
#include "mms/optim.hpp"
#include "mms/planning.hpp"
#include "mms/terrain.hpp"
#include "mms/terrain/planning_terrain.hpp"

namespace {

using namespace mms;
namespace fs = std::filesystem;
namespace pl = mms::planning;
using mission::FlightOutcome;
using mission::FlightSettings;
using mission::PlanOutcome;
using mission::PlanningSettings;
using mission::Scenario;

// Default leg on a .hgt tile (our choice, for the N45E007 tile): from above Aosta town east down
// the Dora Baltea towards Nus, ~10 km along the valley floor (~580 m -> ~530 m), 300-400 m above
// it: ~500 s of flight, like the embedded valley's default.
constexpr double aosta_start[3] = {45.7370, 7.3200, 950.0};
constexpr double aosta_goal[3] = {45.7400, 7.4500, 900.0};

/// "a,b,c,..." into exactly n finite numbers; `flag` names the option in the error.
std::vector<double> parse_numbers(const std::string& text, std::size_t n, const char* flag, const char* form)
{
    std::vector<double> v;
    std::size_t pos = 0;
    while (pos <= text.size()) {
        const std::size_t comma = std::min(text.find(',', pos), text.size());
        const std::string item = text.substr(pos, comma - pos);
        std::size_t used = 0;
        double d = 0.0;
        try {
            d = std::stod(item, &used);
        } catch (const std::logic_error&) {
            fail(flag, ": '", item, "' is not a number in '", text, "' (expected ", form, ")");
        }
        MMS_CHECK(used == item.size() && std::isfinite(d), flag, ": '", item, "' is not a finite number in '", text,
                  "' (expected ", form, ")");
        v.push_back(d);
        pos = comma + 1;
    }
    MMS_CHECK(v.size() == n, flag, " needs ", n, " comma-separated numbers (", form, "), got '", text, "'");
    return v;
}

/// A number for a message: 7 significant digits (not the 17 of the error stream).
std::string num(double v)
{
    char b[32];
    std::snprintf(b, sizeof b, "%.7g", v);
    return b;
}

/// A point given on the command line in the local frame: lat,lon,alt on a geographic tile.
Vec3 to_local(const std::vector<double>& v, const Scenario& s)
{
    return s.geo ? s.geo->to_local(v[0], v[1], v[2]) : Vec3(v[0], v[1], v[2]);
}

/// Throws unless p is inside the terrain and at least `clearance` above it: on the planning grid,
/// which is on or above the source, so the point clears the source too.
void require_above_terrain(const Scenario& s, const Vec3& p, double clearance, const char* what,
                           const std::string& given)
{
    MMS_CHECK(s.grid.contains(p.x(), p.y()), what, " ", given, " is outside the terrain (north [",
              num(s.grid.north_min()), ", ", num(s.grid.north_max()), "] m, east [", num(s.grid.east_min()), ", ",
              num(s.grid.east_max()), "] m of ", s.source, ")");
    const double ground = s.grid.elevation(p.x(), p.y());
    MMS_CHECK(p.z() > ground, what, " ", given, " is under the terrain (altitude ", num(p.z()), " m, ground ",
              num(ground), " m)");
    MMS_CHECK(p.z() - ground >= clearance, what, " ", given, " is ", num(p.z() - ground),
              " m above the terrain, less than the minimum clearance ", clearance, " m");
}

/// Geographic tile: checks start/goal lie inside it, loads a window around them in the map frame
/// for planning (the conservative grid and the source surface).
void load_geographic(Scenario& s, const io::MissionOptions& o, const PlanningSettings& ps, std::vector<double>& st,
                     std::vector<double>& gl)
{
    const char* form = "lat_deg,lon_deg,alt_m";
    st = o.start.empty() ? std::vector<double>(aosta_start, aosta_start + 3)
                         : parse_numbers(o.start, 3, "--start", form);
    gl = o.goal.empty() ? std::vector<double>(aosta_goal, aosta_goal + 3) : parse_numbers(o.goal, 3, "--goal", form);
    const terrain::LatLonWindow dem = terrain::probe_dem(o.dem).latlon;
    for (const auto* p : {&st, &gl}) {
        const char* what = p == &st ? "--start" : "--goal";
        const double lat = (*p)[0], lon = (*p)[1];
        MMS_CHECK(lat >= dem.lat_min_deg && lat <= dem.lat_max_deg && lon >= dem.lon_min_deg && lon <= dem.lon_max_deg,
                  what, " (lat ", num(lat), ", lon ", num(lon), ") is outside the DEM ",
                  fs::path(o.dem).filename().string(), " (lat [", num(dem.lat_min_deg), ", ", num(dem.lat_max_deg),
                  "], lon [", num(dem.lon_min_deg), ", ", num(dem.lon_max_deg), "])");
    }
    mission::set_terrain(s, mission::load_tile_terrain(o.dem, st[0], st[1], gl[0], gl[1], ps));
}

Scenario load_scenario(const io::MissionOptions& o, const PlanningSettings& ps)
{
    Scenario s;
    std::vector<double> st, gl;
    const char* metric = "x_m,y_m,z_m";
    if (o.dem.empty()) {
        auto v = terrain::make_synthetic_valley();
        mission::set_terrain(s, terrain::planning_terrain_from_grid(
                                    std::move(v.grid), "embedded synthetic valley (make_synthetic_valley defaults)"));
        st = o.start.empty() ? std::vector<double>{v.start.x(), v.start.y(), v.start.z()}
                             : parse_numbers(o.start, 3, "--start", metric);
        // Default goal: down the valley on its centreline ~10 km from the head (centreline point
        // 2), start_agl_m above the floor: ~500 s of flight, so the demo flies it in well under a
        // minute. The whole way out is --goal 5522,24110,706 (the valley's exit, ~1200 s).
        const Vec3 mid = v.centreline.size() > 2 ? v.centreline[2] : v.exit;
        const double mid_z = s.grid.elevation(mid.x(), mid.y()) + terrain::SyntheticValleyParams{}.start_agl_m;
        gl = o.goal.empty() ? std::vector<double>{mid.x(), mid.y(), mid_z} : parse_numbers(o.goal, 3, "--goal", metric);
        if (o.start.empty() && v.centreline.size() >= 2) {
            const Vec3 d = v.centreline[1] - v.centreline[0];
            s.start_heading = std::atan2(d.y(), d.x());
        }
    } else {
        MMS_CHECK(fs::exists(o.dem), "--dem ", o.dem, ": no such file");
        if (terrain::probe_dem(o.dem).geographic) {
            load_geographic(s, o, ps, st, gl);
        } else {
            MMS_CHECK(!o.start.empty() && !o.goal.empty(), "a metric DEM (", o.dem,
                      ") needs --start x,y,z and --goal x,y,z in metres");
            st = parse_numbers(o.start, 3, "--start", metric);
            gl = parse_numbers(o.goal, 3, "--goal", metric);
            // At its own cellsize: the grid is the source's samples.
            mission::set_terrain(s, terrain::load_planning_terrain(o.dem));
        }
    }
    s.start = to_local(st, s);
    s.goal = to_local(gl, s);
    if (!(o.dem.empty() && o.start.empty()))
        s.start_heading = std::atan2(s.goal.y() - s.start.y(), s.goal.x() - s.start.x());
    require_above_terrain(s, s.start, ps.clearance_m, "--start", o.start.empty() ? "(default)" : o.start);
    require_above_terrain(s, s.goal, ps.clearance_m, "--goal", o.goal.empty() ? "(default)" : o.goal);
    return s;
}

/// --obstacle a,b,alt,r and --intruder a,b,alt,r,vn,ve,vu[,cooperative]: local positions, checked.
void add_obstacles(Scenario& s, const io::MissionOptions& o)
{
    const char* pos = s.geo ? "lat_deg,lon_deg,alt_m" : "x_m,y_m,z_m";
    int id = 1;
    auto add = [&](const std::string& text, bool moving) {
        const char* flag = moving ? "--intruder" : "--obstacle";
        const std::string form = std::string(pos) + ",radius_m" + (moving ? ",vn_mps,ve_mps,vu_mps[,cooperative]" : "");
        const std::string coop_suffix = ",cooperative";
        const bool cooperative = moving && text.size() > coop_suffix.size() &&
                                 text.compare(text.size() - coop_suffix.size(), coop_suffix.size(), coop_suffix) == 0;
        const std::string numbers = cooperative ? text.substr(0, text.size() - coop_suffix.size()) : text;
        const auto v = parse_numbers(numbers, moving ? 7 : 4, flag, form.c_str());
        MMS_CHECK(v[3] > 0.0, flag, " ", text, ": the radius must be positive, got ", v[3], " m");
        MMS_CHECK(v[3] <= io::max_obstacle_radius_m, flag, " ", text, ": the radius must be at most ",
                  io::max_obstacle_radius_m, " m, got ", num(v[3]), " m");
        if (moving) {
            const double speed = Vec3(v[4], v[5], v[6]).norm();
            MMS_CHECK(speed <= io::max_intruder_speed_mps, flag, " ", text, ": the speed must be at most ",
                      io::max_intruder_speed_mps, " m/s, got ", num(speed), " m/s");
        }
        sensing::Obstacle r;
        r.id = id++;
        r.position_m = to_local(v, s);
        r.radius_m = v[3];
        if (moving) r.velocity_mps = Vec3(v[4], v[5], v[6]);
        r.cooperative = cooperative;
        MMS_CHECK(s.grid.contains(r.position_m.x(), r.position_m.y()), flag, " ", text, " is outside the terrain");
        s.obstacles.push_back(r);
    };
    for (const auto& t : o.obstacles) add(t, false);
    for (const auto& t : o.intruders) add(t, true);
}

/// --no-fly a,b,alt,r,announced_s: the volumes announced in flight, local positions, checked.
std::vector<mission::NoFlyVolume> no_fly_volumes(const Scenario& s, const io::MissionOptions& o)
{
    const std::string form = std::string(s.geo ? "lat_deg,lon_deg,alt_m" : "x_m,y_m,z_m") + ",radius_m,announced_s";
    std::vector<mission::NoFlyVolume> out;
    for (const auto& text : o.no_fly) {
        const auto v = parse_numbers(text, 5, "--no-fly", form.c_str());
        MMS_CHECK(v[3] > 0.0 && v[3] <= io::max_obstacle_radius_m, "--no-fly ", text, ": the radius must be in (0, ",
                  io::max_obstacle_radius_m, "] m, got ", num(v[3]), " m");
        MMS_CHECK(v[4] >= 0.0 && v[4] <= 1e6, "--no-fly ", text, ": the announcement time must be in [0, 1e6] s, got ",
                  num(v[4]), " s");
        mission::NoFlyVolume nf{{to_local(v, s), v[3]}, v[4]};
        MMS_CHECK(s.grid.contains(nf.sphere.centre.x(), nf.sphere.centre.y()), "--no-fly ", text,
                  " is outside the terrain");
        out.push_back(nf);
    }
    return out;
}

/// Re-planning in flight for summary.json: the announced volumes, every attempt, the paths.
io::Json replanning_json(const mission::ReplanSummary& r, const mission::ReplanSettings& s, const pl::Path& first)
{
    io::Json volumes = io::Json::array();
    for (const auto& v : r.no_fly)
        volumes.push_back({{"centre_m", io::to_json(v.volume.sphere.centre)},
                           {"radius_m", v.volume.sphere.radius_m},
                           {"announced_t_s", v.volume.announced_t_s},
                           {"announced", v.announced},
                           {"min_distance_m", io::number(v.min_distance_m)},
                           {"min_distance_t_s", io::number(v.min_distance_t_s)},
                           {"violated", v.violated()}});
    io::Json events = io::Json::array();
    for (const auto& e : r.events)
        events.push_back({{"t_s", e.t_s},
                          {"reason", e.reason},
                          {"switched", e.switched},
                          {"outcome", e.outcome},
                          {"start_m", io::to_json(e.start)},
                          {"remaining_before_m", e.remaining_before_m},
                          {"length_after_m", io::number(e.length_after_m)},
                          {"duration_after_s", io::number(e.duration_after_s)},
                          {"expansions", e.expansions},
                          {"cpu_s", e.cpu_s},
                          {"wall_s", e.wall_s},
                          {"verifier_feasible", e.feasible},
                          {"verifier_violations", e.violations},
                          {"min_clearance_m", io::number(e.min_clearance_m)},
                          {"clearance_surface", "source"},
                          {"no_fly_clearance_m", io::number(e.no_fly_clearance_m)},
                          {"time_limit_s", io::number(e.time_limit_s)}});
    return {{"enabled", r.enabled},
            {"max_replans", s.max_replans},
            {"max_attempts", s.max_attempts},
            {"attempts", r.attempts},
            {"count", r.replans},
            {"times_s",
             [&] {
                 io::Json t = io::Json::array();
                 for (const auto& e : r.events)
                     if (e.switched) t.push_back(e.t_s);
                 return t;
             }()},
            {"first_path_length_m", first.length()},
            {"final_path_length_m", r.paths.empty() ? first.length() : r.paths.back().length()},
            {"corridor", "judged against the path in force at each time"},
            {"no_fly", volumes},
            {"events", events}};
}

/// The mission's flight conditions from its options (the flight itself: mission::fly).
mission::FlightConditions flight_conditions(const io::MissionOptions& o)
{
    mission::FlightConditions c;
    c.controller = mission::controller_from_string(o.controller);
    c.optimizer = o.optimizer;
    c.seed = o.seed;
    c.wind_mps = o.wind_mps;
    c.wind_from_deg = o.wind_from_deg;
    c.turbulence = o.turbulence;
    c.wind_source = mission::wind_source_from_string(o.wind_source);
    c.duration_s = o.duration_s;
    c.threads = static_cast<std::size_t>(o.threads);
    c.progress = ::isatty(::fileno(stderr)) != 0; // a progress line only on a terminal
    return c;
}

/// The anytime KA* stages for summary.json.
io::Json stages_json(const PlanOutcome& r)
{
    io::Json stages = io::Json::array();
    for (const auto& st : r.stages)
        stages.push_back({{"stage", st.name},
                          {"status", std::string(pl::to_string(st.status))},
                          {"expansions", st.expansions},
                          {"time_s", st.time_s},
                          {"astar_cost", st.astar_cost},
                          {"length_m", st.length_m},
                          {"improved", st.improved}});
    return stages;
}

/// The obstacles as the exports write them.
std::vector<io::ObstacleRecord> obstacle_records(const Scenario& sc)
{
    std::vector<io::ObstacleRecord> v;
    for (const auto& b : sc.obstacles) v.push_back({b.id, b.position_m, b.radius_m, b.velocity_mps});
    return v;
}

const std::vector<std::string> output_names{"path.csv",       "path_dense.csv",     "terrain.csv", "obstacles.csv",
                                            "trajectory.csv", "events.csv",         "path.plan",   "path.waypoints",
                                            "path.geojson",   "path_replanned.csv", "summary.json"};

/// The wind the plan assumed (summary.json parameters.planner.wind and planning.wind).
io::Json plan_wind_json(const io::MissionOptions& o)
{
    const io::PlanWind w = io::plan_wind_of(o);
    return {{"flag", o.plan_wind},
            {"speed_mps", w.speed_mps},
            {"from_deg", w.from_deg},
            {"kind", w.speed_mps == 0.0 ? "still air" : "constant"}};
}

io::Json parameters_json(const io::MissionOptions& o, const PlanningSettings& ps, const Scenario& sc,
                         const pl::KinematicModelSettings& m)
{
    io::Json obstacles = io::Json::array();
    for (const auto& r : sc.obstacles)
        obstacles.push_back({{"id", r.id},
                             {"position_m", io::to_json(r.position_m)},
                             {"radius_m", r.radius_m},
                             {"velocity_mps", io::to_json(r.velocity_mps)},
                             {"cooperative", r.cooperative}});
    return {{"dem", o.dem.empty() ? io::Json(nullptr) : io::Json(o.dem)},
            {"start", o.start},
            {"goal", o.goal},
            {"start_m", io::to_json(sc.start)},
            {"goal_m", io::to_json(sc.goal)},
            {"start_heading_rad", sc.start_heading},
            {"controller", o.controller},
            {"optimizer", o.optimizer},
            {"seed", o.seed},
            {"no_obstacle", o.no_obstacle},
            {"obstacle", o.obstacles},
            {"intruder", o.intruders},
            {"obstacles", obstacles},
            {"wind_mps", o.wind_mps},
            {"wind_from_deg", o.wind_from_deg},
            {"turbulence", o.turbulence},
            {"wind_source", o.wind_source},
            {"range_source", o.range_source},
            {"present_course_only", o.present_course_only},
            {"no_terrain_back_to_path", o.no_terrain_back_to_path},
            {"duration_s", o.duration_s},
            {"solve_hz", o.solve_hz},
            {"threads", o.threads},
            {"protection", o.protection},
            {"well_clear_h_m", o.well_clear_h_m},
            {"well_clear_v_m", o.well_clear_v_m},
            {"no_fly", o.no_fly},
            {"max_replans", o.max_replans},
            {"planner",
             {{"algorithm", "anytime kinematic A* (greedy eq. 2-4, then A* cost at weights 3, 2, 1.5, 1.3, 1)"},
              {"speed_mps", m.speed_mps},
              {"turn_radius_m", m.turn_radius_m},
              {"max_climb_rad", m.max_climb_rad},
              {"max_descent_rad", m.max_descent_rad ? io::Json(*m.max_descent_rad) : io::Json(nullptr)},
              {"step_s", m.step_s},
              {"clearance_m", ps.clearance_m},
              {"goal_tolerance_m", ps.goal_tolerance_m},
              {"goal_altitude_tolerance_m", ps.goal_altitude_tolerance_m},
              {"terrain_heuristic", ps.terrain_heuristic},
              {"max_expansions", ps.max_expansions},
              {"ceiling_m", ps.ceiling_m ? io::Json(*ps.ceiling_m) : io::Json(nullptr)},
              {"thin_tolerance_m", ps.thin_tolerance_m},
              {"wind", plan_wind_json(o)}}}};
}

/// Each obstacle's encounter (true state, every step): closest approach, NMAC, loss of well clear.
io::Json encounters_json(const std::vector<mission::EncounterRecord>& es)
{
    io::Json a = io::Json::array();
    for (const auto& e : es)
        a.push_back({{"obstacle", e.obstacle_id},
                     {"min_range_m", io::number(e.min_range_m)},
                     {"min_range_t_s", e.min_range_t_s},
                     {"horizontal_at_min_m", e.horizontal_at_min_m},
                     {"vertical_at_min_m", e.vertical_at_min_m},
                     {"min_horizontal_in_nmac_band_m", io::number(e.min_horizontal_in_nmac_band_m)},
                     {"nmac", e.nmac},
                     {"lost_well_clear", e.lost_well_clear},
                     {"well_clear_loss_s", e.well_clear_loss_s}});
    return a;
}

/// What the verdict held the avoidance to (its protection's promise), in words.
std::string separation_promise_note(const mission::SenseAndAvoidSummary& sa)
{
    if (sa.protection == guidance::Protection::well_clear)
        return "well clear of every obstacle (no loss of well clear)";
    char b[96];
    std::snprintf(b, sizeof b, "every obstacle's surface at least %.0f m away (the safety radius)",
                  sa.promised_separation_m);
    return b;
}

/// Where the avoidance's relative states came from, in words: the oracle named as such.
std::string range_source_note(const mission::SenseAndAvoidSummary& sa)
{
    bool oracle = false, tracked = false, cooperative = false;
    for (const auto& r : sa.sensing) {
        oracle |= r.source == sensing::RangeSource::true_range;
        tracked |= r.source == sensing::RangeSource::tracked;
        cooperative |= r.source == sensing::RangeSource::cooperative;
    }
    std::string s;
    const auto add = [&](bool on, const char* text) {
        if (!on) return;
        if (!s.empty()) s += "; ";
        s += text;
    };
    add(oracle, "oracle: the simulator's true relative position and velocity (studies only, not a sensor)");
    add(tracked, "tracked: the camera's noisy bearings and angular sizes through the bearings-only tracker");
    add(cooperative, "cooperative: the obstacle's own ADS-B-like reports");
    return s;
}

/// Per obstacle: what its sensor gave and the range error of what the solves used.
io::Json sensing_json(const std::vector<mission::SensingRecord>& rs)
{
    io::Json a = io::Json::array();
    for (const auto& r : rs)
        a.push_back({{"obstacle", r.obstacle_id},
                     {"source", sensing::to_string(r.source)},
                     {"camera_frames", r.frames},
                     {"camera_detections", r.detections},
                     {"reports", r.reports},
                     {"solves_with_estimate", r.solves},
                     {"first_estimate_t_s", io::number(r.first_estimate_t_s)},
                     {"first_estimate_range_m", io::number(r.first_estimate_range_m)},
                     {"rms_range_error_m", io::number(r.rms_range_error_m())},
                     {"max_abs_range_error_m", r.max_abs_range_error_m}});
    return a;
}

/// The envelope figures behind the planner's limits.
io::Json limits_json(const PlanOutcome& r)
{
    const auto& c = r.limits.chosen;
    const auto& s = r.limits.settings;
    return {{"aircraft", r.limits.aircraft},
            {"altitude_band_m", {s.altitude_min_m, s.altitude_max_m}},
            {"speed_mps", r.model.speed_mps},
            {"steepest_climb_rad", io::number(c.climb_rad)},
            {"steepest_descent_rad", io::number(c.descent_rad)},
            {"min_turn_radius_m", io::number(c.turn_radius_m)},
            {"turn_bank_rad", io::number(c.turn_bank_rad)},
            {"margins", {{"climb", s.climb_margin}, {"descent", s.descent_margin}, {"turn", s.turn_margin}}},
            {"time_s", r.limits_time_s},
            {"description", r.limits.description()}};
}

/// The forecast wind the planner's model flew in (summary.json planning.wind): north and east
/// components (m/s, the velocity of the air) and its strongest value.
io::Json plan_wind_json_of(const PlanOutcome& r, const Scenario& sc)
{
    const pl::WindField& w = r.model.wind;
    const Vec3 at = w.at(sc.start);
    return {{"kind", w.calm()      ? "still air"
                     : w.uniform() ? "constant"
                                   : "field"},
            {"north_mps", at.x() + 0.0}, // + 0.0: a calm -0 reads 0
            {"east_mps", at.y() + 0.0},
            {"max_speed_mps", w.max_speed()},
            {"times", w.calm() ? "still-air times (the reference re-times them in the flight's wind)"
                               : "ground times in this wind"}};
}

/// Writes the plan, its exports and the planning figures into `j`.
/// Every clearance figure is measured on the source surface (the DEM as read, at its own
/// resolution), except verifier_planning_grid: the grid the planner searched, for comparison.
void write_plan(io::StagedOutputFolder& out, io::Json& j, const Scenario& sc, const PlanOutcome& r,
                const PlanningSettings& ps)
{
    const auto rep = mission::verify_plan(sc, r, ps);
    const auto rep_grid = mission::verify_plan(sc, r, ps, mission::VerifySurface::planning_grid);
    const auto thin = pl::thin_path(r.path, ps.thin_tolerance_m);
    double thin_clearance = std::numeric_limits<double>::infinity();
    for (std::size_t i = 1; i < thin.waypoints.size(); ++i)
        thin_clearance = std::min(
            thin_clearance, sc.surface.min_clearance_along(thin.waypoints[i - 1].position, thin.waypoints[i].position));
    j["planning"] = {{"status", std::string(pl::to_string(r.status))},
                     {"limits", limits_json(r)},
                     {"time_s", r.stats.time_s},
                     {"search", io::to_json(r.stats)},
                     {"stages", stages_json(r)},
                     {"length_m", r.path.length()},
                     {"duration_s", r.path.duration()},
                     {"straight_line_m", (sc.goal - sc.start).norm()},
                     {"waypoints", r.path.waypoints().size()},
                     {"dense_samples", r.path.dense().size()},
                     {"cost", r.cost},
                     {"wind", plan_wind_json_of(r, sc)},
                     {"verifier", io::to_json(rep)},
                     {"verifier_surface", "source"},
                     {"verifier_planning_grid", io::to_json(rep_grid)}};
    j["export"] = {{"waypoints", thin.waypoints.size()},      {"tolerance_m", ps.thin_tolerance_m},
                   {"max_deviation_m", thin.max_deviation_m}, {"min_clearance_m", io::number(thin_clearance)},
                   {"clearance_surface", "source"},           {"coordinates", io::export_coordinates_note(sc.geo)}};
    io::write_path_csv(out.file("path.csv"), r.path, sc.geo);
    io::write_path_csv(out.file("path_dense.csv"), r.path, sc.geo, true);
    io::QgcPlanSettings qs;
    qs.cruise_speed_mps = r.model.speed_mps;
    io::write_qgc_plan(out.file("path.plan"), thin.waypoints, sc.start, sc.geo, qs);
    io::write_wpl(out.file("path.waypoints"), thin.waypoints, sc.start, sc.geo);
    io::write_geojson(out.file("path.geojson"), thin.waypoints, obstacle_records(sc), sc.geo);
}

/// The flight's figures into j["flight"] / j["avoidance"]; returns mission::judge's status: "ok"
/// when the flight ended at the path's end inside the goal region, above the terrain, clear of
/// every obstacle and inside its corridor and clearance promise, else what went wrong.
std::string flight_json(io::Json& j, const FlightOutcome& f, const Scenario& sc, const pl::Path& path,
                        const PlanningSettings& ps)
{
    const auto& sum = f.log.summary;
    const mission::Verdict v = mission::judge(f, sc, ps);
    j["flight"] = mission::to_json(sum);
    // mission::fly measures the clearance (and the contact stop) on the source at every 40 Hz step.
    j["flight"]["clearance_surface"] = "source";
    j["flight"]["wall_s"] = f.wall_s;
    j["flight"]["real_time_factor"] = sum.flown_s / std::max(f.wall_s, 1e-9);
    j["flight"]["path_duration_s"] = path.duration();
    j["flight"]["goal_horizontal_error_m"] = io::number(v.goal_horizontal_error_m);
    j["flight"]["goal_altitude_error_m"] = io::number(v.goal_altitude_error_m);
    j["flight"]["goal_reached"] = v.goal_reached;
    j["flight"]["terrain_violation"] = !v.terrain_ok;
    j["flight"]["no_fly_violation"] = !v.no_fly_ok;
    j["flight"]["corridor_violation"] = !v.corridor_ok || !v.clearance_promise_ok;
    j["flight"]["clearance_promised_m"] = v.promised_clearance_m; // planned clearance minus the corridor's allowance
    j["flight"]["trim_throttle"] = f.trim_throttle;
    j["avoidance"] = {{"obstacles", sc.obstacles.size()},
                      {"min_separation_m", io::number(f.sa.min_separation_m)},
                      {"min_separation_obstacle", f.sa.min_separation_obstacle},
                      {"min_separation_t_s", f.sa.min_separation_t_s},
                      {"first_detection_t_s", io::number(f.sa.first_detection_t_s)},
                      {"avoid_start_t_s", io::number(f.sa.avoid_start_t_s)},
                      {"rejoin_start_t_s", io::number(f.sa.rejoin_start_t_s)},
                      {"tracking_again_t_s", io::number(f.sa.tracking_again_t_s)},
                      {"collided", f.sa.collided},
                      {"obstacle_violation", !v.obstacles_ok},
                      {"separation_violation", !v.separation_ok},
                      {"promised_separation", separation_promise_note(f.sa)},
                      {"encounters", encounters_json(f.sa.encounters)},
                      {"range_source", range_source_note(f.sa)},
                      {"sensing", sensing_json(f.sa.sensing)}};
    return v.status;
}

int run(io::MissionOptions o, const std::string& config, const CLI::App& app)
{
    const auto t0 = std::chrono::steady_clock::now();
    // The config keys are the flags by construction: every key must name a flag of this program.
    for (const auto& k : io::mission_config_keys())
        MMS_CHECK(app.get_option_no_throw(std::string("--") + k.key) != nullptr, "internal: config key '", k.key,
                  "' has no flag");
    if (!config.empty())
        io::apply_mission_config_file(
            config, o, [&](std::string_view key) { return app.count(std::string("--") + std::string(key)) > 0; });
    // "--start=" (or "start": "") would otherwise read as "not given" and fly the default.
    for (const auto& [flag, value] :
         {std::pair{"--dem", &o.dem}, std::pair{"--start", &o.start}, std::pair{"--goal", &o.goal}})
        MMS_CHECK(app.count(flag) == 0 || !value->empty(), flag,
                  " was given an empty value (omit the flag for the default)");
    io::validate_mission_options(o);
    PlanningSettings ps;
    if (!o.dem.empty() && o.start.empty() && o.goal.empty()) ps.ceiling_m = 1300.0; // default Aosta leg
    const io::PlanWind plan_wind = io::plan_wind_of(o);
    ps.wind = mission::forecast_wind(plan_wind.speed_mps, plan_wind.from_deg);
    Scenario sc = load_scenario(o, ps);
    add_obstacles(sc, o);
    const std::vector<mission::NoFlyVolume> no_fly = no_fly_volumes(sc, o);

    // Input is valid: from here on a failure is the mission's (exit 1), not the user's.
    io::StagedOutputFolder out(o.out);
    const PlanOutcome r = plan(sc, ps);
    const bool planned = r.status == pl::PlanStatus::found;
    FlightSettings fs;
    fs.solve_hz = o.solve_hz;
    fs.sense_and_avoid.modes.protection =
        o.protection == "well-clear" ? guidance::Protection::well_clear : guidance::Protection::safety_radius;
    fs.sense_and_avoid.modes.well_clear = {o.well_clear_h_m, o.well_clear_v_m};
    fs.sense_and_avoid.encounter.well_clear = fs.sense_and_avoid.modes.well_clear;
    fs.sense_and_avoid.range.source = mission::range_source_from_string(o.range_source);
    fs.sense_and_avoid.judge_along_plan = !o.present_course_only;
    fs.sense_and_avoid.terrain_back_to_path = !o.no_terrain_back_to_path;
    fs.replan.no_fly = no_fly;
    fs.replan.max_replans = static_cast<int>(o.max_replans);
    fs.replan.max_attempts = 2 * fs.replan.max_replans;
    if (planned) fs.replan_model = r.model;
    if (planned && sc.obstacles.empty() && !o.no_obstacle)
        sc.obstacles.push_back(mission::default_obstacle(r.path, fs));
    io::Json j;
    j["program"] = "mission";
    j["controller"] = o.controller;
    j["terrain"] = {{"source", sc.source},
                    {"planning_grid", sc.grid_note},
                    {"source_surface", sc.surface_note},
                    {"surfaces",
                     "clearance figures (planning.verifier, export, flight, trajectory.csv clearance_m) are on the "
                     "source surface; planning.verifier_planning_grid, terrain.csv, the NMPC's terrain term and "
                     "the camera's occlusion use the planning grid"},
                    {"georeferenced", sc.geo.has_value()},
                    {"rows", sc.grid.rows()},
                    {"cols", sc.grid.cols()},
                    {"spacing_north_m", sc.grid.geometry().spacing_north_m},
                    {"spacing_east_m", sc.grid.geometry().spacing_east_m}};
    if (sc.geo) j["terrain"]["origin_deg"] = {sc.geo->origin().lat_deg, sc.geo->origin().lon_deg};
    io::write_terrain_csv(out.file("terrain.csv"), sc.grid);
    std::string status = "planning failed";
    if (planned) {
        write_plan(out, j, sc, r, ps);
        const FlightOutcome f = mission::fly(sc, r.path, flight_conditions(o), fs, ps);
        status = flight_json(j, f, sc, r.path, ps);
        mission::write_trajectory_csv(out.file("trajectory.csv"), f.log);
        mission::write_events_csv(out.file("events.csv"), f.log.events);
        j["replanning"] = replanning_json(f.replan, fs.replan, r.path);
        if (!f.replan.paths.empty())
            io::write_path_csv(out.file("path_replanned.csv"), f.replan.paths.back(), sc.geo, true);
        std::printf("mission: %s: planned %.0f m in %.2f s (%zu export waypoints); flew %.0f s in %.1f s "
                    "(%.1fx real time), RMS tracking %.1f m, min clearance %.0f m, %s\n",
                    status.c_str(), r.path.length(), r.stats.time_s, static_cast<std::size_t>(j["export"]["waypoints"]),
                    f.log.summary.flown_s, f.wall_s, f.log.summary.flown_s / std::max(f.wall_s, 1e-9),
                    f.log.summary.rms_3d_m, f.log.summary.min_clearance_m,
                    examples::obstacle_passed(f.sa.min_separation_m).c_str());
        for (const auto& e : f.replan.events)
            std::printf("mission: re-plan at %.1f s: %s (%.0f m left of the path in force -> %.0f m, %.0f ms CPU)\n",
                        e.t_s, e.switched ? "switched" : e.outcome.c_str(), e.remaining_before_m, e.length_after_m,
                        1e3 * e.cpu_s);
    } else {
        j["planning"] = {{"status", std::string(pl::to_string(r.status))},
                         {"limits", limits_json(r)},
                         {"search", io::to_json(r.stats)}};
        std::printf("mission: planning failed (%s) after %zu expansions\n",
                    std::string(pl::to_string(r.status)).c_str(), r.stats.expansions);
    }
    io::write_obstacles_csv(out.file("obstacles.csv"), obstacle_records(sc));
    j["status"] = status;
    j["parameters"] = parameters_json(o, ps, sc, r.model);
    j["parameters"]["flight"] = {
        {"aircraft", "AeroSim Aerosonde (6-DOF, piston engine)"},
        {"controller", o.controller},
        {"nmpc", "paper section 5: T_p = T_c = 1 s, 40 Hz integration (the paper solves at 1 Hz)"},
        {"l1tecs", "L1 guidance + TECS + PID loops at every 40 Hz step, control::L1TecsSettings defaults "
                   "(docs/l1_tecs.md); no sense & avoid"},
        {"max_generations", fs.max_generations},
        {"solve_hz", fs.solve_hz},
        {"controller_hz", o.controller == "l1tecs" ? fs.l1tecs.integration_hz : fs.solve_hz},
        {"trajectory_every_n_steps", fs.log_every},
        {"time_margin_s", fs.time_margin_s},
        {"default_obstacle_radius_m", fs.default_obstacle_radius_m},
        {"default_obstacle_ahead_m", fs.default_obstacle_ahead_m}};
    j["timing"] = {{"wall_s", std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count()}};
    if (j.contains("flight")) j["timing"]["flight_wall_s"] = j["flight"]["wall_s"];
    io::write_json(out.file("summary.json"), j);
    out.commit(output_names);
    std::printf("mission: wrote %s\n", out.dir().string().c_str());
    return status == "ok" ? examples::exit_ok : examples::exit_failed;
}

} // namespace

int main(int argc, char** argv)
{
    CLI::App app("The mission program (paper Fig. 1): plan the way out with Kinematic A*, export it for a "
                 "ground station, fly it with the NMPC and sense & avoid",
                 "mission");
    io::MissionOptions o;
    std::string config;
    app.add_option("--config", config, "JSON file with the same keys as these flags (without --); flags win");
    app.add_option(
        "--dem", o.dem,
        "DEM file (.hgt or a geographic GeoTIFF: lat/lon; .asc or a projected GeoTIFF: metric); default: the embedded synthetic valley");
    app.add_option("--start", o.start, "start: lat,lon,alt_m on a geographic DEM, x,y,z metres otherwise");
    app.add_option("--goal", o.goal, "goal: lat,lon,alt_m on a geographic DEM, x,y,z metres otherwise");
    app.add_option("--controller", o.controller,
                   "nmpc (the paper's) | l1tecs (L1 guidance + TECS + PID loops at 40 Hz, the conventional "
                   "autopilot; no sense & avoid: needs --no-obstacle)")
        ->check(CLI::IsMember({"nmpc", "l1tecs"}))
        ->capture_default_str();
    app.add_option("--optimizer", o.optimizer, "NMPC horizon search: ga | pcx | rs | cem")
        ->check(CLI::IsMember({"ga", "pcx", "rs", "cem"}))
        ->capture_default_str();
    // CLI11 reads "-1" into a uint64 as 2^64 - 1: a count with a sign is refused instead.
    const auto unsigned_count = [](const std::string& v) {
        return v.find_first_of("-+") == std::string::npos ? std::string()
                                                          : "must be a non-negative integer, got '" + v + "'";
    };
    app.add_option("--seed", o.seed, "random seed (same seed, same run)")
        ->check(CLI::Validator(unsigned_count, "UINT"))
        ->capture_default_str();
    app.add_option("--obstacle", o.obstacles,
                   "static obstacle lat,lon,alt_m,radius_m (x,y,z,r on metric terrain); repeatable")
        ->allow_extra_args(false);
    app.add_flag("--no-obstacle", o.no_obstacle,
                 "no default obstacle on the path (the same flight for both controllers)");
    app.add_option("--intruder", o.intruders,
                   "moving obstacle lat,lon,alt_m,radius_m,vn_mps,ve_mps,vu_mps (x,y,z,... metric), then "
                   "',cooperative' for traffic that broadcasts its state (ADS-B-like); repeatable")
        ->allow_extra_args(false);
    app.add_option("--wind-mps", o.wind_mps, "mean wind speed")->capture_default_str();
    app.add_option("--wind-from-deg", o.wind_from_deg, "direction the wind blows from, deg from north")
        ->capture_default_str();
    app.add_option("--turbulence", o.turbulence,
                   "Dryden turbulence, MIL-F-8785C at the aircraft's height above the terrain: none | light "
                   "(W20 15 kt: sigma_w 0.77 m/s below 1000 ft) | moderate (30 kt: 1.54 m/s) | severe (45 kt: "
                   "2.32 m/s); docs/turbulence.md")
        ->check(CLI::IsMember({"none", "light", "moderate", "severe"}))
        ->capture_default_str();
    app.add_option("--wind-source", o.wind_source,
                   "the NMPC's wind: estimated (air data + GNSS) | oracle (the true steady wind, studies only) | "
                   "still-air (the paper's: none)")
        ->capture_default_str();
    app.add_option("--plan-wind", o.plan_wind,
                   "the wind the plan assumes: mission (the flight's --wind-mps/--wind-from-deg) | none (still "
                   "air) | SPEED,FROM_DEG (m/s, deg from north)")
        ->capture_default_str();
    app.add_option("--range-source", o.range_source,
                   "a non-cooperative obstacle's range and velocity: tracked (the camera's noisy bearings and angular "
                   "sizes through the bearings-only tracker with the looming cue) | oracle (the simulator's truth for "
                   "every obstacle, studies only)")
        ->capture_default_str();
    examples::add_avoidance_rule_flags(app, o.present_course_only, o.no_terrain_back_to_path);
    app.add_option("--duration-s", o.duration_s, "simulated flight time (0: until the goal)")->capture_default_str();
    app.add_option(
           "--solve-hz", o.solve_hz,
           "NMPC solves per second (default: the measured best within 10 % of a core, mission/solve_rate.hpp; 1: the paper's; from 2: the receding weight set)")
        ->capture_default_str();
    app.add_option("--threads", o.threads, "worker threads (0: the hardware's)")
        ->check(CLI::Validator(unsigned_count, "UINT"))
        ->capture_default_str();
    app.add_option("--protection", o.protection,
                   "what sense & avoid keeps free: safety-radius (150 m from the surface) | well-clear (DO-365B "
                   "non-cooperative cylinder)")
        ->capture_default_str();
    app.add_option("--well-clear-h-m", o.well_clear_h_m, "well-clear horizontal radius (2200 ft)")
        ->capture_default_str();
    app.add_option("--well-clear-v-m", o.well_clear_v_m, "well-clear half height (450 ft)")->capture_default_str();
    app.add_option("--no-fly", o.no_fly,
                   "no-fly volume announced in flight lat,lon,alt_m,radius_m,announced_s (x,y,z,... metric): the "
                   "mission re-plans when its path enters it; repeatable")
        ->allow_extra_args(false);
    app.add_option("--max-replans", o.max_replans, "re-plans in flight when the path is blocked (0: never)")
        ->check(CLI::Validator(unsigned_count, "UINT"))
        ->capture_default_str();
    app.add_option("--out", o.out, "output directory")->capture_default_str();
    // CLI11 reads "--start=" as a flag still waiting for its value and takes the next argument
    // (e.g. "--out"), which then reports a misleading error: an empty "--flag=" is refused here.
    for (int i = 1; i < argc; ++i) {
        const std::string arg = argv[i];
        if (arg.size() > 3 && arg.rfind("--", 0) == 0 && arg.back() == '=' && arg.find('=') == arg.size() - 1) {
            std::fprintf(stderr, "mission: error: %s was given an empty value (omit the flag for the default)\n",
                         arg.substr(0, arg.size() - 1).c_str());
            return mms::examples::exit_bad_input;
        }
    }
    return mms::examples::run_example(app, argc, argv, [&] { return run(o, config, app); });
}
