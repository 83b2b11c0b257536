// campaign — Monte Carlo reliability of the mission (paper Fig. 1: KA* plan, NMPC of section 5,
// sense & avoid of section 6) under dispersions: N missions, each flying one shared leg of the
// embedded valley's KA* path (planned once) through mission::fly, the same flight the mission
// program makes, with per-mission random
//   - initial position (+-30 m north/east, +-15 m up), heading (+-10 deg), airspeed (+-2 m/s);
//   - one static obstacle on or near the path (35-50 % along the leg, up to 80 m aside);
//   - plant/model mismatch in the plant only: mass, Jx, Jy, Jz (Jxz with them) and every
//     aerodynamic coefficient each scaled by U(0.9, 1.1);
//   - steady wind from a uniform direction and Dryden turbulence by --conditions:
//     calm (none), light (5 m/s, light), moderate (8 m/s, moderate), strong (12 m/s, light).
// Each mission flies the whole default mission path unless --leg-s cuts a leg out of it.
// Mission i's draws come only from Rng::stream(--seed, i): results do not depend on --shard or
// --threads. Outputs in --out: campaign.csv (one row per mission) and summary.json (success rate,
// every failure with the one command that replays it). `--replay I` flies mission I alone and
// writes the mission program's outputs (trajectory.csv, events.csv, path*.csv, terrain.csv,
// obstacles.csv, summary.json) for scripts/plot.py. docs/campaign.md: definitions and scaling.
// Exit codes: 0 done (whatever the success rate), 2 bad input (one line on stderr).
#include <algorithm>
#include <array>
#include <chrono>
#include <cinttypes>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "common/example_main.hpp"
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
    std::uint64_t seed = 1;
    std::uint64_t missions = 200;
    std::string shard;          ///< "i/n", 1-based; empty: all missions
    std::optional<std::uint64_t> replay;
    std::uint64_t threads = 0;  ///< missions in parallel (0: the hardware's)
    double leg_start_s = 0.0, leg_s = 0.0; ///< 0: to the path's end (the whole mission); docs/campaign.md "Runtime"
    /// NMPC solves per second: 1 is the paper's; 10 flies the receding weight set (presets.hpp),
    /// which holds the path under gusts and mismatch where 1 Hz falls into a limit cycle
    /// (docs/campaign.md, "Results"), at ~7x the CPU time.
    double solve_hz = 1.0;
    std::string out = "out/campaign";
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
    sc.goal = Vec3(mid.x(), mid.y(), sc.grid.elevation(mid.x(), mid.y()) + terrain::SyntheticValleyParams{}.start_agl_m);
    const Vec3 d = v.centreline[1] - v.centreline[0];
    sc.start_heading = std::atan2(d.y(), d.x());
    const auto t0 = std::chrono::steady_clock::now();
    const auto r = mission::plan(sc, leg.planning);
    leg.plan_wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    MMS_CHECK(r.status == planning::PlanStatus::found, "internal: the valley's path was not found: ",
              planning::to_string(r.status));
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
    &A::lift0,     &A::lift_alpha,     &A::lift_de,   &A::lift_alphadot, &A::lift_q,      &A::drag_min,
    &A::lift_min_drag, &A::drag_de,    &A::drag_da,   &A::drag_dr,       &A::drag_q,      &A::side_beta,
    &A::side_da,   &A::side_dr,        &A::side_p,    &A::side_r,        &A::pitch0,      &A::pitch_alpha,
    &A::pitch_de,  &A::pitch_alphadot, &A::pitch_q,   &A::roll_beta,     &A::roll_da,     &A::roll_dr,
    &A::roll_p,    &A::roll_r,         &A::yaw_beta,  &A::yaw_da,        &A::yaw_dr,      &A::yaw_p,
    &A::yaw_r};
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

Flown fly_one(const Leg& leg, const Options& o, std::uint64_t i, const Dispersions& d)
{
    Flown f;
    f.row.mission = i;
    f.row.draw = draw(o.seed, i, leg.path, d);
    const Draw& w = f.row.draw;
    f.row.seed = w.seed;
    f.scenario = leg.scenario;
    f.scenario.obstacles = {w.obstacle};
    const Conditions cond = conditions_of(o.conditions);
    mission::FlightConditions c;
    c.seed = w.seed;
    c.wind_mps = cond.wind_mps;
    c.wind_from_deg = w.wind_from_deg;
    c.turbulence = cond.turbulence;
    c.threads = 1; // missions run in parallel, each on one thread (results do not depend on it)
    c.offset = w.offset;
    const auto plant = mismatched_plant(w);
    mission::FlightSettings fs;
    fs.solve_hz = o.solve_hz;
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

// ---------------------------------------------------------------------------------------------
// Outputs. campaign.csv is written by hand (seeds are 64-bit integers; fixed decimals), and
// summary.json is built from the rows' text exactly as scripts/campaign_merge.py builds it, so a
// merge of shards equals a single run byte for byte (the wall-clock columns aside).

const char* csv_header = "mission,seed,conditions,outcome,tracking_rms_m,tracking_p95_m,tracking_max_m,"
                         "min_clearance_m,min_obstacle_distance_m,solve_ms_p50,solve_ms_p99,wall_s,wind_from_deg,"
                         "offset_north_m,offset_east_m,offset_up_m,offset_heading_deg,offset_airspeed_mps,"
                         "mass_scale,obstacle_x_m,obstacle_y_m,obstacle_z_m,obstacle_radius_m,"
                         "corridor_max_horizontal_m,corridor_max_vertical_m,corridor_exits";

std::string fixed(double v, int decimals)
{
    if (!std::isfinite(v)) return std::isnan(v) ? "nan" : (v > 0 ? "inf" : "-inf");
    char b[64];
    std::snprintf(b, sizeof b, "%.*f", decimals, v);
    return b;
}

std::string csv_line(const Row& r, const std::string& conditions)
{
    const auto& w = r.draw;
    std::string outcome = r.outcome;
    std::replace(outcome.begin(), outcome.end(), ',', ';'); // one CSV field, no quoting needed
    std::replace(outcome.begin(), outcome.end(), '\n', ' ');
    std::ostringstream s;
    s << r.mission << ',' << r.seed << ',' << conditions << ',' << outcome << ',' << fixed(r.rms_m, 3) << ','
      << fixed(r.p95_m, 3) << ',' << fixed(r.max_m, 3) << ',' << fixed(r.min_clearance_m, 3) << ','
      << fixed(r.min_obstacle_m, 3) << ',' << fixed(r.solve_p50_ms, 3) << ',' << fixed(r.solve_p99_ms, 3) << ','
      << fixed(r.wall_s, 3) << ',' << fixed(w.wind_from_deg, 3) << ',' << fixed(w.offset.position_m.x(), 3) << ','
      << fixed(w.offset.position_m.y(), 3) << ',' << fixed(w.offset.position_m.z(), 3) << ','
      << fixed(rad_to_deg(w.offset.heading_rad), 3) << ',' << fixed(w.offset.airspeed_mps, 3) << ','
      << fixed(w.mass_scale, 4) << ',' << fixed(w.obstacle.position_m.x(), 3) << ','
      << fixed(w.obstacle.position_m.y(), 3) << ',' << fixed(w.obstacle.position_m.z(), 3) << ','
      << fixed(w.obstacle.radius_m, 3) << ',' << fixed(r.corridor_h_m, 3) << ',' << fixed(r.corridor_v_m, 3) << ','
      << r.corridor_exits;
    return s.str();
}

/// The replay command of mission i (relative to the build's examples directory).
std::string replay_command(const Options& o, std::uint64_t i)
{
    std::ostringstream s;
    s << "campaign --conditions " << o.conditions << " --seed " << o.seed << " --leg-start-s " << fixed(o.leg_start_s, 1)
      << " --leg-s " << fixed(o.leg_s, 1) << " --solve-hz " << fixed(o.solve_hz, 1) << " --replay " << i << " --out out/campaign-replay/" << o.conditions
      << "-" << i;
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
            failures.push_back({{"mission", mission}, {"seed", std::stoull(f[1])}, {"outcome", outcome},
                                {"replay", replay_command(o, mission)}});
        const double r = std::strtod(f[4].c_str(), nullptr), mx = std::strtod(f[6].c_str(), nullptr);
        if (std::isfinite(r)) rms.push_back(r);
        if (std::isfinite(mx) && mx > worst_max) {
            worst_max = mx;
            worst = {{"mission", mission}, {"outcome", outcome}, {"tracking_max_m", mx},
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
            {"success_definition", "the flight ends at the path's end (no time limit, error or supervisor stop) "
                                   "inside the goal region (300 m horizontal, 150 m vertical), with terrain "
                                   "clearance > 0 throughout and no obstacle entered (separation to its surface > 0)"},
            {"terrain", "the embedded synthetic valley: its grid is its own source, so min_clearance_m is on the "
                        "terrain the planner searched and the aircraft flies over"}};
}

/// Writes campaign.csv and summary.json (summary last) through temporary names.
void write_campaign(const fs::path& dir, const std::vector<Row>& rows, const Options& o)
{
    examples::prepare_output_dir(dir);
    std::vector<std::string> lines;
    for (const auto& r : rows) lines.push_back(csv_line(r, o.conditions));
    {
        std::ofstream csv(dir / "campaign.csv.partial", std::ios::binary);
        csv << csv_header << '\n';
        for (const auto& l : lines) csv << l << '\n';
        MMS_CHECK(csv.good(), "cannot write ", (dir / "campaign.csv").string());
    }
    fs::rename(dir / "campaign.csv.partial", dir / "campaign.csv");
    io::write_json(dir / "summary.json.partial", summary_from_lines(lines, o, o.shard));
    fs::rename(dir / "summary.json.partial", dir / "summary.json");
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
    std::printf("campaign: %s: %lld/%zu missions succeeded (missions %" PRIu64 "-%" PRIu64 " of %" PRIu64
                ", leg %.0f s, plan %.1f s, wall %.1f s on %zu threads); wrote %s\n",
                o.conditions.c_str(), static_cast<long long>(ok), rows.size(), begin, end == 0 ? 0 : end - 1,
                o.missions, leg.path.duration(), leg.plan_wall_s, wall, pool.size(), o.out.c_str());
    return examples::exit_ok;
}

/// --replay I: mission I alone, with the mission program's outputs (for scripts/plot.py).
int run_replay(const Options& o)
{
    const Leg leg = make_leg(o);
    const Flown f = fly_one(leg, o, *o.replay, Dispersions{});
    const fs::path dir = examples::prepare_output_dir(o.out);
    std::vector<io::ObstacleRecord> obs;
    for (const auto& b : f.scenario.obstacles) obs.push_back({b.id, b.position_m, b.radius_m, b.velocity_mps});
    io::write_path_csv(dir / "path.csv", leg.path);
    io::write_path_csv(dir / "path_dense.csv", leg.path, std::nullopt, true);
    io::write_terrain_csv(dir / "terrain.csv", leg.scenario.grid);
    io::write_obstacles_csv(dir / "obstacles.csv", obs);
    mission::write_trajectory_csv(dir / "trajectory.csv", f.flight.log);
    mission::write_events_csv(dir / "events.csv", f.flight.log.events);
    Options one = o;
    one.missions = 1;
    io::Json j = summary_from_lines({csv_line(f.row, o.conditions)}, one, "");
    j["program"] = "campaign --replay";
    j["status"] = f.row.outcome;
    j["row"] = csv_line(f.row, o.conditions);
    j["flight"] = mission::to_json(f.flight.log.summary);
    j["avoidance"] = {{"min_separation_m", io::number(f.flight.sa.min_separation_m)},
                      {"collided", f.flight.sa.collided},
                      {"first_detection_t_s", io::number(f.flight.sa.first_detection_t_s)},
                      {"avoid_start_t_s", io::number(f.flight.sa.avoid_start_t_s)},
                      {"tracking_again_t_s", io::number(f.flight.sa.tracking_again_t_s)}};
    io::write_json(dir / "summary.json", j);
    std::printf("campaign: replay of mission %" PRIu64 " (%s): %s, RMS %.1f m, max %.1f m, min clearance %.0f m, "
                "obstacle passed at %.0f m; wrote %s\n",
                *o.replay, o.conditions.c_str(), f.row.outcome.c_str(), f.row.rms_m, f.row.max_m,
                f.row.min_clearance_m, f.row.min_obstacle_m, dir.string().c_str());
    std::printf("%s\n%s\n", csv_header, csv_line(f.row, o.conditions).c_str());
    return examples::exit_ok;
}

int run(Options o)
{
    conditions_of(o.conditions);
    MMS_CHECK(o.missions >= 1 && o.missions <= 100000000, "--missions must be in [1, 1e8], got ", o.missions);
    MMS_CHECK(o.threads <= 1024, "--threads must be at most 1024, got ", o.threads);
    MMS_CHECK(std::isfinite(o.leg_start_s) && o.leg_start_s >= 0.0, "--leg-start-s must be >= 0, got ", o.leg_start_s);
    MMS_CHECK(std::isfinite(o.leg_s) && (o.leg_s == 0.0 || o.leg_s >= 10.0),
              "--leg-s must be 0 (to the path's end) or >= 10 s, got ", o.leg_s);
    io::require_solve_rate(o.solve_hz, "--solve-hz");
    MMS_CHECK(!o.out.empty(), "--out must name a directory");
    shard_range(o);
    if (o.replay) {
        MMS_CHECK(o.shard.empty(), "--replay and --shard do not combine");
        return run_replay(o);
    }
    return run_campaign(o);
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
                   "calm | light (5 m/s wind, light Dryden) | moderate (8 m/s, moderate) | strong (12 m/s, light)")
        ->check(CLI::IsMember({"calm", "light", "moderate", "strong"}))
        ->capture_default_str();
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
    app.add_option("--solve-hz", o.solve_hz, "NMPC solves per second (1: the paper's; 10: the receding weight set)")
        ->capture_default_str();
    app.add_option("--out", o.out, "output directory")->capture_default_str();
    return mms::examples::run_example(app, argc, argv, [&] {
        if (rp->count() > 0) o.replay = replay;
        return run(o);
    });
}
