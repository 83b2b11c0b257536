// mms/mission/mission_setup.hpp — one mission of the paper's Fig. 1, shared by the mission program
// (examples/mission.cpp) and the Monte Carlo campaign (examples/campaign.cpp): the scenario
// (terrain, start, goal, obstacles), the plan (anytime Kinematic A*, section 2, eq. 1-4, within
// the Aerosonde's envelope), the flight (mission::ClosedLoop: the NMPC of section 5, eq. 15-20, at
// 1 Hz solves and 40 Hz integration, with sense & avoid, section 6, and re-planning in flight when
// the path is blocked, mission/replanning.hpp), and the verdict.
//
// The flight takes its conditions as data (wind, Dryden turbulence, seed, initial-state offsets,
// the controller: the NMPC or the L1/TECS autopilot) and optionally a plant distinct from the
// controller's model (model mismatch): the campaign draws them, the mission program reads them
// from its flags, and both fly through fly() below.
#pragma once

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <optional>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "mms/control.hpp"
#include "mms/control/l1_tecs.hpp"
#include "mms/core/random.hpp"
#include "mms/core/thread_pool.hpp"
#include "mms/dynamics.hpp"
#include "mms/mission/closed_loop.hpp"
#include "mms/mission/flight_setup.hpp"
#include "mms/mission/planner_limits.hpp"
#include "mms/mission/replanning.hpp"
#include "mms/mission/sense_and_avoid.hpp"
#include "mms/optim.hpp"
#include "mms/planning.hpp"
#include "mms/terrain.hpp"

namespace mms::mission {

/// Planner settings of a mission. Clearance 100 m and the lattice as valley_way_out; the ceiling
/// keeps the Aosta path in the valley (the spurs reach 2000+ m).
struct PlanningSettings {
    double clearance_m = 100.0;
    double goal_tolerance_m = 300.0, goal_altitude_tolerance_m = 150.0;
    bool terrain_heuristic = true; ///< per-goal terrain/climb-aware cost-to-go (search_costs.hpp): the maze needs it
    /// Anytime KA* (planning::terrain_anytime_settings, the default planner): the budget of its
    /// A* stages; the greedy probes and the fallback have their own bounds.
    std::size_t max_expansions = planning::terrain_anytime_settings().total_expansions;
    double crop_margin_m = 5000.0; ///< terrain kept around start and goal on a loaded tile
    double dem_spacing_m = 90.0;
    std::optional<double> ceiling_m;
    double thin_tolerance_m = 5.0; ///< waypoint export: max 3-D deviation from the dense path
    /// The forecast wind the plan is made in (docs/planning.md: turn radii, climb angles and times of the
    /// ground track in it; the verifier checks the drifted limits). Calm: the still-air plan.
    planning::WindField wind;
};

/// Where a mission flies: the terrain (local frame x north, y east, z up), start and goal, the
/// start heading and the obstacles (static or moving at constant velocity). The terrain comes
/// from set_terrain, the one way: the planner searches `grid` (conservative, on or above the
/// source), the plan is verified and the flight's clearance measured on `surface` (the source).
struct Scenario {
    terrain::ElevationGrid grid;    ///< what the planner searches (and the NMPC, the camera see)
    terrain::SourceSurface surface; ///< the DEM as read: verification, flight clearance, contact
    std::optional<terrain::LocalTangentPlane> geo;
    std::string source;
    std::string grid_note, surface_note; ///< for the summary (terrain::PlanningTerrain's notes)
    Vec3 start = Vec3::Zero(), goal = Vec3::Zero();
    double start_heading = 0.0;
    std::vector<sensing::Obstacle> obstacles;
};

/// The scenario's terrain from terrain loaded for planning: terrain::load_planning_terrain (a
/// DEM file) or terrain::planning_terrain_from_grid (an in-memory grid, its own source).
inline void set_terrain(Scenario& sc, terrain::PlanningTerrain t)
{
    MMS_CHECK(!t.source.empty() && t.grid.rows() > 0, "set_terrain: the planning terrain has no ",
              t.source.empty() ? "source surface" : "grid");
    sc.grid = std::move(t.grid);
    sc.surface = std::move(t.source);
    sc.geo = t.geo;
    sc.source = std::move(t.description);
    sc.grid_note = std::move(t.grid_note);
    sc.surface_note = std::move(t.source_note);
}

/// A geographic DEM's terrain for a mission from (start_lat, start_lon) to (goal_lat, goal_lon)
/// (deg, both inside it): the DEM (.hgt tile, or a geographic GDAL raster) cropped to their
/// bounding box plus ps.crop_margin_m (kept inside the DEM), loaded for planning at
/// ps.dem_spacing_m with the map frame's origin at the window's centre. Throws mms::Error naming
/// the file.
inline terrain::PlanningTerrain load_tile_terrain(const std::filesystem::path& file, double start_lat, double start_lon,
                                                  double goal_lat, double goal_lon, const PlanningSettings& ps)
{
    const terrain::DemKind kind = terrain::probe_dem(file);
    MMS_CHECK(kind.geographic, file.string(),
              ": load_tile_terrain needs a geographic DEM (lat/lon); this one is metric");
    const terrain::LatLonWindow& dem = kind.latlon;
    const double dlat = ps.crop_margin_m / 111320.0;
    const double dlon = dlat / std::cos(deg_to_rad(0.5 * (start_lat + goal_lat)));
    terrain::LatLonWindow w;
    w.lat_min_deg = std::max(dem.lat_min_deg, std::min(start_lat, goal_lat) - dlat);
    w.lat_max_deg = std::min(dem.lat_max_deg, std::max(start_lat, goal_lat) + dlat);
    w.lon_min_deg = std::max(dem.lon_min_deg, std::min(start_lon, goal_lon) - dlon);
    w.lon_max_deg = std::min(dem.lon_max_deg, std::max(start_lon, goal_lon) + dlon);
    terrain::TerrainLoadOptions lo;
    lo.spacing_m = ps.dem_spacing_m;
    lo.crop_latlon = w;
    return terrain::load_planning_terrain(file, lo);
}

/// Throws unless the scenario's terrain was set (set_terrain): a missing source surface would
/// read every point as outside it, so never in contact.
inline void require_terrain(const Scenario& sc, const char* who)
{
    MMS_CHECK(!sc.surface.empty() && sc.grid.rows() > 0, who,
              ": the scenario has no terrain (set it with mission::set_terrain)");
}

struct PlanOutcome {
    planning::PlanStatus status = planning::PlanStatus::exhausted;
    planning::SearchStats stats;
    planning::Path path;
    double cost = 0.0;
    planning::KinematicModelSettings model;
    PlannerLimits limits;
    double limits_time_s = 0.0;
    std::vector<planning::AnytimeStage> stages;
};

/// The planner's kinematic limits (V, R, gamma_max and the descent limit of eq. 1) from the
/// Aerosonde's steady envelope over the altitudes this mission flies: from 300 m below the lower
/// of start and goal to 500 m above the higher (or the ceiling), with planner_limits' margins.
inline PlannerLimits aircraft_limits(const Scenario& sc, const PlanningSettings& ps)
{
    PlannerLimitSettings ls;
    ls.altitude_min_m = std::max(0.0, std::min(sc.start.z(), sc.goal.z()) - 300.0);
    ls.altitude_max_m = ps.ceiling_m ? *ps.ceiling_m + 100.0 : std::max(sc.start.z(), sc.goal.z()) + 500.0;
    ls.altitude_max_m = std::max(ls.altitude_max_m, ls.altitude_min_m + ls.altitude_step_m);
    return planner_limits(dynamics::make_aerosonde(), ls);
}

/// What the mission's planner searches with (the validity, the goal region, the anytime stages):
/// the first plan and every re-plan in flight (mission/replanning.hpp) use the same.
struct PlanningProblem {
    planning::TerrainValiditySettings validity;
    planning::GoalRegion goal;
    planning::AnytimeSettings anytime;
};

inline PlanningProblem planning_problem(const Scenario& sc, const PlanningSettings& ps)
{
    PlanningProblem p;
    p.validity.min_clearance_m = ps.clearance_m;
    p.validity.ceiling_m = ps.ceiling_m;
    p.goal.position = sc.goal;
    p.goal.tolerance_m = ps.goal_tolerance_m;
    p.goal.altitude_tolerance_m = ps.goal_altitude_tolerance_m;
    p.anytime = planning::terrain_anytime_settings();
    p.anytime.cost.terrain_heuristic = ps.terrain_heuristic;
    p.anytime.total_expansions = ps.max_expansions;
    return p;
}

/// Plans start -> goal with the default planner, anytime KA* as planning::terrain_anytime_settings:
/// the paper's greedy cost (with and without the Dubins shot) finds a path in a few hundred
/// expansions, A* stages with the terrain table at falling weights try to shorten it within one
/// deterministic expansion budget, and the shortest path is kept.
inline PlanOutcome plan(const Scenario& sc, const PlanningSettings& ps)
{
    namespace pl = planning;
    require_terrain(sc, "plan");
    PlanOutcome out;
    const auto t0 = std::chrono::steady_clock::now();
    out.limits = aircraft_limits(sc, ps);
    out.limits_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    out.model = out.limits.model;
    out.model.wind = ps.wind;
    const pl::KinematicModel model(out.model);
    const PlanningProblem pp = planning_problem(sc, ps);
    auto r = pl::plan_anytime(model, pl::TerrainValidity(sc.grid, pp.validity), {sc.start, sc.start_heading, 0.0},
                              pp.goal, pp.anytime);
    out.stages = r.stages;
    out.status = r.best.status;
    out.stats = r.best.stats;
    out.stats.expansions = r.expansions;
    out.stats.time_s = r.time_s;
    out.path = std::move(r.best.path);
    out.cost = r.astar_cost;
    return out;
}

/// The verifier's limits for a mission's plan: the planner's model (eq. 1), the clearance and
/// the ceiling it planned with.
inline planning::FeasibilityLimits plan_limits(const planning::KinematicModelSettings& m, const PlanningSettings& ps)
{
    const planning::KinematicModel model(m);
    planning::FeasibilityLimits lim;
    lim.speed_mps = m.speed_mps;
    lim.max_turn_rate_radps = model.max_turn_rate();
    lim.max_climb_rad = model.max_climb_angle();
    lim.max_descent_rad = m.max_descent_rad;
    lim.min_clearance_m = ps.clearance_m;
    lim.ceiling_m = ps.ceiling_m;
    lim.wind = m.wind;
    return lim;
}

inline planning::FeasibilityLimits plan_limits(const PlanOutcome& r, const PlanningSettings& ps)
{
    return plan_limits(r.model, ps);
}

/// Which terrain verify_plan measures the clearance on.
enum class VerifySurface { source, planning_grid };

/// The plan checked by planning::verify_path, by default on the source surface (the DEM as read,
/// at its own resolution): what a mission reports. planning_grid: on the grid it was planned
/// on, for comparison (on a conservative grid, a lower bound of the source's clearance).
inline planning::FeasibilityReport verify_plan(const Scenario& sc, const PlanOutcome& r, const PlanningSettings& ps,
                                               VerifySurface on = VerifySurface::source)
{
    require_terrain(sc, "verify_plan");
    const planning::GoalRegion goal = planning_problem(sc, ps).goal;
    const auto lim = plan_limits(r, ps);
    return on == VerifySurface::source ? planning::verify_path(r.path, sc.surface, lim, sc.start, goal)
                                       : planning::verify_path(r.path, sc.grid, lim, sc.start, goal);
}

/// The flight's fixed settings (recorded in the mission's summary.json).
struct FlightSettings {
    int max_generations = 60;        ///< GA generations per 1 Hz solve (the paper's budget scale)
    double solve_hz = default_solve_hz; ///< solve_rate.hpp (the paper: 1 Hz); 40 Hz integration (40 / solve_hz whole)
    double default_obstacle_radius_m = 60.0;
    double default_obstacle_ahead_m = 2500.0; ///< on the path, this far along it (detected at 2 km)
    double time_margin_s = 30.0; ///< duration_s 0: default_time_limit_s (the path's duration in the wind) plus this
    int log_every = 2; ///< trajectory.csv at 20 Hz (the summary uses every step)
    CorridorSettings corridor{}; ///< the promise the verdict keeps (mission/corridor.hpp)
    /// Sense & avoid (protection volume, steer off for the unmitigated baseline, thresholds).
    SenseAndAvoidSettings sense_and_avoid{};
    /// Re-planning in flight (mission/replanning.hpp): its bounds and the no-fly volumes announced.
    ReplanSettings replan{};
    /// The first plan's model (PlanOutcome::model): set, the flight re-plans when its path is
    /// blocked, with the first plan's planner and verifier; unset (e.g. a campaign leg), never.
    std::optional<planning::KinematicModelSettings> replan_model;
    control::L1TecsSettings l1tecs{}; ///< the autopilot's gains, when the flight's controller is l1tecs
    /// The NMPC's tracking weights when not the preset's (AerosondeTrackingWeights::for_solve_rate
    /// at solve_hz): a study or a test of other weights through the same flight. The mission's
    /// re-centrings (pitch from alpha, rates about the turn, 3 s convergence) are set on them too.
    std::optional<control::AerosondeTrackingWeights> tracking_weights;
};

/// What varies from one flight to the next.
struct FlightConditions {
    /// nmpc, or l1tecs: the autopilot, which has no cost for sense & avoid to steer (fly() refuses
    /// it with obstacles or no-fly volumes).
    ControllerKind controller = ControllerKind::nmpc;
    std::string optimizer = "ga"; ///< NMPC horizon search: ga | pcx | rs | cem
    std::uint64_t seed = 1; ///< optimizer stream 1, turbulence stream 2, sensors stream 4
    double wind_mps = 0.0, wind_from_deg = 0.0; ///< steady wind, blowing FROM the direction
    std::string turbulence = "none"; ///< none | light | moderate | severe (MIL-F-8785C at the height)
    double duration_s = 0.0; ///< 0: default_time_limit_s
    std::size_t threads = 0; ///< NMPC worker threads (0: the hardware's)
    WindSource wind_source = WindSource::estimated; ///< the controller's wind (oracle: studies only)
    InitialOffset offset;
    bool progress = false; ///< a progress line on stderr (the program decides: e.g. only on a terminal)
};

/// What the flags every flying program shares mean for its closed loop (the optimizer's are in
/// make_optimizer): the time limit (duration_s, or 0: default_time_limit_s in the wind plus the
/// program's margin), the controller's rate (the NMPC's `solve_hz`; the L1/TECS autopilot runs
/// every integration step), the steady wind and the turbulence by name on the plant,
/// the turbulence seed (stream 2 of the flight's seed) and the controller's wind source. The one
/// place those flags become settings: fly() and the tracking task both start from it, so a flag
/// cannot drift to another meaning in one program.
inline ClosedLoopSettings flight_loop_settings(const FlightConditions& c, const planning::Path& path, double solve_hz,
                                               double time_margin_s)
{
    ClosedLoopSettings cs;
    cs.duration_s = c.duration_s > 0.0 ? c.duration_s : default_time_limit_s(path, c.wind_mps, time_margin_s);
    cs.solve_hz = c.controller == ControllerKind::l1tecs ? control::L1TecsSettings{}.integration_hz : solve_hz;
    cs.wind = steady_wind(c.wind_mps, c.wind_from_deg);
    cs.turbulence = dynamics::turbulence_from_name(c.turbulence);
    cs.seed = Rng::stream(c.seed, 2)();
    cs.wind_estimation.source = c.wind_source;
    return cs;
}

/// Wraps a supervisor to print a progress line on stderr before each solve (sim time, mode,
/// tracking error, real-time factor), only when asked (whether stderr is a terminal is the
/// program's business, not the library's). It declares the mode, columns and stop of the loop's
/// supervisor concepts only where the inner one does, so wrapping NoSupervisor (a flight without
/// sense & avoid) adds no mode, column or stop of its own.
template <class Inner>
struct ProgressSupervisor {
    Inner inner;
    bool show = false;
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
                     mode_name(), err, wall > 0.0 ? ctx.t_s / wall : 0.0);
        std::fflush(stderr);
    }
    void finish() const
    {
        if (show) std::fprintf(stderr, "\n");
    }
    int mode() const
        requires SupervisorMode<Inner>
    {
        return static_cast<int>(inner.mode());
    }
    std::vector<std::string> columns() const
        requires requires(const Inner& i) { i.columns(); }
    {
        return inner.columns();
    }
    template <class View>
        requires requires(Inner& i, const View& v, std::span<double> out) { i.log(v, out); }
    void log(const View& v, std::span<double> out)
    {
        inner.log(v, out);
    }
    template <class View>
        requires requires(Inner& i, const View& v) { i.stop(v); }
    std::optional<std::string> stop(const View& v)
    {
        return inner.stop(v);
    }

private:
    const char* mode_name() const
    {
        if constexpr (requires { guidance::to_string(inner.mode()); })
            return guidance::to_string(inner.mode());
        else
            return guidance::to_string(guidance::AvoidanceMode::tracking);
    }
};

struct FlightOutcome {
    FlightLog log;
    SenseAndAvoidSummary sa;
    ReplanSummary replan;
    double wall_s = 0.0;
    double trim_throttle = 0.0;
};

/// Flies `path` over the scenario with the flight's controller: the NMPC (tracking cost with the
/// terrain and feature terms) with sense & avoid and re-planning, or the L1/TECS autopilot
/// (fs.l1tecs) tracking the path alone: it has no cost for sense & avoid to steer, so a scenario
/// with obstacles or announced no-fly volumes is an mms::Error for it, not a flight that silently
/// ignores them. `plant`: the aircraft flown, when it is not the controller's model
/// (model-mismatch studies), integrated with a quaternion attitude; wind and turbulence act on
/// the plant only, the controller gets the wind estimated from its air data.
inline FlightOutcome fly(const Scenario& sc, const planning::Path& path, const FlightConditions& c,
                         const FlightSettings& fs, const PlanningSettings& ps,
                         const dynamics::Aerosonde* plant = nullptr)
{
    const auto model = dynamics::make_aerosonde();
    mission::ClosedLoopSettings cs = flight_loop_settings(c, path, fs.solve_hz, fs.time_margin_s);
    cs.terrain = &sc.grid;
    require_terrain(sc, "fly");
    cs.terrain_source = &sc.surface; // clearance and contact on the DEM as read, not the grid
    cs.log_every = fs.log_every;
    cs.corridor = fs.corridor;
    const StartOnPath start = start_on_path(model, path, cs.wind.steady_ned, c.offset);
    const auto& trim = start.trim;
    FlightOutcome out;
    out.trim_throttle = trim.control[dynamics::idx::throttle];
    // The one loop of either controller. The plant integrates its attitude as a unit quaternion
    // (no stop at theta = +-90 deg); the controllers measure the paper's Euler state
    // (dynamics::EulerObservation). Returns the supervisor as it ended.
    auto run = [&](auto& ctl, auto sup) {
        sup.show = c.progress;
        ClosedLoop loop(dynamics::QuaternionAerosonde(plant ? *plant : model), ctl, path, cs, std::move(sup),
                        dynamics::EulerObservation{});
        const auto t0 = std::chrono::steady_clock::now();
        out.log = loop.run(dynamics::quaternion_state(start.x0), trim.control);
        out.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        loop.supervisor().finish();
        return std::move(loop.supervisor().inner);
    };
    if (c.controller == ControllerKind::l1tecs) {
        MMS_CHECK(sc.obstacles.empty(), "fly: the L1/TECS autopilot has no sense & avoid (its guidance has no cost ",
                  "for the feature term to steer), and the scenario has ", sc.obstacles.size(),
                  " obstacle(s): fly it without obstacles, or with the NMPC");
        MMS_CHECK(fs.replan.no_fly.empty(), "fly: the L1/TECS autopilot does not re-plan round no-fly volumes, and ",
                  fs.replan.no_fly.size(), " are announced: fly them with the NMPC");
        control::L1Tecs ctl(model, fs.l1tecs);
        run(ctl, ProgressSupervisor<NoSupervisor>{});
        return out;
    }

    // The mission trims once, level, at the start and flies hundreds of seconds at other
    // altitudes, in turns and around obstacles: re-centre the pitch reference on the measured
    // alpha, damp rates about the reference turn and bend the course/climb references towards the
    // path (3 s), or the start trim holds the aircraft ~5 m below the path (default run: RMS z
    // 1.4 m with them). The presets keep them off for the tracking task (see presets.hpp). From
    // 2 Hz on (the default rate), the receding set of for_solve_rate (which has all three).
    auto weights = fs.tracking_weights.value_or(control::AerosondeTrackingWeights::for_solve_rate(fs.solve_hz));
    weights.pitch_from_measured_alpha = true;
    weights.rates_about_reference_turn = true;
    weights.convergence_time_s = 3.0;
    const auto cost =
        control::with_term(control::aerosonde_tracking_cost(trim.control, &sc.grid, 0.5 * ps.clearance_m, weights),
                           control::FeatureTerm{});
    ThreadPool pool(c.threads);
    control::Nmpc ctl(model, make_optimizer(c.optimizer, c.seed), cost,
                      control::paper_nmpc_settings(fs.max_generations), &pool);
    SenseAndAvoidSettings sas = fs.sense_and_avoid;
    sas.sensing_seed = Rng::stream(c.seed, 4)(); // the camera's and the reports' noise: the seed's stream 4
    std::optional<ReplanProblem> replan;
    if (fs.replan_model) {
        const PlanningProblem pp = planning_problem(sc, ps);
        replan = ReplanProblem{*fs.replan_model,
                               pp.validity,
                               pp.goal,
                               pp.anytime,
                               plan_limits(*fs.replan_model, ps),
                               &sc.grid,
                               &sc.surface,
                               c.duration_s <= 0.0,
                               c.wind_mps,
                               fs.time_margin_s};
    }
    const ReplanningSenseAndAvoid sup =
        run(ctl, ProgressSupervisor<ReplanningSenseAndAvoid>{ReplanningSenseAndAvoid(
                     SenseAndAvoid(sc.obstacles, std::move(sas), &sc.grid), fs.replan, std::move(replan))});
    out.sa = sup.sense_and_avoid().summary();
    out.replan = sup.summary();
    return out;
}

/// A point on the path `along_m` metres along it (or half way when the path is shorter than
/// twice that): where a mission's default obstacle sits.
inline Vec3 point_along(const planning::Path& path, double along_m)
{
    const auto& d = path.dense();
    double s = 0.0;
    std::size_t k = 0;
    const double want = std::min(along_m, 0.5 * path.length());
    for (; k + 1 < d.size() && s < want; ++k) s += (d[k + 1].position - d[k].position).norm();
    return d[k].position;
}

/// The default static obstacle: on the path, fs.default_obstacle_ahead_m along it (or half way).
inline sensing::Obstacle default_obstacle(const planning::Path& path, const FlightSettings& fs)
{
    return {1, point_along(path, fs.default_obstacle_ahead_m), fs.default_obstacle_radius_m, Vec3::Zero()};
}

/// A mission's verdict. Success ("ok") = the flight ended at the path's end (no time limit, no
/// error, no supervisor stop) inside the goal region (planner tolerances), the clearance above
/// the terrain stayed > 0 (no contact), no obstacle was entered (separation to its surface
/// > 0, no collision flagged by sense & avoid), no announced no-fly volume was entered after its
/// announcement (mission/replanning.hpp), and the plan's promise held: the corridor about
/// the path while tracking (mission/corridor.hpp) and a terrain clearance of at least the planned
/// one minus the corridor's allowance over the whole flight ("corridor_violation" otherwise).
struct Verdict {
    double goal_horizontal_error_m = 0.0, goal_altitude_error_m = 0.0;
    bool goal_reached = false, terrain_ok = false, obstacles_ok = false, no_fly_ok = false;
    bool separation_ok = false; ///< the avoidance's promise kept (SenseAndAvoidSummary::separation_kept)
    bool corridor_ok = false, clearance_promise_ok = false;
    double promised_clearance_m = 0.0; ///< planned clearance minus the allowance
    std::string status; ///< "ok" or what went wrong first (terrain, obstacle, corridor, stop, goal)
};

inline Verdict judge(const FlightOutcome& f, const Scenario& sc, const PlanningSettings& ps,
                     const CorridorSettings& corridor = {})
{
    Verdict v;
    const auto& sum = f.log.summary;
    const Vec3 end = f.log.rows.empty() ? Vec3::Constant(std::nan("")) : f.log.rows.back().position;
    v.goal_horizontal_error_m = (end - sc.goal).head<2>().norm();
    v.goal_altitude_error_m = std::abs(end.z() - sc.goal.z());
    v.goal_reached =
        v.goal_horizontal_error_m <= ps.goal_tolerance_m && v.goal_altitude_error_m <= ps.goal_altitude_tolerance_m;
    v.terrain_ok = sum.min_clearance_m > 0.0;
    v.obstacles_ok = !f.sa.collided && f.sa.min_separation_m > 0.0;
    v.separation_ok = f.sa.separation_kept();
    v.no_fly_ok = f.replan.no_fly_ok();
    v.corridor_ok = sum.corridor.held();
    v.promised_clearance_m = ps.clearance_m - corridor.clearance_allowance_m;
    v.clearance_promise_ok = sum.min_clearance_m >= v.promised_clearance_m;
    if (!v.terrain_ok)
        v.status = "terrain violation";
    else if (!v.obstacles_ok)
        v.status = "obstacle violation";
    else if (!v.separation_ok)
        v.status = "separation_violation";
    else if (!v.no_fly_ok)
        v.status = "no-fly violation";
    else if (!v.corridor_ok || !v.clearance_promise_ok)
        v.status = "corridor_violation";
    else if (sum.stop != StopReason::path_end)
        v.status = "stopped: " + std::string(to_string(sum.stop));
    else if (!v.goal_reached)
        v.status = "goal not reached";
    else
        v.status = "ok";
    return v;
}

} // namespace mms::mission
