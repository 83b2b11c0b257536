// campaign — Monte Carlo reliability of the mission (paper Fig. 1: KA* plan, NMPC of section 5,
// sense & avoid of section 6) under dispersions: N missions, each flying one shared leg of the
// embedded valley's KA* path (planned once) through mission::fly, the same flight the mission
// program makes, with per-mission random
//   - initial position (+-30 m north/east, +-15 m up), heading (+-10 deg), airspeed (+-2 m/s);
//   - one static obstacle on or near the path (35-50 % along the leg, up to 80 m aside);
//   - plant/model mismatch in the plant only: mass, Jx, Jy, Jz (Jxz with them) and every
//     aerodynamic coefficient each scaled by U(0.9, 1.1);
//   - steady wind from a uniform direction and Dryden turbulence by --conditions (MIL-F-8785C at
//     the aircraft's height above the terrain, docs/turbulence.md):
//     calm (none), light (5 m/s, light), moderate (8 m/s, moderate), strong (12 m/s, light).
// Each mission flies the whole default mission path unless --leg-s cuts a leg out of it.
// `--controller l1tecs` flies the same missions with the L1/TECS autopilot (control/l1_tecs.hpp) in
// the same closed loop; it has no sense & avoid, so it needs `--no-obstacle` (the obstacle is still
// drawn, so every other draw is the same, but not flown): the NMPC with `--no-obstacle` flies the
// same flights, which is how the two compare.
// Mission i's draws come only from Rng::stream(--seed, i): results do not depend on --shard or
// --threads. Outputs in --out: campaign.csv (one row per mission) and summary.json (success rate,
// every failure with the one command that replays it). `--replay I` flies mission I alone and
// writes the mission program's outputs (trajectory.csv, events.csv, path*.csv, terrain.csv,
// obstacles.csv, summary.json) for scripts/plot.py. docs/campaign.md: definitions and scaling.
// `--encounters`: the encounter campaign instead of the static obstacle: each mission
// draws 1 to --max-intruders intruders (each meeting the planned path at a CPA time of 40-200 s,
// from any azimuth about the course there, 10-60 m/s, vertical rate +-5 m/s, a miss vector of
// 0-300 m at any angle about the relative velocity: above, below or either side), flies them with
// avoidance and again with avoidance off (the same draws: the unmitigated baseline), and writes
// encounters.csv (one row per intruder) and summary.json (NMAC counts and the risk ratio, loss of
// well clear, the minimum separations, terrain contacts). `--range-source tracked` gives the
// avoidance the camera's bearings and angular sizes through the bearings-only tracker instead of
// the oracle's true relative state (the default, labelled in summary.json);
// `--cooperative-fraction F` makes each intruder cooperative (ADS-B-like reports) with
// probability F.
// Exit codes: 0 done (whatever the success rate), 2 bad input (one line on stderr).
#include <algorithm>
#include <array>
#include <chrono>
#include <cinttypes>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "common/example_main.hpp"
#include "common/mission_config.hpp"
#include "mms/core/random.hpp"
#include "mms/core/thread_pool.hpp"
#include "mms/io.hpp"
#include "mms/mission/trajectory_csv.hpp"
#include "mms/mission/mission_setup.hpp"

namespace {

using namespace mms;
namespace fs = std::filesystem;

struct Options {
    std::string conditions = "calm";
    std::string controller = "nmpc"; ///< nmpc | l1tecs (mission::controller_from_string)
    bool no_obstacle = false;        ///< the drawn obstacle is not flown (l1tecs needs it)
    std::uint64_t seed = 1;
    std::uint64_t missions = 200;
    std::string shard;          ///< "i/n", 1-based; empty: all missions
    std::optional<std::uint64_t> replay;
    std::uint64_t threads = 0;  ///< missions in parallel (0: the hardware's)
    double leg_start_s = 0.0, leg_s = 0.0; ///< 0: to the path's end (the whole mission); docs/campaign.md "Runtime"
    /// NMPC solves per second: the default rate (mission/solve_rate.hpp, 2 Hz); 1 is the paper's;
    /// from 2 Hz the receding weight set (presets.hpp), which held the path under gusts and
    /// mismatch at 10 Hz where 1 Hz falls into a limit cycle (docs/campaign.md, "Results").
    double solve_hz = mission::default_solve_hz;
    std::string out = "out/campaign";
    bool encounters = false;         ///< the encounter campaign instead of the static obstacle
    std::uint64_t max_intruders = 2; ///< intruders per mission: 1 to this many
    /// An encounter flight stops this long after its last drawn CPA (0: at the path's end): the
    /// encounter and the rejoin are over by then, and it halves the campaign's CPU time.
    double tail_s = 60.0;
    std::string protection = "safety-radius"; ///< safety-radius | well-clear (guidance::Protection)
    double well_clear_h_m = guidance::WellClear{}.horizontal_m, well_clear_v_m = guidance::WellClear{}.vertical_m;
    double cpa_offset_max_m = 300.0; ///< --encounters: miss distances U(0, this)
    /// --encounters: a non-cooperative intruder's range and velocity: tracked | oracle (the truth)
    std::string range_source = "oracle";
    double cooperative_fraction = 0.0; ///< --encounters: each intruder cooperative (ADS-B-like) with this probability
    /// The avoidance rules switched off for studies (SenseAndAvoidSettings::judge_along_plan,
    /// terrain_back_to_path): --present-course-only, --no-terrain-back-to-path.
    bool present_course_only = false, no_terrain_back_to_path = false;
};

/// The dispersion ranges (half-widths), recorded in summary.json.
struct Dispersions {
    double position_ne_m = 30.0, position_up_m = 15.0, heading_deg = 10.0, airspeed_mps = 2.0;
    double mismatch = 0.10;                  ///< mass, inertia and aerodynamic coefficients
    double obstacle_along_min = 0.35, obstacle_along_max = 0.50; ///< fraction of the leg's length
    double obstacle_aside_m = 80.0, obstacle_up_m = 20.0;
    double obstacle_radius_min_m = 30.0, obstacle_radius_max_m = 60.0;
};

struct Conditions {
    double wind_mps = 0.0;
    std::string turbulence = "none";
};

Conditions conditions_of(const std::string& name)
{
    if (name == "light") return {5.0, "light"};
    if (name == "moderate") return {8.0, "moderate"};
    if (name == "strong") return {12.0, "light"};
    MMS_CHECK(name == "calm", "--conditions must be calm, light, moderate or strong, got '", name, "'");
    return {};
}

/// The shared leg: the embedded valley's default mission path (start to the centreline's second
/// interior point, 380 s of flight), planned once, cut to [leg_start_s, leg_start_s + leg_s]
/// (leg_s 0: to its end).
struct Leg {
    mission::Scenario scenario; ///< goal = the leg's end
    mission::PlanningSettings planning;
    planning::Path path;
    double plan_wall_s = 0.0;
};

planning::Path cut(const planning::Path& p, double t0, double duration)
{
    if (duration == 0.0) duration = p.duration() - t0;
    MMS_CHECK(t0 >= 0.0 && t0 + duration <= p.duration(), "the leg [", t0, ", ", t0 + duration,
              "] s is not inside the planned path (0 to ", p.duration(), " s)");
    auto inside = [&](const planning::Waypoint& w) { return w.t_s >= t0 - 1e-9 && w.t_s <= t0 + duration + 1e-9; };
    std::vector<planning::Waypoint> dense, wps;
    for (const auto& w : p.dense())
        if (inside(w)) dense.push_back(w);
    MMS_CHECK(dense.size() >= 2, "the leg holds fewer than 2 path samples");
    wps.push_back(dense.front());
    for (const auto& w : p.waypoints())
        if (w.t_s > dense.front().t_s && w.t_s < dense.back().t_s) wps.push_back(w);
    wps.push_back(dense.back());
    const double shift = dense.front().t_s;
    for (auto* v : {&dense, &wps})
        for (auto& w : *v) w.t_s -= shift;
    return planning::Path(std::move(wps), std::move(dense));
}

Leg make_leg(const Options& o)
{
    Leg leg;
    auto v = terrain::make_synthetic_valley();
    auto& sc = leg.scenario;
    // The valley is its own source: plans and flights are measured on the grid itself.
    mission::set_terrain(sc, terrain::planning_terrain_from_grid(
                                 std::move(v.grid), "embedded synthetic valley (make_synthetic_valley defaults)"));
    sc.start = v.start;
    const Vec3 mid = v.centreline.size() > 2 ? v.centreline[2] : v.exit;
    sc.goal =
        Vec3(mid.x(), mid.y(), sc.grid.elevation(mid.x(), mid.y()) + terrain::SyntheticValleyParams{}.start_agl_m);
    const Vec3 d = v.centreline[1] - v.centreline[0];
    sc.start_heading = std::atan2(d.y(), d.x());
    const auto t0 = std::chrono::steady_clock::now();
    const auto r = mission::plan(sc, leg.planning);
    leg.plan_wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    MMS_CHECK(r.status == planning::PlanStatus::found,
              "internal: the valley's path was not found: ", planning::to_string(r.status));
    leg.path = cut(r.path, o.leg_start_s, o.leg_s);
    sc.start = leg.path.dense().front().position;
    sc.goal = leg.path.dense().back().position;
    return leg;
}

/// Everything drawn for one mission (a pure function of campaign seed and index).
struct Draw {
    std::uint64_t seed = 0; ///< the flight's: optimizer and turbulence streams
    mission::InitialOffset offset;
    double wind_from_deg = 0.0;
    double mass_scale = 1.0;
    std::array<double, 3> inertia_scale{1.0, 1.0, 1.0};
    std::vector<double> aero_scale;
    sensing::Obstacle obstacle;
};

using Coeff = double dynamics::AeroCoefficients::*;
using A = dynamics::AeroCoefficients;
constexpr std::array<Coeff, 31> aero_fields{
    &A::lift0,     &A::lift_alpha, &A::lift_de, &A::lift_alphadot, &A::lift_q,    &A::drag_min,       &A::lift_min_drag,
    &A::drag_de,   &A::drag_da,    &A::drag_dr, &A::drag_q,        &A::side_beta, &A::side_da,        &A::side_dr,
    &A::side_p,    &A::side_r,     &A::pitch0,  &A::pitch_alpha,   &A::pitch_de,  &A::pitch_alphadot, &A::pitch_q,
    &A::roll_beta, &A::roll_da,    &A::roll_dr, &A::roll_p,        &A::roll_r,    &A::yaw_beta,       &A::yaw_da,
    &A::yaw_dr,    &A::yaw_p,      &A::yaw_r};
static_assert(sizeof(A) == aero_fields.size() * sizeof(double), "aero_fields must list every coefficient");

Draw draw(std::uint64_t campaign_seed, std::uint64_t i, const planning::Path& path, const Dispersions& d)
{
    Rng rng = Rng::stream(campaign_seed, i);
    Draw w;
    w.seed = rng();
    auto sym = [&](double half) { return rng.uniform(-half, half); };
    w.offset.position_m = Vec3(sym(d.position_ne_m), sym(d.position_ne_m), sym(d.position_up_m));
    w.offset.heading_rad = deg_to_rad(sym(d.heading_deg));
    w.offset.airspeed_mps = sym(d.airspeed_mps);
    w.wind_from_deg = rng.uniform(0.0, 360.0);
    w.mass_scale = 1.0 + sym(d.mismatch);
    for (auto& k : w.inertia_scale) k = 1.0 + sym(d.mismatch);
    for (std::size_t k = 0; k < aero_fields.size(); ++k) w.aero_scale.push_back(1.0 + sym(d.mismatch));
    // The obstacle: a point of the path, moved sideways (horizontal normal to the course) and up.
    const double along = rng.uniform(d.obstacle_along_min, d.obstacle_along_max) * path.length();
    const Vec3 on = mission::point_along(path, along);
    const double chi = path.sample(path.duration() * along / path.length()).chi;
    const Vec3 side(-std::sin(chi), std::cos(chi), 0.0);
    w.obstacle.id = 1;
    w.obstacle.position_m = on + sym(d.obstacle_aside_m) * side + Vec3(0.0, 0.0, sym(d.obstacle_up_m));
    w.obstacle.radius_m = rng.uniform(d.obstacle_radius_min_m, d.obstacle_radius_max_m);
    return w;
}

/// The plant of a mission: the Aerosonde with the drawn mass, inertia and aerodynamic scales
/// (the controller keeps the nominal model).
dynamics::Aerosonde mismatched_plant(const Draw& w)
{
    auto a = dynamics::aerosim_aerosonde_airframe();
    const auto& k = w.inertia_scale;
    for (auto* m : {&a.empty, &a.gross}) {
        m->mass *= w.mass_scale;
        m->jx *= k[0];
        m->jy *= k[1];
        m->jz *= k[2];
        m->jxz *= std::sqrt(k[0] * k[2]); // keeps Jx Jz - Jxz^2 > 0 (scaled by k0 k2)
    }
    for (std::size_t i = 0; i < aero_fields.size(); ++i) a.aero.*aero_fields[i] *= w.aero_scale[i];
    return dynamics::Aerosonde(a, dynamics::PistonPropeller());
}

/// One mission's row of campaign.csv.
struct Row {
    std::uint64_t mission = 0, seed = 0;
    std::string outcome;
    double rms_m = 0, p95_m = 0, max_m = 0, min_clearance_m = 0, min_obstacle_m = 0;
    double solve_p50_ms = 0, solve_p99_ms = 0, wall_s = 0;
    double corridor_h_m = 0, corridor_v_m = 0; ///< the corridor's largest offsets while tracking
    int corridor_exits = 0;
    Draw draw;
};

struct Flown {
    mission::Scenario scenario;
    mission::FlightOutcome flight;
    Row row;
};

/// p-th quantile (nearest rank) of the 3-D tracking error over the logged rows after settle_s.
double error_quantile(const mission::FlightLog& log, double p)
{
    std::vector<double> e;
    for (const auto& r : log.rows)
        if (r.t_s >= log.summary.settle_s) e.push_back(r.error().norm());
    if (e.empty()) return std::nan("");
    std::sort(e.begin(), e.end());
    const auto k = static_cast<std::size_t>(std::ceil(p * static_cast<double>(e.size())));
    return e[std::min(e.size() - 1, k == 0 ? 0 : k - 1)];
}

/// Mission i of draw w flown among `obstacles` with the sense & avoid settings `sa` for at most
/// duration_s (0: the flight's default limit).
Flown fly_draw(const Leg& leg, const Options& o, std::uint64_t i, const Draw& w,
               std::vector<sensing::Obstacle> obstacles, const mission::SenseAndAvoidSettings& sa, double duration_s)
{
    Flown f;
    f.row.mission = i;
    f.row.draw = w;
    f.row.seed = w.seed;
    f.scenario = leg.scenario;
    f.scenario.obstacles = std::move(obstacles);
    const Conditions cond = conditions_of(o.conditions);
    mission::FlightConditions c;
    c.duration_s = duration_s;
    c.seed = w.seed;
    c.wind_mps = cond.wind_mps;
    c.wind_from_deg = w.wind_from_deg;
    c.turbulence = cond.turbulence;
    c.controller = mission::controller_from_string(o.controller);
    c.threads = 1; // missions run in parallel, each on one thread (results do not depend on it)
    c.offset = w.offset;
    const auto plant = mismatched_plant(w);
    mission::FlightSettings fs;
    fs.solve_hz = o.solve_hz;
    fs.sense_and_avoid = sa;
    try {
        f.flight = mission::fly(f.scenario, leg.path, c, fs, leg.planning, &plant);
        f.row.outcome = mission::judge(f.flight, f.scenario, leg.planning).status;
    } catch (const Error& e) {
        f.row.outcome = std::string("error: ") + e.what();
    }
    const auto& s = f.flight.log.summary;
    f.row.rms_m = s.rms_3d_m;
    f.row.p95_m = error_quantile(f.flight.log, 0.95);
    f.row.max_m = s.max_3d_m;
    f.row.min_clearance_m = s.min_clearance_m;
    f.row.min_obstacle_m = f.flight.sa.min_separation_m;
    f.row.solve_p50_ms = s.solve_ms_p50;
    f.row.solve_p99_ms = s.solve_ms_p99;
    f.row.wall_s = f.flight.wall_s;
    f.row.corridor_h_m = s.corridor.max_horizontal_m;
    f.row.corridor_v_m = s.corridor.max_vertical_m;
    f.row.corridor_exits = s.corridor.exits;
    return f;
}

Flown fly_one(const Leg& leg, const Options& o, std::uint64_t i, const Dispersions& d)
{
    const Draw w = draw(o.seed, i, leg.path, d);
    std::vector<sensing::Obstacle> obstacles;
    if (!o.no_obstacle) obstacles.push_back(w.obstacle);
    return fly_draw(leg, o, i, w, std::move(obstacles), {}, 0.0);
}

// ---------------------------------------------------------------------------------------------
// Outputs. campaign.csv is written by hand (seeds are 64-bit integers; fixed decimals), and
// summary.json is built from the rows' text exactly as scripts/campaign_merge.py builds it, so a
// merge of shards equals a single run byte for byte (the wall-clock columns aside).

const char* csv_header = "mission,seed,conditions,outcome,tracking_rms_m,tracking_p95_m,tracking_max_m,"
                         "min_clearance_m,min_obstacle_distance_m,solve_ms_p50,solve_ms_p99,wall_s,wind_from_deg,"
                         "offset_north_m,offset_east_m,offset_up_m,offset_heading_deg,offset_airspeed_mps,"
                         "mass_scale,obstacle_x_m,obstacle_y_m,obstacle_z_m,obstacle_radius_m,"
                         "corridor_max_horizontal_m,corridor_max_vertical_m,corridor_exits,controller,obstacle_flown";

std::string fixed(double v, int decimals)
{
    if (!std::isfinite(v)) return std::isnan(v) ? "nan" : (v > 0 ? "inf" : "-inf");
    char b[64];
    std::snprintf(b, sizeof b, "%.*f", decimals, v);
    return b;
}

std::string csv_line(const Row& r, const Options& o)
{
    const auto& w = r.draw;
    std::string outcome = r.outcome;
    std::replace(outcome.begin(), outcome.end(), ',', ';'); // one CSV field, no quoting needed
    std::replace(outcome.begin(), outcome.end(), '\n', ' ');
    std::ostringstream s;
    s << r.mission << ',' << r.seed << ',' << o.conditions << ',' << outcome << ',' << fixed(r.rms_m, 3) << ','
      << fixed(r.p95_m, 3) << ',' << fixed(r.max_m, 3) << ',' << fixed(r.min_clearance_m, 3) << ','
      << fixed(r.min_obstacle_m, 3) << ',' << fixed(r.solve_p50_ms, 3) << ',' << fixed(r.solve_p99_ms, 3) << ','
      << fixed(r.wall_s, 3) << ',' << fixed(w.wind_from_deg, 3) << ',' << fixed(w.offset.position_m.x(), 3) << ','
      << fixed(w.offset.position_m.y(), 3) << ',' << fixed(w.offset.position_m.z(), 3) << ','
      << fixed(rad_to_deg(w.offset.heading_rad), 3) << ',' << fixed(w.offset.airspeed_mps, 3) << ','
      << fixed(w.mass_scale, 4) << ',' << fixed(w.obstacle.position_m.x(), 3) << ','
      << fixed(w.obstacle.position_m.y(), 3) << ',' << fixed(w.obstacle.position_m.z(), 3) << ','
      << fixed(w.obstacle.radius_m, 3) << ',' << fixed(r.corridor_h_m, 3) << ',' << fixed(r.corridor_v_m, 3) << ','
      << r.corridor_exits << ',' << o.controller << ',' << (o.no_obstacle ? 0 : 1);
    return s.str();
}

/// The replay command of mission i (relative to the build's examples directory).
std::string replay_command(const Options& o, std::uint64_t i)
{
    std::ostringstream s;
    s << "campaign --conditions " << o.conditions << " --seed " << o.seed << " --leg-start-s "
      << fixed(o.leg_start_s, 1) << " --leg-s " << fixed(o.leg_s, 1) << " --solve-hz " << fixed(o.solve_hz, 1)
      << " --controller " << o.controller << (o.no_obstacle ? " --no-obstacle" : "") << " --replay " << i
      << " --out out/campaign-replay/" << o.conditions << "-" << i;
    return s.str();
}

/// summary.json from the CSV lines (header excluded), the same computation as campaign_merge.py.
io::Json summary_from_lines(const std::vector<std::string>& lines, const Options& o, const std::string& shard)
{
    io::Json failures = io::Json::array(), outcomes = io::Json::object();
    std::vector<double> rms;
    std::size_t ok = 0;
    io::Json worst = nullptr;
    double worst_max = -1.0;
    for (const auto& line : lines) {
        std::vector<std::string> f;
        std::stringstream ss(line);
        for (std::string item; std::getline(ss, item, ',');) f.push_back(item);
        const std::uint64_t mission = std::stoull(f[0]);
        const std::string& outcome = f[3];
        outcomes[outcome] = outcomes.value(outcome, 0) + 1;
        if (outcome == "ok")
            ++ok;
        else
            failures.push_back({{"mission", mission},
                                {"seed", std::stoull(f[1])},
                                {"outcome", outcome},
                                {"replay", replay_command(o, mission)}});
        const double r = std::strtod(f[4].c_str(), nullptr), mx = std::strtod(f[6].c_str(), nullptr);
        if (std::isfinite(r)) rms.push_back(r);
        if (std::isfinite(mx) && mx > worst_max) {
            worst_max = mx;
            worst = {{"mission", mission},
                     {"outcome", outcome},
                     {"tracking_max_m", mx},
                     {"min_clearance_m", std::strtod(f[7].c_str(), nullptr)},
                     {"min_obstacle_distance_m", std::strtod(f[8].c_str(), nullptr)},
                     {"replay", replay_command(o, mission)}};
        }
    }
    std::sort(rms.begin(), rms.end());
    auto rank = [&](double p) {
        if (rms.empty()) return io::Json(nullptr);
        const auto k = static_cast<std::size_t>(std::ceil(p * static_cast<double>(rms.size())));
        return io::Json(rms[std::min(rms.size() - 1, k == 0 ? 0 : k - 1)]);
    };
    const std::size_t n = lines.size();
    return {{"program", "campaign"},
            {"conditions", o.conditions},
            {"controller", o.controller},
            {"obstacle", !o.no_obstacle},
            {"campaign_seed", o.seed},
            {"missions", o.missions},
            {"shard", shard.empty() ? io::Json(nullptr) : io::Json(shard)},
            {"flown", n},
            {"succeeded", ok},
            {"success_rate", n ? io::Json(static_cast<double>(ok) / static_cast<double>(n)) : io::Json(nullptr)},
            {"outcomes", outcomes},
            {"failures", failures},
            {"worst_tracking", worst},
            {"tracking_rms_m", {{"p50", rank(0.5)}, {"p95", rank(0.95)}, {"max", rank(1.0)}}},
            {"leg", {{"start_s", o.leg_start_s}, {"duration_s", o.leg_s}}}, // duration 0: to the path's end
            {"solve_hz", o.solve_hz},
            {"success_definition", "mission::judge's ok: the flight ends at the path's end (no time limit, error or "
                                   "supervisor stop) inside the goal region (300 m horizontal, 150 m vertical), with "
                                   "terrain clearance > 0 throughout, no obstacle entered, no obstacle's surface "
                                   "nearer than the safety radius (the avoidance's promise), and the corridor held "
                                   "(while tracking within 30 m horizontally and 20 m vertically of the path, "
                                   "clearance never below the planned one minus 50 m)"},
            {"terrain", "the embedded synthetic valley: its grid is its own source, so min_clearance_m is on the "
                        "terrain the planner searched and the aircraft flies over"}};
}

/// Writes campaign.csv and summary.json (summary last) through temporary names.
/// A shard's outputs through one staging folder (io/output_folder.hpp): the table `csv_name`, then
/// summary.json (what campaign_merge.py takes for a finished shard), so an interrupted shard leaves
/// neither half a table nor a summary without one.
void write_shard_outputs(const fs::path& dir, const std::string& csv_name, const char* header,
                         const std::vector<std::string>& lines, const io::Json& summary)
{
    io::StagedOutputFolder out(dir);
    {
        std::ofstream csv(out.file(csv_name), std::ios::binary);
        csv << header << '\n';
        for (const auto& l : lines) csv << l << '\n';
        MMS_CHECK(csv.good(), "cannot write ", (dir / csv_name).string());
    }
    io::write_json(out.file("summary.json"), summary);
    out.commit();
}

void write_campaign(const fs::path& dir, const std::vector<Row>& rows, const Options& o)
{
    std::vector<std::string> lines;
    for (const auto& r : rows) lines.push_back(csv_line(r, o));
    write_shard_outputs(dir, "campaign.csv", csv_header, lines, summary_from_lines(lines, o, o.shard));
}

/// --shard "i/n" into the [begin, end) of the missions (contiguous slices, 1-based i).
std::pair<std::uint64_t, std::uint64_t> shard_range(const Options& o)
{
    if (o.shard.empty()) return {0, o.missions};
    unsigned long long i = 0, n = 0;
    char extra = 0;
    const int got = std::sscanf(o.shard.c_str(), "%llu/%llu%c", &i, &n, &extra);
    MMS_CHECK(got == 2 && o.shard.find('-') == std::string::npos && n >= 1 && i >= 1 && i <= n,
              "--shard must be i/n with 1 <= i <= n, got '", o.shard, "'");
    return {o.missions * (i - 1) / n, o.missions * i / n};
}

int run_campaign(const Options& o)
{
    const auto t0 = std::chrono::steady_clock::now();
    // Plain variables, not a structured binding: clang 14 refuses to capture a binding in a lambda.
    const auto range = shard_range(o);
    const std::uint64_t begin = range.first, end = range.second;
    const Leg leg = make_leg(o);
    const Dispersions d;
    std::vector<Row> rows(end - begin);
    ThreadPool pool(static_cast<std::size_t>(o.threads));
    pool.parallel_for(rows.size(), [&](std::size_t k, std::size_t) { rows[k] = fly_one(leg, o, begin + k, d).row; });
    write_campaign(o.out, rows, o);
    const auto ok = std::count_if(rows.begin(), rows.end(), [](const Row& r) { return r.outcome == "ok"; });
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::printf("campaign: %s, %s%s: %lld/%zu missions succeeded (missions %" PRIu64 "-%" PRIu64 " of %" PRIu64
                ", leg %.0f s, plan %.1f s, wall %.1f s on %zu threads); wrote %s\n",
                o.conditions.c_str(), o.controller.c_str(), o.no_obstacle ? ", no obstacle" : "",
                static_cast<long long>(ok), rows.size(), begin, end == 0 ? 0 : end - 1, o.missions, leg.path.duration(),
                leg.plan_wall_s, wall, pool.size(), o.out.c_str());
    return examples::exit_ok;
}

/// A replayed mission's files in the mission program's layout (for scripts/plot.py), staged in `out`
/// (summary.json is the caller's, then commit()).
void write_flight_files(io::StagedOutputFolder& out, const Leg& leg, const Flown& f)
{
    std::vector<io::ObstacleRecord> obs;
    for (const auto& b : f.scenario.obstacles) obs.push_back({b.id, b.position_m, b.radius_m, b.velocity_mps});
    io::write_path_csv(out.file("path.csv"), leg.path);
    io::write_path_csv(out.file("path_dense.csv"), leg.path, std::nullopt, true);
    io::write_terrain_csv(out.file("terrain.csv"), leg.scenario.grid);
    io::write_obstacles_csv(out.file("obstacles.csv"), obs);
    mission::write_trajectory_csv(out.file("trajectory.csv"), f.flight.log);
    mission::write_events_csv(out.file("events.csv"), f.flight.log.events);
}

/// --replay I: mission I alone, with the mission program's outputs (for scripts/plot.py).
int run_replay(const Options& o)
{
    const Leg leg = make_leg(o);
    const Flown f = fly_one(leg, o, *o.replay, Dispersions{});
    io::StagedOutputFolder out(o.out);
    write_flight_files(out, leg, f);
    const fs::path& dir = out.dir();
    Options one = o;
    one.missions = 1;
    io::Json j = summary_from_lines({csv_line(f.row, o)}, one, "");
    j["program"] = "campaign --replay";
    j["status"] = f.row.outcome;
    j["row"] = csv_line(f.row, o);
    j["flight"] = mission::to_json(f.flight.log.summary);
    j["avoidance"] = {{"min_separation_m", io::number(f.flight.sa.min_separation_m)},
                      {"collided", f.flight.sa.collided},
                      {"first_detection_t_s", io::number(f.flight.sa.first_detection_t_s)},
                      {"avoid_start_t_s", io::number(f.flight.sa.avoid_start_t_s)},
                      {"tracking_again_t_s", io::number(f.flight.sa.tracking_again_t_s)}};
    io::write_json(out.file("summary.json"), j);
    out.commit();
    std::printf("campaign: replay of mission %" PRIu64 " (%s): %s, RMS %.1f m, max %.1f m, min clearance %.0f m, "
                "%s; wrote %s\n",
                *o.replay, o.conditions.c_str(), f.row.outcome.c_str(), f.row.rms_m, f.row.max_m, f.row.min_clearance_m,
                examples::obstacle_passed(f.row.min_obstacle_m).c_str(), dir.string().c_str());
    std::printf("%s\n%s\n", csv_header, csv_line(f.row, o).c_str());
    return examples::exit_ok;
}

// ---------------------------------------------------------------------------------------------
// The encounter campaign (--encounters): intruders drawn against the planned path, each mission
// flown with avoidance and without it.

/// The encounter draw ranges, recorded in summary.json.
struct EncounterDispersions {
    double cpa_time_min_s = 40.0, cpa_time_max_s = 200.0; ///< clipped to [0.3, 0.9] of a shorter leg
    double speed_min_mps = 10.0, speed_max_mps = 60.0;     ///< horizontal
    double vertical_rate_mps = 5.0;                        ///< +-, climbing or descending
    double cpa_offset_max_m = 300.0;                       ///< the miss distance at the drawn CPA
    double intruder_radius_m = 5.0;                        ///< its size: inside it is a collision
};

/// One drawn intruder and where it meets the plan.
struct IntruderDraw {
    double cpa_time_s = 0.0, cpa_offset_m = 0.0, speed_mps = 0.0, bearing_deg = 0.0, vertical_rate_mps = 0.0;
    double miss_angle_deg = 0.0; ///< of the miss vector about the relative velocity (0: horizontal, 90: above)
    std::string phase;           ///< of the path at the CPA: straight | turn | climb | descent, +"-low" near terrain
    sensing::Obstacle obstacle;
};

/// What the path does at t: turning (course rate > 1 deg/s), climbing or descending (> 0.5 deg),
/// or straight and level; "-low" when the planned clearance there is under 150 m.
std::string path_phase(const planning::Path& path, const terrain::ElevationGrid& grid, double t)
{
    const double dt = 2.0, t0 = std::max(0.0, t - dt), t1 = std::min(path.duration(), t + dt);
    const auto a = path.sample(t0), b = path.sample(t1), m = path.sample(t);
    const double rate = std::abs(angle_diff(b.chi, a.chi)) / std::max(t1 - t0, 1e-9);
    std::string p = rate > deg_to_rad(1.0)       ? "turn"
                    : m.gamma > deg_to_rad(0.5)  ? "climb"
                    : m.gamma < -deg_to_rad(0.5) ? "descent"
                                                 : "straight";
    if (grid.contains(m.position.x(), m.position.y()) && grid.clearance(m.position) < 150.0) p += "-low";
    return p;
}

/// The intruders of mission w (their own stream of the flight's seed, 3: streams 1 and 2 are the
/// optimizer's and the turbulence's), ids 1..n.
std::vector<IntruderDraw> draw_intruders(const Draw& w, const Options& o, const Leg& leg, const EncounterDispersions& e)
{
    Rng rng = Rng::stream(w.seed, 3);
    const auto n = 1 + static_cast<std::uint64_t>(rng.uniform() * static_cast<double>(o.max_intruders));
    const double dur = leg.path.duration();
    const double t_lo = std::min(e.cpa_time_min_s, 0.3 * dur), t_hi = std::min(e.cpa_time_max_s, 0.9 * dur);
    std::vector<IntruderDraw> out;
    for (std::uint64_t k = 0; k < std::min<std::uint64_t>(n, o.max_intruders); ++k) {
        IntruderDraw d;
        d.cpa_time_s = rng.uniform(t_lo, t_hi);
        d.bearing_deg = rng.uniform(0.0, 360.0);
        d.speed_mps = rng.uniform(e.speed_min_mps, e.speed_max_mps);
        d.vertical_rate_mps = rng.uniform(-e.vertical_rate_mps, e.vertical_rate_mps);
        d.cpa_offset_m = rng.uniform(0.0, e.cpa_offset_max_m);
        d.miss_angle_deg = rng.uniform(0.0, 360.0);
        const planning::Waypoint at = leg.path.sample(d.cpa_time_s);
        d.phase = path_phase(leg.path, leg.scenario.grid, d.cpa_time_s);
        // It comes from azimuth `bearing` about the course at the CPA (0: head-on, 180: from behind).
        const double from = at.chi + deg_to_rad(d.bearing_deg);
        const Vec3 v(-d.speed_mps * std::cos(from), -d.speed_mps * std::sin(from), d.vertical_rate_mps);
        const Vec3 own = at.speed * Vec3(std::cos(at.chi) * std::cos(at.gamma), std::sin(at.chi) * std::cos(at.gamma),
                                         std::sin(at.gamma));
        const Vec3 rel = v - own; // local frame, z up
        const Vec3 e1 = rel.cross(Vec3::UnitZ()).normalized(); // horizontal, across the relative velocity
        const Vec3 e2 = rel.normalized().cross(e1);             // the other axis normal to it (up-ish)
        const double a = deg_to_rad(d.miss_angle_deg);
        const Vec3 miss = d.cpa_offset_m * (std::cos(a) * e1 + std::sin(a) * e2);
        d.obstacle.id = static_cast<int>(k + 1);
        d.obstacle.radius_m = e.intruder_radius_m;
        d.obstacle.velocity_mps = v;
        d.obstacle.position_m = at.position + miss - d.cpa_time_s * v;
        // Its own stream (5): the geometry's draws are those of a campaign without cooperative traffic.
        d.obstacle.cooperative = Rng::stream(w.seed, 5 + k).uniform() < o.cooperative_fraction;
        out.push_back(d);
    }
    return out;
}

/// One arm (with or without avoidance) of a flown encounter mission.
struct Arm {
    std::string outcome; ///< ok | collision | terrain | error: ...
    std::vector<mission::EncounterRecord> encounters;
    std::vector<mission::SensingRecord> sensing; ///< per intruder: when the solves first had it
    double min_clearance_m = 0.0;
    bool terrain_contact = false;
    double wall_s = 0.0;
};

struct EncounterMission {
    std::uint64_t mission = 0, seed = 0;
    std::vector<IntruderDraw> intruders;
    Arm avoid, off;
};

mission::SenseAndAvoidSettings encounter_sense_and_avoid(const Options& o, bool steer)
{
    mission::SenseAndAvoidSettings sa;
    sa.steer = steer;
    sa.modes.protection =
        o.protection == "well-clear" ? guidance::Protection::well_clear : guidance::Protection::safety_radius;
    sa.modes.well_clear = {o.well_clear_h_m, o.well_clear_v_m};
    sa.encounter.well_clear = sa.modes.well_clear;
    sa.range.source = mission::range_source_from_string(o.range_source);
    sa.judge_along_plan = !o.present_course_only;
    sa.terrain_back_to_path = !o.no_terrain_back_to_path;
    return sa;
}

Arm fly_arm(const Leg& leg, const Options& o, std::uint64_t i, const Draw& w, const std::vector<IntruderDraw>& in,
            bool steer, Flown* keep = nullptr)
{
    std::vector<sensing::Obstacle> obs;
    double last = 0.0;
    for (const auto& d : in) {
        obs.push_back(d.obstacle);
        last = std::max(last, d.cpa_time_s);
    }
    const double limit = mission::default_time_limit_s(leg.path, conditions_of(o.conditions).wind_mps,
                                                       mission::FlightSettings{}.time_margin_s);
    const double duration = o.tail_s > 0.0 ? std::min(last + o.tail_s, limit) : 0.0;
    Flown f = fly_draw(leg, o, i, w, obs, encounter_sense_and_avoid(o, steer), duration);
    Arm a;
    a.encounters = f.flight.sa.encounters;
    a.sensing = f.flight.sa.sensing;
    a.min_clearance_m = f.row.min_clearance_m;
    a.terrain_contact = f.flight.log.summary.stop == mission::StopReason::terrain || !(f.row.min_clearance_m > 0.0);
    a.wall_s = f.row.wall_s;
    a.outcome = f.row.outcome.rfind("error", 0) == 0 ? f.row.outcome
                : f.flight.sa.collided               ? "collision"
                : a.terrain_contact                  ? "terrain"
                                                     : "ok";
    a.encounters.resize(in.size()); // an error before the first step leaves none: empty records
    a.sensing.resize(in.size());
    if (keep) *keep = std::move(f);
    return a;
}

EncounterMission fly_encounters(const Leg& leg, const Options& o, std::uint64_t i, Flown* keep = nullptr)
{
    EncounterMission m;
    m.mission = i;
    const Draw w = draw(o.seed, i, leg.path, Dispersions{});
    m.seed = w.seed;
    EncounterDispersions e;
    e.cpa_offset_max_m = o.cpa_offset_max_m;
    m.intruders = draw_intruders(w, o, leg, e);
    m.avoid = fly_arm(leg, o, i, w, m.intruders, true, keep);
    m.off = fly_arm(leg, o, i, w, m.intruders, false);
    return m;
}

const char* encounter_csv_header =
    "mission,intruder,seed,intruders,cpa_time_s,cpa_offset_m,speed_mps,bearing_deg,vertical_rate_mps,miss_angle_deg,"
    "phase,avoid_outcome,avoid_min_range_m,avoid_horizontal_at_min_m,avoid_vertical_at_min_m,avoid_nmac,avoid_lowc,"
    "avoid_lowc_s,avoid_min_clearance_m,avoid_terrain_contact,off_outcome,off_min_range_m,off_horizontal_at_min_m,"
    "off_vertical_at_min_m,off_nmac,off_lowc,off_lowc_s,off_min_clearance_m,off_terrain_contact,cooperative,"
    "first_estimate_t_s,first_estimate_range_m,off_nmac_entry_t_s,warning_s,wall_s";

/// The warning the sensor gave: from the first estimate the solves had of the intruder (with
/// avoidance) to the unmitigated flight's entry into the NMAC volume; NaN when the unmitigated
/// flight had no NMAC or the intruder was never estimated. Negative: first seen inside the volume.
double warning_s(const EncounterMission& m, std::size_t k)
{
    return m.off.encounters[k].nmac_entry_t_s - m.avoid.sensing[k].first_estimate_t_s;
}

/// The rows of one mission, one per intruder (the mission's outcomes repeated on each).
std::vector<std::string> encounter_lines(const EncounterMission& m)
{
    const auto clean = [](std::string t) {
        std::replace(t.begin(), t.end(), ',', ';');
        std::replace(t.begin(), t.end(), '\n', ' ');
        return t;
    };
    const auto arm = [&](std::ostringstream& s, const Arm& a, std::size_t k) {
        const auto& e = a.encounters[k];
        s << clean(a.outcome) << ',' << fixed(e.min_range_m, 3) << ',' << fixed(e.horizontal_at_min_m, 3) << ','
          << fixed(e.vertical_at_min_m, 3) << ',' << int(e.nmac) << ',' << int(e.lost_well_clear) << ','
          << fixed(e.well_clear_loss_s, 3) << ',' << fixed(a.min_clearance_m, 3) << ',' << int(a.terrain_contact)
          << ',';
    };
    std::vector<std::string> lines;
    for (std::size_t k = 0; k < m.intruders.size(); ++k) {
        const IntruderDraw& d = m.intruders[k];
        std::ostringstream s;
        s << m.mission << ',' << (k + 1) << ',' << m.seed << ',' << m.intruders.size() << ',' << fixed(d.cpa_time_s, 3)
          << ',' << fixed(d.cpa_offset_m, 3) << ',' << fixed(d.speed_mps, 3) << ',' << fixed(d.bearing_deg, 3) << ','
          << fixed(d.vertical_rate_mps, 3) << ',' << fixed(d.miss_angle_deg, 3) << ',' << d.phase << ',';
        arm(s, m.avoid, k);
        arm(s, m.off, k);
        const mission::SensingRecord& seen = m.avoid.sensing[k];
        s << (d.obstacle.cooperative ? 1 : 0) << ',' << fixed(seen.first_estimate_t_s, 3) << ','
          << fixed(seen.first_estimate_range_m, 3) << ',' << fixed(m.off.encounters[k].nmac_entry_t_s, 3) << ','
          << fixed(warning_s(m, k), 3) << ',' << fixed(m.avoid.wall_s + m.off.wall_s, 3);
        lines.push_back(s.str());
    }
    return lines;
}

std::string encounter_replay_command(const Options& o, std::uint64_t i)
{
    std::ostringstream s;
    s << "campaign --encounters --max-intruders " << o.max_intruders << " --tail-s " << fixed(o.tail_s, 1)
      << " --protection " << o.protection << " --well-clear-h-m " << fixed(o.well_clear_h_m, 2) << " --well-clear-v-m "
      << fixed(o.well_clear_v_m, 2) << " --cpa-offset-max-m " << fixed(o.cpa_offset_max_m, 1) << " --range-source "
      << o.range_source << " --cooperative-fraction " << fixed(o.cooperative_fraction, 3) << " --conditions "
      << o.conditions << " --seed " << o.seed << " --leg-start-s " << fixed(o.leg_start_s, 1) << " --leg-s "
      << fixed(o.leg_s, 1) << " --solve-hz " << fixed(o.solve_hz, 1)
      << (o.present_course_only ? " --present-course-only" : "")
      << (o.no_terrain_back_to_path ? " --no-terrain-back-to-path" : "") << " --replay " << i
      << " --out out/encounter-replay/" << i;
    return s.str();
}

/// summary.json of encounter rows (header excluded): the same computation as campaign_merge.py's
/// encounter_summary, from the rows' text.
io::Json encounter_summary_from_lines(const std::vector<std::string>& lines, const Options& o, const std::string& shard)
{
    // Columns: 0 mission, 1 intruder, 5 cpa_offset_m, 11 avoid_outcome, 12 avoid_min_range_m, 15 avoid_nmac,
    // 16 avoid_lowc, 19 avoid_terrain_contact, 20 off_outcome (+9 for each avoid_ column), 31
    // first_estimate_range_m, 33 warning_s.
    struct Side {
        std::size_t nmac = 0, lowc = 0, collisions = 0, terrain = 0, errors = 0;
        std::vector<double> min_range;
        io::Json nmac_rows = io::Json::array();
    } sides[2];
    std::size_t missions = 0, encounters = 0, offset0_nmac_off = 0, offset0 = 0;
    // The unmitigated NMACs by the warning the sensor gave (warning_s), and how many of each bin
    // stayed NMACs with avoidance: what avoidance can do given its sensor's warning.
    const std::array<double, 6> warning_edges{-std::numeric_limits<double>::infinity(), 2.0, 5.0, 10.0, 20.0, 40.0};
    std::array<std::size_t, 6> warned_off{}, warned_with{};
    std::size_t unseen_off = 0, unseen_with = 0, induced = 0;
    for (const auto& line : lines) {
        std::vector<std::string> f;
        std::stringstream ss(line);
        for (std::string item; std::getline(ss, item, ',');) f.push_back(item);
        const std::uint64_t mission = std::stoull(f[0]);
        const bool first = f[1] == "1";
        ++encounters;
        if (first) ++missions;
        for (int a = 0; a < 2; ++a) {
            const std::size_t b = 11 + 9 * static_cast<std::size_t>(a);
            Side& sd = sides[a];
            const double r = std::strtod(f[b + 1].c_str(), nullptr);
            if (std::isfinite(r)) sd.min_range.push_back(r);
            if (f[b + 4] == "1") {
                ++sd.nmac;
                if (a == 0)
                    sd.nmac_rows.push_back({{"mission", mission},
                                            {"intruder", std::stoull(f[1])},
                                            {"min_range_m", r},
                                            {"first_estimate_range_m", io::number(std::strtod(f[31].c_str(), nullptr))},
                                            {"warning_s", io::number(std::strtod(f[33].c_str(), nullptr))},
                                            {"replay", encounter_replay_command(o, mission)}});
            }
            if (f[b + 5] == "1") ++sd.lowc;
            if (first) {
                if (f[b] == "collision") ++sd.collisions;
                if (f[b + 8] == "1") ++sd.terrain;
                if (f[b].rfind("error", 0) == 0) ++sd.errors;
            }
        }
        const bool nmac_with = f[15] == "1", nmac_off = f[24] == "1";
        if (nmac_off) {
            const double w = std::strtod(f[33].c_str(), nullptr);
            if (std::isnan(w)) {
                ++unseen_off;
                unseen_with += nmac_with;
            } else {
                const auto b = static_cast<std::size_t>(
                    std::upper_bound(warning_edges.begin(), warning_edges.end(), w) - warning_edges.begin() - 1);
                ++warned_off[b];
                warned_with[b] += nmac_with;
            }
        } else if (nmac_with) {
            ++induced;
        }
        if (std::strtod(f[5].c_str(), nullptr) < 50.0) {
            ++offset0;
            if (f[24] == "1") ++offset0_nmac_off;
        }
    }
    const auto rate = [&](std::size_t k) {
        return encounters ? io::Json(static_cast<double>(k) / static_cast<double>(encounters)) : io::Json(nullptr);
    };
    const auto side_json = [&](Side& sd) {
        std::sort(sd.min_range.begin(), sd.min_range.end());
        const auto rank = [&](double p) {
            if (sd.min_range.empty()) return io::Json(nullptr);
            const auto k = static_cast<std::size_t>(std::ceil(p * static_cast<double>(sd.min_range.size())));
            return io::Json(sd.min_range[std::min(sd.min_range.size() - 1, k == 0 ? 0 : k - 1)]);
        };
        // The distribution of the minimum 3-D separation (centre to centre), counts per bin.
        const std::array<double, 8> edges{0.0, 50.0, 100.0, 152.4, 200.0, 300.0, 670.56, 1000.0};
        io::Json hist = io::Json::array();
        for (std::size_t k = 0; k < edges.size(); ++k) {
            const double lo = edges[k],
                         hi = k + 1 < edges.size() ? edges[k + 1] : std::numeric_limits<double>::infinity();
            const auto c =
                std::count_if(sd.min_range.begin(), sd.min_range.end(), [&](double r) { return r >= lo && r < hi; });
            hist.push_back(
                {{"from_m", lo}, {"to_m", std::isfinite(hi) ? io::Json(hi) : io::Json(nullptr)}, {"count", c}});
        }
        return io::Json{{"nmac", sd.nmac},
                        {"nmac_rate", rate(sd.nmac)},
                        {"lost_well_clear", sd.lowc},
                        {"lost_well_clear_rate", rate(sd.lowc)},
                        {"collision_missions", sd.collisions},
                        {"terrain_contact_missions", sd.terrain},
                        {"error_missions", sd.errors},
                        {"min_range_m", {{"min", rank(0.0)}, {"p05", rank(0.05)}, {"p50", rank(0.5)}}},
                        {"min_range_histogram_m", hist},
                        {"nmac_encounters", sd.nmac_rows}};
    };
    io::Json with = side_json(sides[0]), without = side_json(sides[1]);
    const auto ratio = [](std::size_t a, std::size_t b) {
        return b ? io::Json(static_cast<double>(a) / static_cast<double>(b)) : io::Json(nullptr);
    };
    without.erase("nmac_encounters");
    io::Json by_warning = io::Json::array();
    for (std::size_t b = 0; b < warning_edges.size(); ++b)
        by_warning.push_back(
            {{"from_s", std::isfinite(warning_edges[b]) ? io::Json(warning_edges[b]) : io::Json(nullptr)},
             {"to_s", b + 1 < warning_edges.size() ? io::Json(warning_edges[b + 1]) : io::Json(nullptr)},
             {"unmitigated_nmac", warned_off[b]},
             {"nmac_with_avoidance", warned_with[b]}});
    return {
        {"program", "campaign --encounters"},
        {"conditions", o.conditions},
        {"campaign_seed", o.seed},
        {"missions", o.missions},
        {"shard", shard.empty() ? io::Json(nullptr) : io::Json(shard)},
        {"flown_missions", missions},
        {"encounters", encounters},
        {"with_avoidance", with},
        {"without_avoidance", without},
        {"risk_ratio", ratio(sides[0].nmac, sides[1].nmac)},
        {"well_clear_loss_ratio", ratio(sides[0].lowc, sides[1].lowc)},
        {"unmitigated_nmac_at_cpa_offset_under_50_m", {{"encounters", offset0}, {"nmac", offset0_nmac_off}}},
        {"nmac_by_warning_s",
         {{"bins", by_warning},
          {"never_estimated", {{"unmitigated_nmac", unseen_off}, {"nmac_with_avoidance", unseen_with}}},
          {"induced_nmac", induced}}},
        {"leg", {{"start_s", o.leg_start_s}, {"duration_s", o.leg_s}}},
        {"solve_hz", o.solve_hz},
        {"max_intruders", o.max_intruders},
        {"tail_s", o.tail_s},
        {"protection", o.protection},
        {"well_clear_m", {{"horizontal", o.well_clear_h_m}, {"vertical", o.well_clear_v_m}}},
        {"definitions",
         "NMAC: horizontal < 500 ft (152.4 m) and vertical < 100 ft (30.48 m) at the same time, centre to "
         "centre; loss of well clear: inside the well_clear_m cylinder (DO-365B non-cooperative by default); "
         "risk_ratio: NMACs with avoidance / without; min_range_m: the smallest 3-D centre distance of each "
         "encounter; warning_s: from the first estimate the solves had of an intruder to the unmitigated "
         "flight's entry into the NMAC volume (nmac_by_warning_s bins the unmitigated NMACs by it; "
         "induced_nmac: NMACs with avoidance where the unmitigated flight had none); a flight stops tail_s after its last drawn CPA (tail_s 0: at the path's end)"},
        {"draws", "per mission 1 to max_intruders intruders; each meets the planned path at a CPA time U(40, 200) s "
                  "(within [0.3, 0.9] of a shorter leg) from an azimuth U(0, 360) deg about the course there, at "
                  "U(10, 60) m/s horizontal and U(-5, 5) m/s vertical, with a miss vector of U(0, cpa_offset_max_m) m "
                  "at an angle U(0, 360) deg about the relative velocity; radius 5 m"},
        {"cpa_offset_max_m", o.cpa_offset_max_m},
        {"range_source",
         o.range_source == "oracle"
             ? "oracle (the simulator's true relative state, studies only)"
             : "tracked (the camera's noisy bearings and angular sizes, bearings-only tracker with the looming cue)"},
        {"cooperative_fraction", o.cooperative_fraction},
        {"avoidance_rules",
         {{"judge_along_plan", !o.present_course_only}, {"terrain_back_to_path", !o.no_terrain_back_to_path}}}};
}

void write_encounters(const fs::path& dir, const std::vector<EncounterMission>& ms, const Options& o)
{
    std::vector<std::string> lines;
    for (const auto& m : ms)
        for (auto& l : encounter_lines(m)) lines.push_back(std::move(l));
    write_shard_outputs(dir, "encounters.csv", encounter_csv_header, lines,
                        encounter_summary_from_lines(lines, o, o.shard));
}

int run_encounter_campaign(const Options& o)
{
    const auto t0 = std::chrono::steady_clock::now();
    const auto range = shard_range(o);
    const std::uint64_t begin = range.first, end = range.second;
    const Leg leg = make_leg(o);
    std::vector<EncounterMission> ms(end - begin);
    ThreadPool pool(static_cast<std::size_t>(o.threads));
    pool.parallel_for(ms.size(), [&](std::size_t k, std::size_t) { ms[k] = fly_encounters(leg, o, begin + k); });
    write_encounters(o.out, ms, o);
    std::size_t n = 0, with = 0, without = 0;
    for (const auto& m : ms)
        for (std::size_t k = 0; k < m.intruders.size(); ++k) {
            ++n;
            with += m.avoid.encounters[k].nmac;
            without += m.off.encounters[k].nmac;
        }
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::printf("campaign: encounters: %zu encounters in %zu missions (%" PRIu64 "-%" PRIu64 " of %" PRIu64
                "): NMAC %zu with avoidance, %zu without; wall %.1f s on %zu threads; wrote %s\n",
                n, ms.size(), begin, end == 0 ? 0 : end - 1, o.missions, with, without, wall, pool.size(),
                o.out.c_str());
    return examples::exit_ok;
}

/// --encounters --replay I: mission I with avoidance, the mission program's outputs, and its rows.
int run_encounter_replay(const Options& o)
{
    const Leg leg = make_leg(o);
    Flown f;
    const EncounterMission m = fly_encounters(leg, o, *o.replay, &f);
    io::StagedOutputFolder out(o.out);
    write_flight_files(out, leg, f);
    const fs::path& dir = out.dir();
    const std::vector<std::string> lines = encounter_lines(m);
    Options one = o;
    one.missions = 1;
    io::Json j = encounter_summary_from_lines(lines, one, "");
    j["program"] = "campaign --encounters --replay";
    j["rows"] = lines;
    j["flight"] = mission::to_json(f.flight.log.summary);
    io::write_json(out.file("summary.json"), j);
    out.commit();
    std::printf("campaign: encounter replay of mission %" PRIu64 ": with avoidance %s, without %s; wrote %s\n%s\n",
                *o.replay, m.avoid.outcome.c_str(), m.off.outcome.c_str(), dir.string().c_str(), encounter_csv_header);
    for (const auto& l : lines) std::printf("%s\n", l.c_str());
    return examples::exit_ok;
}

int run(Options o)
{
    conditions_of(o.conditions);
    // The autopilot has no cost for sense & avoid to steer: refused, not flown through the obstacle.
    MMS_CHECK(mission::controller_from_string(o.controller) == mission::ControllerKind::nmpc ||
                  (o.no_obstacle && !o.encounters),
              "--controller l1tecs has no sense & avoid: it flies only with --no-obstacle, and not --encounters");
    MMS_CHECK(!(o.no_obstacle && o.encounters), "--no-obstacle and --encounters do not combine (the intruders are the "
                                                "encounter campaign's obstacles)");
    MMS_CHECK(o.missions >= 1 && o.missions <= 100000000, "--missions must be in [1, 1e8], got ", o.missions);
    MMS_CHECK(o.threads <= 1024, "--threads must be at most 1024, got ", o.threads);
    MMS_CHECK(std::isfinite(o.leg_start_s) && o.leg_start_s >= 0.0, "--leg-start-s must be >= 0, got ", o.leg_start_s);
    MMS_CHECK(std::isfinite(o.leg_s) && (o.leg_s == 0.0 || o.leg_s >= 10.0),
              "--leg-s must be 0 (to the path's end) or >= 10 s, got ", o.leg_s);
    io::require_solve_rate(o.solve_hz, "--solve-hz");
    MMS_CHECK(!o.out.empty(), "--out must name a directory");
    shard_range(o);
    MMS_CHECK(o.max_intruders >= 1 && o.max_intruders <= 8, "--max-intruders must be in [1, 8], got ", o.max_intruders);
    MMS_CHECK(std::isfinite(o.tail_s) && o.tail_s >= 0.0, "--tail-s must be finite and >= 0, got ", o.tail_s);
    MMS_CHECK(o.protection == "safety-radius" || o.protection == "well-clear",
              "--protection must be safety-radius or well-clear, got '", o.protection, "'");
    guidance::WellClear{o.well_clear_h_m, o.well_clear_v_m}.validate();
    MMS_CHECK(std::isfinite(o.cpa_offset_max_m) && o.cpa_offset_max_m >= 0.0 && o.cpa_offset_max_m <= 5000.0,
              "--cpa-offset-max-m must be in [0, 5000], got ", o.cpa_offset_max_m);
    MMS_CHECK(o.range_source == "tracked" || o.range_source == "oracle",
              "--range-source must be tracked or oracle, got '", o.range_source, "'");
    MMS_CHECK(o.cooperative_fraction >= 0.0 && o.cooperative_fraction <= 1.0,
              "--cooperative-fraction must be a probability in [0, 1], got ", o.cooperative_fraction);
    if (o.replay) {
        MMS_CHECK(o.shard.empty(), "--replay and --shard do not combine");
        return o.encounters ? run_encounter_replay(o) : run_replay(o);
    }
    return o.encounters ? run_encounter_campaign(o) : run_campaign(o);
}

} // namespace

int main(int argc, char** argv)
{
    CLI::App app("Monte Carlo campaign of the mission (plan once, fly N dispersed missions: initial state, "
                 "wind, Dryden turbulence, obstacle, plant/model mismatch)",
                 "campaign");
    Options o;
    std::uint64_t replay = 0;
    const auto unsigned_count = [](const std::string& v) {
        return v.find_first_of("-+") == std::string::npos ? std::string()
                                                          : "must be a non-negative integer, got '" + v + "'";
    };
    const CLI::Validator uint_check(unsigned_count, "UINT");
    app.add_option("--conditions", o.conditions,
                   "calm | light (5 m/s wind, light MIL-F-8785C Dryden at the height) | moderate (8 m/s, moderate) | "
                   "strong (12 m/s, light)")
        ->check(CLI::IsMember({"calm", "light", "moderate", "strong"}))
        ->capture_default_str();
    app.add_option("--controller", o.controller,
                   "nmpc (the paper's) | l1tecs (L1 guidance + TECS + PID loops at 40 Hz; no sense & avoid: needs "
                   "--no-obstacle)")
        ->capture_default_str();
    app.add_flag("--no-obstacle", o.no_obstacle,
                 "the drawn obstacle is not flown (every other draw the same): both controllers' same flights");
    app.add_option("--seed", o.seed, "campaign seed: mission i draws from stream (seed, i)")
        ->check(uint_check)
        ->capture_default_str();
    app.add_option("--missions", o.missions, "missions in the campaign")->check(uint_check)->capture_default_str();
    app.add_option("--shard", o.shard, "i/n: fly only the i-th of n contiguous slices of the missions");
    auto* rp = app.add_option("--replay", replay, "fly mission I alone and write its full outputs")->check(uint_check);
    app.add_option("--threads", o.threads, "missions flown in parallel (0: the hardware's)")
        ->check(uint_check)
        ->capture_default_str();
    app.add_option("--leg-start-s", o.leg_start_s, "the leg starts this far along the valley's path")
        ->capture_default_str();
    app.add_option("--leg-s", o.leg_s, "the leg's duration (0: to the path's end)")->capture_default_str();
    app.add_option(
           "--solve-hz", o.solve_hz,
           "NMPC solves per second (default: the measured best within 10 % of a core, mission/solve_rate.hpp; 1: the paper's; from 2: the receding weight set)")
        ->capture_default_str();
    app.add_option("--out", o.out, "output directory")->capture_default_str();
    app.add_flag("--encounters", o.encounters,
                 "the encounter campaign: drawn intruders, each mission flown with and without avoidance");
    app.add_option("--max-intruders", o.max_intruders, "--encounters: 1 to this many intruders per mission")
        ->check(uint_check)
        ->capture_default_str();
    app.add_option("--tail-s", o.tail_s, "--encounters: stop this long after the last CPA (0: at the path's end)")
        ->capture_default_str();
    app.add_option("--protection", o.protection, "safety-radius | well-clear (DO-365B non-cooperative cylinder)")
        ->capture_default_str();
    app.add_option("--well-clear-h-m", o.well_clear_h_m, "well-clear horizontal radius (2200 ft)")
        ->capture_default_str();
    app.add_option("--well-clear-v-m", o.well_clear_v_m, "well-clear half height (450 ft)")->capture_default_str();
    app.add_option("--cpa-offset-max-m", o.cpa_offset_max_m, "--encounters: miss distances drawn in [0, this] m")
        ->capture_default_str();
    examples::add_avoidance_rule_flags(app, o.present_course_only, o.no_terrain_back_to_path, "--encounters: ");
    app.add_option("--range-source", o.range_source,
                   "--encounters: a non-cooperative intruder's range and velocity: tracked (the camera's noisy "
                   "bearings and angular sizes, bearings-only tracker with the looming cue) | oracle (the "
                   "simulator's truth, studies only)")
        ->capture_default_str();
    app.add_option("--cooperative-fraction", o.cooperative_fraction,
                   "--encounters: each intruder is cooperative (ADS-B-like reports) with this probability")
        ->capture_default_str();
    return mms::examples::run_example(app, argc, argv, [&] {
        if (rp->count() > 0) o.replay = replay;
        return run(o);
    });
}
