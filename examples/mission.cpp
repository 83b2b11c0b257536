// mission — the main job: the paper's Fig. 1 in one run. The Path Planner (Kinematic A*, section 2)
// plans the way out over a DEM (the embedded synthetic valley, or a .hgt / .asc given with --dem)
// within the aircraft's limits, the plan is exported for a ground station, and the result is
// written to --out DIR (default out/mission):
//   path.csv, path_dense.csv, terrain.csv, obstacles.csv, summary.json (status, figures, every
//   parameter, the seed), path.plan (QGroundControl), path.waypoints (QGC WPL 110), path.geojson.
// Options: flags (--help) or a JSON config (--config FILE, same keys as the flags; flags win).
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
#include <vector>

#include <unistd.h>

#include <CLI/CLI.hpp>

#include "common/example_main.hpp"
#include "mms/control.hpp"
#include "mms/core/thread_pool.hpp"
#include "mms/dynamics.hpp"
#include "mms/io.hpp"
#include "mms/io/trajectory_csv.hpp"
#include "mms/mission/closed_loop.hpp"
#include "mms/mission/planner_limits.hpp"
#include "mms/mission/sense_and_avoid.hpp"
#include "mms/optim.hpp"
#include "mms/planning.hpp"
#include "mms/terrain.hpp"
#include "mms/terrain/dem_file.hpp"

namespace {

using namespace mms;
namespace fs = std::filesystem;
namespace pl = mms::planning;

// Default leg on a .hgt tile (our choice, for the N45E007 tile): from above Aosta town east down
// the Dora Baltea towards Nus, ~10 km along the valley floor (~580 m -> ~530 m), 300-400 m above
// it: ~500 s of flight, like the embedded valley's default.
constexpr double aosta_start[3] = {45.7370, 7.3200, 950.0};
constexpr double aosta_goal[3] = {45.7400, 7.4500, 900.0};

/// Planner settings of the mission (recorded in summary.json). Clearance 100 m and the lattice
/// as valley_way_out; the ceiling keeps the Aosta path in the valley (the spurs reach 2000+ m).
struct PlanningSettings {
    double clearance_m = 100.0;
    double goal_tolerance_m = 300.0, goal_altitude_tolerance_m = 150.0;
    bool terrain_heuristic = true; ///< per-goal terrain/climb-aware cost-to-go (search_costs.hpp): the maze needs it
    std::size_t max_expansions = 60000; ///< anytime KA*: over all its stages
    double crop_margin_m = 5000.0; ///< terrain kept around start and goal on a loaded tile
    double dem_spacing_m = 90.0;
    std::optional<double> ceiling_m;
    double thin_tolerance_m = 5.0; ///< waypoint export: max 3-D deviation from the dense path
};

struct Scenario {
    terrain::ElevationGrid grid;
    std::optional<terrain::LocalTangentPlane> geo;
    std::string source;
    Vec3 start = Vec3::Zero(), goal = Vec3::Zero();
    double start_heading = 0.0;
    std::vector<io::ObstacleRecord> obstacles; ///< from --obstacle / --intruder
};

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
        MMS_CHECK(used == item.size() && std::isfinite(d), flag, ": '", item, "' is not a finite number in '",
                  text, "' (expected ", form, ")");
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

/// Throws unless p is inside the terrain and at least `clearance` above it.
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

/// Geographic tile: checks start/goal lie inside it, loads a window around them in the map frame.
void load_geographic(Scenario& s, const io::MissionOptions& o, const PlanningSettings& ps,
                     std::vector<double>& st, std::vector<double>& gl)
{
    const char* form = "lat_deg,lon_deg,alt_m";
    st = o.start.empty() ? std::vector<double>(aosta_start, aosta_start + 3) : parse_numbers(o.start, 3, "--start", form);
    gl = o.goal.empty() ? std::vector<double>(aosta_goal, aosta_goal + 3) : parse_numbers(o.goal, 3, "--goal", form);
    const terrain::HgtTileId id = terrain::parse_hgt_tile_name(fs::path(o.dem).filename().string());
    for (const auto* p : {&st, &gl}) {
        const char* what = p == &st ? "--start" : "--goal";
        const double lat = (*p)[0], lon = (*p)[1];
        MMS_CHECK(lat >= id.lat_deg && lat <= id.lat_deg + 1 && lon >= id.lon_deg && lon <= id.lon_deg + 1, what,
                  " (lat ", num(lat), ", lon ", num(lon), ") is outside the tile ", terrain::hgt_tile_name(id), " (lat [",
                  id.lat_deg, ", ", id.lat_deg + 1, "], lon [", id.lon_deg, ", ", id.lon_deg + 1, "])");
    }
    const double dlat = ps.crop_margin_m / 111320.0;
    const double dlon = dlat / std::cos(deg_to_rad(0.5 * (st[0] + gl[0])));
    terrain::LatLonWindow w;
    w.lat_min_deg = std::max<double>(id.lat_deg, std::min(st[0], gl[0]) - dlat);
    w.lat_max_deg = std::min<double>(id.lat_deg + 1, std::max(st[0], gl[0]) + dlat);
    w.lon_min_deg = std::max<double>(id.lon_deg, std::min(st[1], gl[1]) - dlon);
    w.lon_max_deg = std::min<double>(id.lon_deg + 1, std::max(st[1], gl[1]) + dlon);
    terrain::TerrainLoadOptions lo;
    lo.spacing_m = ps.dem_spacing_m;
    lo.crop_latlon = w;
    auto t = terrain::load_terrain(o.dem, lo);
    s.grid = std::move(t.grid);
    s.geo = t.geo;
    s.source = t.source;
}

Scenario load_scenario(const io::MissionOptions& o, const PlanningSettings& ps)
{
    Scenario s;
    std::vector<double> st, gl;
    const char* metric = "x_m,y_m,z_m";
    if (o.dem.empty()) {
        auto v = terrain::make_synthetic_valley();
        s.grid = std::move(v.grid);
        s.source = "embedded synthetic valley (make_synthetic_valley defaults)";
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
        std::string ext = fs::path(o.dem).extension().string();
        std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return char(std::tolower(c)); });
        if (ext == ".hgt") {
            load_geographic(s, o, ps, st, gl);
        } else {
            MMS_CHECK(!o.start.empty() && !o.goal.empty(), "a metric DEM (", o.dem,
                      ") needs --start x,y,z and --goal x,y,z in metres");
            st = parse_numbers(o.start, 3, "--start", metric);
            gl = parse_numbers(o.goal, 3, "--goal", metric);
            terrain::TerrainLoadOptions lo;
            auto t = terrain::load_terrain(o.dem, lo);
            s.grid = std::move(t.grid);
            s.source = t.source;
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

/// --obstacle a,b,alt,r and --intruder a,b,alt,r,vn,ve,vu: local positions, checked.
void add_obstacles(Scenario& s, const io::MissionOptions& o)
{
    const char* pos = s.geo ? "lat_deg,lon_deg,alt_m" : "x_m,y_m,z_m";
    int id = 1;
    auto add = [&](const std::string& text, bool moving) {
        const char* flag = moving ? "--intruder" : "--obstacle";
        const std::string form = std::string(pos) + ",radius_m" + (moving ? ",vn_mps,ve_mps,vu_mps" : "");
        const auto v = parse_numbers(text, moving ? 7 : 4, flag, form.c_str());
        MMS_CHECK(v[3] > 0.0, flag, " ", text, ": the radius must be positive, got ", v[3], " m");
        io::ObstacleRecord r;
        r.id = id++;
        r.position = to_local(v, s);
        r.radius_m = v[3];
        if (moving) r.velocity = Vec3(v[4], v[5], v[6]);
        MMS_CHECK(s.grid.contains(r.position.x(), r.position.y()), flag, " ", text, " is outside the terrain");
        s.obstacles.push_back(r);
    };
    for (const auto& t : o.obstacles) add(t, false);
    for (const auto& t : o.intruders) add(t, true);
}

struct PlanOutcome {
    pl::PlanStatus status = pl::PlanStatus::exhausted;
    pl::SearchStats stats;
    pl::Path path;
    double cost = 0.0;
    pl::KinematicModelSettings model;
    mission::PlannerLimits limits;
    double limits_time_s = 0.0;
    io::Json stages = io::Json::array();
};

/// The planner's kinematic limits (V, R, gamma_max and the descent limit of eq. 1) from the
/// Aerosonde's steady envelope over the altitudes this mission flies: from 300 m below the lower
/// of start and goal to 500 m above the higher (or the ceiling), with planner_limits' margins.
mission::PlannerLimits aircraft_limits(const Scenario& sc, const PlanningSettings& ps)
{
    mission::PlannerLimitSettings ls;
    ls.altitude_min_m = std::max(0.0, std::min(sc.start.z(), sc.goal.z()) - 300.0);
    ls.altitude_max_m = ps.ceiling_m ? *ps.ceiling_m + 100.0 : std::max(sc.start.z(), sc.goal.z()) + 500.0;
    ls.altitude_max_m = std::max(ls.altitude_max_m, ls.altitude_min_m + ls.altitude_step_m);
    return mission::planner_limits(dynamics::make_aerosonde(), ls);
}

PlanOutcome plan(const Scenario& sc, const PlanningSettings& ps)
{
    PlanOutcome out;
    const auto t0 = std::chrono::steady_clock::now();
    out.limits = aircraft_limits(sc, ps);
    out.limits_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    out.model = out.limits.model;
    const pl::KinematicModel model(out.model);
    pl::TerrainValiditySettings vs;
    vs.min_clearance_m = ps.clearance_m;
    vs.ceiling_m = ps.ceiling_m;
    pl::GoalRegion goal;
    goal.position = sc.goal;
    goal.tolerance_m = ps.goal_tolerance_m;
    goal.altitude_tolerance_m = ps.goal_altitude_tolerance_m;
    // Anytime KA*: the paper's greedy cost finds a path in a few hundred expansions, then A* at
    // falling weights improves it within one deterministic expansion budget.
    pl::AnytimeSettings as;
    as.cost.terrain_heuristic = ps.terrain_heuristic;
    as.total_expansions = ps.max_expansions;
    auto r = pl::plan_anytime(model, pl::TerrainValidity(sc.grid, vs), {sc.start, sc.start_heading, 0.0}, goal, as);
    for (const auto& st : r.stages)
        out.stages.push_back({{"stage", st.name},
                              {"status", std::string(pl::to_string(st.status))},
                              {"expansions", st.expansions},
                              {"time_s", st.time_s},
                              {"astar_cost", st.astar_cost},
                              {"improved", st.improved}});
    out.status = r.best.status;
    out.stats = r.best.stats;
    out.stats.expansions = r.expansions;
    out.stats.time_s = r.time_s;
    out.path = std::move(r.best.path);
    out.cost = r.astar_cost;
    return out;
}


// ---------------------------------------------------------------------------------------------
// Flying the plan: the Aerosonde under the NMPC (mission::ClosedLoop) with sense & avoid.

/// The flight's settings (recorded in summary.json).
struct FlightSettings {
    int max_generations = 60;        ///< GA generations per 1 Hz solve (the paper's budget scale)
    double solve_hz = 1.0;           ///< the paper: commands at 1 Hz, 40 Hz integration
    double default_obstacle_radius_m = 60.0;
    double default_obstacle_ahead_m = 2500.0; ///< on the path, this far along it (detected at 2 km)
    double time_margin_s = 30.0;     ///< duration-s 0: the path's duration plus this
    int log_every = 2;               ///< trajectory.csv at 20 Hz (the summary uses every step)
};

/// Wraps the sense & avoid supervisor to print a progress line on stderr before each solve
/// (sim time, mode, tracking error, real-time factor), only when stderr is a terminal.
template <class Inner>
struct ProgressSupervisor {
    Inner inner;
    bool show = ::isatty(::fileno(stderr)) != 0;
    std::chrono::steady_clock::time_point start = std::chrono::steady_clock::now();
    double last_print_s = -1.0;

    template <class Ctx>
    void before_solve(Ctx& ctx)
    {
        inner.before_solve(ctx);
        if (!show || ctx.t_s <= 0.0) return;
        const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        if (wall - last_print_s < 0.5) return;
        last_print_s = wall;
        const double err = ctx.reference.points.empty()
                               ? 0.0
                               : (ctx.flight.position_ned - ctx.reference.points.front().position_ned).norm();
        std::fprintf(stderr, "\rmission: t %6.1f s  %-9s  tracking error %6.1f m  %5.1fx real time ", ctx.t_s,
                     guidance::to_string(inner.mode()), err, wall > 0.0 ? ctx.t_s / wall : 0.0);
        std::fflush(stderr);
    }
    void finish() const
    {
        if (show) std::fprintf(stderr, "\n");
    }
    int mode() const { return static_cast<int>(inner.mode()); }
    std::vector<std::string> columns() const { return inner.columns(); }
    template <class View>
    void log(const View& v, std::span<double> out)
    {
        inner.log(v, out);
    }
    template <class View>
    std::optional<std::string> stop(const View& v)
    {
        return inner.stop(v);
    }
};

/// The horizon optimizer chosen by --optimizer, seeded from the run's seed.
optim::AnyOptimizer make_optimizer(const std::string& name, std::uint64_t seed)
{
    const std::uint64_t s = Rng::stream(seed, 1)();
    if (name == "pcx") {
        optim::GeneticAlgorithmSettings g;
        g.seed = s;
        return optim::AnyOptimizer(optim::GeneticAlgorithm<optim::PcxG3>(g));
    }
    if (name == "rs") {
        optim::RandomShootingSettings r;
        r.samples = 48;
        r.seed = s;
        return optim::AnyOptimizer(optim::RandomShooting(r));
    }
    if (name == "cem") {
        optim::CrossEntropySettings c;
        c.seed = s;
        return optim::AnyOptimizer(optim::CrossEntropy(c));
    }
    optim::GeneticAlgorithmSettings g;
    g.seed = s;
    return optim::AnyOptimizer(optim::GeneticAlgorithm<>(g));
}

/// Steady wind from --wind-mps / --wind-from-deg (NED velocity of the air: blowing FROM the
/// direction, so towards its opposite).
dynamics::Wind mission_wind(const io::MissionOptions& o)
{
    dynamics::Wind w;
    const double from = deg_to_rad(o.wind_from_deg);
    w.steady_ned = Vec3(-o.wind_mps * std::cos(from), -o.wind_mps * std::sin(from), 0.0);
    return w;
}

struct FlightOutcome {
    mission::FlightLog log;
    mission::SenseAndAvoidSummary sa;
    double wall_s = 0.0;
    double trim_throttle = 0.0;
};

FlightOutcome fly(const Scenario& sc, const pl::Path& path, const io::MissionOptions& o, const FlightSettings& fs,
                  const PlanningSettings& ps)
{
    const auto model = dynamics::make_aerosonde();
    const pl::Waypoint w0 = path.dense().front();
    dynamics::TrimTarget tt;
    tt.airspeed = w0.speed;
    tt.altitude = w0.position.z();
    tt.flight_path = w0.gamma;
    tt.heading = w0.chi;
    const auto trim = dynamics::trim(model, tt);
    MMS_CHECK(static_cast<bool>(trim), "no trim of the Aerosonde at the start (", w0.speed, " m/s, ",
              w0.position.z(), " m): ", dynamics::to_string(trim.status));
    auto x0 = trim.state;
    const Vec3 ned = ned_from_local(w0.position);
    x0[dynamics::idx::x] = ned.x();
    x0[dynamics::idx::y] = ned.y();
    x0[dynamics::idx::z] = ned.z();

    std::vector<sensing::Obstacle> obstacles;
    for (const auto& r : sc.obstacles) obstacles.push_back({r.id, r.position, r.radius_m, r.velocity});
    // The mission trims once, level, at the start and flies hundreds of seconds at other
    // altitudes, in turns and around obstacles: re-centre the pitch reference on the measured
    // alpha, damp rates about the reference turn and bend the course/climb references towards the
    // path (3 s), or the start trim holds the aircraft ~5 m below the path (default run: RMS z
    // 1.4 m with them). The presets keep them off for the tracking task (see presets.hpp).
    control::AerosondeTrackingWeights weights;
    weights.pitch_from_measured_alpha = true;
    weights.rates_about_reference_turn = true;
    weights.convergence_time_s = 3.0;
    const auto cost = control::with_term(
        control::aerosonde_tracking_cost(trim.control, &sc.grid, 0.5 * ps.clearance_m, weights),
        control::FeatureTerm{});
    ThreadPool pool(o.threads == 0 ? 0 : static_cast<std::size_t>(o.threads));
    control::Nmpc ctl(model, make_optimizer(o.optimizer, o.seed), cost,
                      control::paper_nmpc_settings(fs.max_generations), &pool);
    mission::ClosedLoopSettings cs;
    cs.duration_s = o.duration_s > 0.0 ? o.duration_s : path.duration() + fs.time_margin_s;
    cs.solve_hz = fs.solve_hz;
    cs.terrain = &sc.grid;
    cs.wind = mission_wind(o);
    if (o.turbulence == "light") cs.turbulence = dynamics::DrydenParams::medium_altitude_light();
    if (o.turbulence == "moderate") cs.turbulence = dynamics::DrydenParams::medium_altitude_moderate();
    cs.seed = Rng::stream(o.seed, 2)();
    cs.log_every = fs.log_every;
    using Sup = ProgressSupervisor<mission::SenseAndAvoid>;
    mission::ClosedLoop loop(model, ctl, path, cs, Sup{mission::SenseAndAvoid(obstacles, {}, &sc.grid)});
    FlightOutcome out;
    const auto t0 = std::chrono::steady_clock::now();
    out.log = loop.run(x0, trim.control);
    out.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    loop.supervisor().finish();
    out.sa = loop.supervisor().inner.summary();
    out.trim_throttle = trim.control[dynamics::idx::throttle];
    return out;
}

/// The default static obstacle: on the path, fs.default_obstacle_ahead_m along it (or half way).
io::ObstacleRecord default_obstacle(const pl::Path& path, const FlightSettings& fs)
{
    const auto& d = path.dense();
    double s = 0.0;
    std::size_t k = 0;
    const double want = std::min(fs.default_obstacle_ahead_m, 0.5 * path.length());
    for (; k + 1 < d.size() && s < want; ++k) s += (d[k + 1].position - d[k].position).norm();
    io::ObstacleRecord r;
    r.id = 1;
    r.position = d[k].position;
    r.radius_m = fs.default_obstacle_radius_m;
    return r;
}

/// Files of one run, written into a temporary folder inside --out and moved in place by commit();
/// without commit() (an exception) the folder is removed, and stale results of an earlier run are
/// never mixed with a new one.
class OutputFolder {
public:
    explicit OutputFolder(const fs::path& out) : out_(examples::prepare_output_dir(out))
    {
        tmp_ = out_ / (".mission-partial-" + std::to_string(::getpid()));
        fs::remove_all(tmp_);
        fs::create_directories(tmp_);
    }
    ~OutputFolder()
    {
        std::error_code ec;
        fs::remove_all(tmp_, ec);
    }
    OutputFolder(const OutputFolder&) = delete;
    OutputFolder& operator=(const OutputFolder&) = delete;

    fs::path file(const std::string& name)
    {
        names_.push_back(name);
        return tmp_ / name;
    }
    const fs::path& dir() const noexcept { return out_; }

    /// Moves every file into --out (summary.json last), after removing the results of a previous run.
    void commit(const std::vector<std::string>& all_outputs)
    {
        for (const auto& n : all_outputs) fs::remove(out_ / n);
        std::stable_partition(names_.begin(), names_.end(), [](const std::string& n) { return n != "summary.json"; });
        for (const auto& n : names_) fs::rename(tmp_ / n, out_ / n);
    }

private:
    fs::path out_, tmp_;
    std::vector<std::string> names_;
};

const std::vector<std::string> output_names{"path.csv", "path_dense.csv", "terrain.csv", "obstacles.csv",
                                            "trajectory.csv", "events.csv", "path.plan", "path.waypoints",
                                            "path.geojson", "summary.json"};

io::Json parameters_json(const io::MissionOptions& o, const PlanningSettings& ps, const Scenario& sc,
                         const pl::KinematicModelSettings& m)
{
    io::Json obstacles = io::Json::array();
    for (const auto& r : sc.obstacles)
        obstacles.push_back({{"id", r.id}, {"position_m", io::to_json(r.position)}, {"radius_m", r.radius_m},
                             {"velocity_mps", io::to_json(r.velocity)}});
    return {{"dem", o.dem.empty() ? io::Json(nullptr) : io::Json(o.dem)},
            {"start", o.start},
            {"goal", o.goal},
            {"start_m", io::to_json(sc.start)},
            {"goal_m", io::to_json(sc.goal)},
            {"start_heading_rad", sc.start_heading},
            {"optimizer", o.optimizer},
            {"seed", o.seed},
            {"obstacle", o.obstacles},
            {"intruder", o.intruders},
            {"obstacles", obstacles},
            {"wind_mps", o.wind_mps},
            {"wind_from_deg", o.wind_from_deg},
            {"turbulence", o.turbulence},
            {"duration_s", o.duration_s},
            {"threads", o.threads},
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
              {"thin_tolerance_m", ps.thin_tolerance_m}}}};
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

/// Writes the plan, its exports and the planning figures into `j`.
void write_plan(OutputFolder& out, io::Json& j, const Scenario& sc, const PlanOutcome& r, const PlanningSettings& ps)
{
    const pl::KinematicModel model(r.model);
    pl::FeasibilityLimits lim;
    lim.speed_mps = r.model.speed_mps;
    lim.max_turn_rate_radps = model.max_turn_rate();
    lim.max_climb_rad = model.max_climb_angle();
    lim.max_descent_rad = r.model.max_descent_rad;
    lim.min_clearance_m = ps.clearance_m;
    pl::GoalRegion goal;
    goal.position = sc.goal;
    goal.tolerance_m = ps.goal_tolerance_m;
    goal.altitude_tolerance_m = ps.goal_altitude_tolerance_m;
    const auto rep = pl::verify_path(r.path, sc.grid, lim, sc.start, goal);
    const auto thin = pl::thin_path(r.path, ps.thin_tolerance_m);
    double thin_clearance = std::numeric_limits<double>::infinity();
    for (std::size_t i = 1; i < thin.waypoints.size(); ++i)
        thin_clearance = std::min(thin_clearance, terrain::min_clearance_along(sc.grid, thin.waypoints[i - 1].position,
                                                                               thin.waypoints[i].position));
    j["planning"] = {{"status", std::string(pl::to_string(r.status))},
                     {"limits", limits_json(r)},
                     {"time_s", r.stats.time_s},
                     {"search", io::to_json(r.stats)},
                     {"stages", r.stages},
                     {"length_m", r.path.length()},
                     {"duration_s", r.path.duration()},
                     {"straight_line_m", (sc.goal - sc.start).norm()},
                     {"waypoints", r.path.waypoints().size()},
                     {"dense_samples", r.path.dense().size()},
                     {"cost", r.cost},
                     {"verifier", io::to_json(rep)}};
    j["export"] = {{"waypoints", thin.waypoints.size()},
                   {"tolerance_m", ps.thin_tolerance_m},
                   {"max_deviation_m", thin.max_deviation_m},
                   {"min_clearance_m", io::number(thin_clearance)},
                   {"coordinates", io::export_coordinates_note(sc.geo)}};
    io::write_path_csv(out.file("path.csv"), r.path, sc.geo);
    io::write_path_csv(out.file("path_dense.csv"), r.path, sc.geo, true);
    io::QgcPlanSettings qs;
    qs.cruise_speed_mps = r.model.speed_mps;
    io::write_qgc_plan(out.file("path.plan"), thin.waypoints, sc.start, sc.geo, qs);
    io::write_wpl(out.file("path.waypoints"), thin.waypoints, sc.start, sc.geo);
    io::write_geojson(out.file("path.geojson"), thin.waypoints, sc.obstacles, sc.geo);
}

/// The flight's figures into j["flight"] / j["avoidance"]; returns the status: "ok" when the
/// flight ended at the path's end inside the goal region, above the terrain and clear of every
/// obstacle, else what went wrong.
std::string flight_json(io::Json& j, const FlightOutcome& f, const Scenario& sc, const pl::Path& path,
                        const PlanningSettings& ps)
{
    const auto& sum = f.log.summary;
    const Vec3 end = f.log.rows.empty() ? Vec3::Constant(std::nan("")) : f.log.rows.back().position;
    const double goal_h = (end - sc.goal).head<2>().norm(), goal_v = std::abs(end.z() - sc.goal.z());
    const bool goal_reached = goal_h <= ps.goal_tolerance_m && goal_v <= ps.goal_altitude_tolerance_m;
    const bool terrain_ok = sum.min_clearance_m > 0.0;
    const bool obstacles_ok = !f.sa.collided && f.sa.min_separation_m > 0.0;
    j["flight"] = io::to_json(sum);
    j["flight"]["wall_s"] = f.wall_s;
    j["flight"]["real_time_factor"] = sum.flown_s / std::max(f.wall_s, 1e-9);
    j["flight"]["path_duration_s"] = path.duration();
    j["flight"]["goal_horizontal_error_m"] = io::number(goal_h);
    j["flight"]["goal_altitude_error_m"] = io::number(goal_v);
    j["flight"]["goal_reached"] = goal_reached;
    j["flight"]["terrain_violation"] = !terrain_ok;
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
                      {"obstacle_violation", !obstacles_ok}};
    if (!terrain_ok) return "terrain violation";
    if (!obstacles_ok) return "obstacle violation";
    if (sum.stop != mission::StopReason::path_end) return "stopped: " + std::string(mission::to_string(sum.stop));
    if (!goal_reached) return "goal not reached";
    return "ok";
}

int run(io::MissionOptions o, const std::string& config, const CLI::App& app)
{
    const auto t0 = std::chrono::steady_clock::now();
    // The config keys are the flags by construction: every key must name a flag of this program.
    for (const auto& k : io::mission_config_keys())
        MMS_CHECK(app.get_option_no_throw(std::string("--") + k.key) != nullptr, "internal: config key '", k.key,
                  "' has no flag");
    if (!config.empty())
        io::apply_mission_config_file(config, o, [&](std::string_view key) {
            return app.count(std::string("--") + std::string(key)) > 0;
        });
    io::validate_mission_options(o);
    PlanningSettings ps;
    if (!o.dem.empty() && o.start.empty() && o.goal.empty()) ps.ceiling_m = 1300.0; // default Aosta leg
    Scenario sc = load_scenario(o, ps);
    add_obstacles(sc, o);

    // Input is valid: from here on a failure is the mission's (exit 1), not the user's.
    OutputFolder out(o.out);
    const PlanOutcome r = plan(sc, ps);
    const bool planned = r.status == pl::PlanStatus::found;
    const FlightSettings fs;
    if (planned && sc.obstacles.empty()) sc.obstacles.push_back(default_obstacle(r.path, fs));
    io::Json j;
    j["program"] = "mission";
    j["terrain"] = {{"source", sc.source},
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
        const FlightOutcome f = fly(sc, r.path, o, fs, ps);
        status = flight_json(j, f, sc, r.path, ps);
        io::write_trajectory_csv(out.file("trajectory.csv"), f.log);
        io::write_events_csv(out.file("events.csv"), f.log.events);
        std::printf("mission: %s: planned %.0f m in %.2f s (%zu export waypoints); flew %.0f s in %.1f s "
                    "(%.1fx real time), RMS tracking %.1f m, min clearance %.0f m, obstacle passed at %.0f m\n",
                    status.c_str(), r.path.length(), r.stats.time_s,
                    static_cast<std::size_t>(j["export"]["waypoints"]), f.log.summary.flown_s, f.wall_s,
                    f.log.summary.flown_s / std::max(f.wall_s, 1e-9), f.log.summary.rms_3d_m,
                    f.log.summary.min_clearance_m, f.sa.min_separation_m);
    } else {
        j["planning"] = {{"status", std::string(pl::to_string(r.status))},
                         {"limits", limits_json(r)},
                         {"search", io::to_json(r.stats)}};
        std::printf("mission: planning failed (%s) after %zu expansions\n", std::string(pl::to_string(r.status)).c_str(),
                    r.stats.expansions);
    }
    io::write_obstacles_csv(out.file("obstacles.csv"), sc.obstacles);
    j["status"] = status;
    j["parameters"] = parameters_json(o, ps, sc, r.model);
    j["parameters"]["flight"] = {{"aircraft", "AeroSim Aerosonde (6-DOF, piston engine)"},
                                 {"nmpc", "paper section 5: T_p = T_c = 1 s, 40 Hz integration, 1 Hz solves"},
                                 {"max_generations", fs.max_generations},
                                 {"solve_hz", fs.solve_hz},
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
    app.add_option("--dem", o.dem, "DEM file (.hgt geographic, .asc metric); default: the embedded synthetic valley");
    app.add_option("--start", o.start, "start: lat,lon,alt_m on a .hgt tile, x,y,z metres otherwise");
    app.add_option("--goal", o.goal, "goal: lat,lon,alt_m on a .hgt tile, x,y,z metres otherwise");
    app.add_option("--optimizer", o.optimizer, "NMPC horizon search: ga | pcx | rs | cem")
        ->check(CLI::IsMember({"ga", "pcx", "rs", "cem"}))
        ->capture_default_str();
    app.add_option("--seed", o.seed, "random seed (same seed, same run)")->capture_default_str();
    app.add_option("--obstacle", o.obstacles,
                   "static obstacle lat,lon,alt_m,radius_m (x,y,z,r on metric terrain); repeatable")
        ->allow_extra_args(false);
    app.add_option("--intruder", o.intruders,
                   "moving obstacle lat,lon,alt_m,radius_m,vn_mps,ve_mps,vu_mps (x,y,z,... metric); repeatable")
        ->allow_extra_args(false);
    app.add_option("--wind-mps", o.wind_mps, "mean wind speed")->capture_default_str();
    app.add_option("--wind-from-deg", o.wind_from_deg, "direction the wind blows from, deg from north")
        ->capture_default_str();
    app.add_option("--turbulence", o.turbulence, "Dryden turbulence: none | light | moderate")
        ->check(CLI::IsMember({"none", "light", "moderate"}))
        ->capture_default_str();
    app.add_option("--duration-s", o.duration_s, "simulated flight time (0: until the goal)")->capture_default_str();
    app.add_option("--threads", o.threads, "worker threads (0: the hardware's)")->capture_default_str();
    app.add_option("--out", o.out, "output directory")->capture_default_str();
    return mms::examples::run_example(app, argc, argv, [&] { return run(o, config, app); });
}
