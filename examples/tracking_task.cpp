// tracking_task — the paper's tracking task (section 5.1, Fig. 5-8): Kinematic A* plans a path
// through the embedded synthetic valley within the Aerosonde's performance envelope, and the
// NMPC (GA, 48 individuals, tolerance 1e-3, 40 Hz integration, 1 Hz commands, T_p = T_c = 1 s,
// surfaces +-0.5 rad, throttle 0..1, slopes +-1 rad/s and +-1 /s) flies it in closed loop with
// the AeroSim Aerosonde as plant, starting trimmed 2 m below the path (the paper's offset).
// --controller l1tecs flies the same path, start, wind, turbulence and wind estimate with the
// conventional autopilot (control/l1_tecs.hpp: L1 guidance, TECS, PID loops) at 40 Hz instead:
// what the NMPC is compared with.
//
// Writes to --out DIR: trajectory.csv (every signal of Fig. 5-8), events.csv, path.csv,
// path_dense.csv, terrain.csv, summary.json (tracking figures after the first 5 s, the issue's
// floors, planner limits, solve times). Exit: 0 flown and floors held, 1 mission failed or a floor
// missed, 2 bad input.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <optional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "common/example_main.hpp"
#include "common/situation_recording.hpp"
#include "mms/control.hpp"
#include "mms/control/l1_tecs.hpp"
#include "mms/core/random.hpp"
#include "mms/core/thread_pool.hpp"
#include "mms/dynamics.hpp"
#include "mms/io.hpp"
#include "mms/mission/trajectory_csv.hpp"
#include "mms/mission.hpp"
#include "mms/mission/mission_setup.hpp"
#include "mms/mission/planner_limits.hpp"
#include "mms/optim.hpp"
#include "mms/planning.hpp"
#include "mms/planning/anytime_kastar.hpp"
#include "mms/terrain.hpp"

namespace {

using namespace mms;
namespace pl = mms::planning;

struct Options {
    std::string controller = "nmpc"; ///< nmpc | l1tecs
    std::string optimizer = "ga";
    double solve_hz = mission::default_solve_hz;
    int max_generations = 60;
    double prediction_s = 1.0; ///< T_p (the paper: 1 s; T_c stays 1 s, the last command held beyond it, eq. 15)
    std::uint64_t seed = 1;
    std::size_t threads = 1;
    double duration_s = 0.0; ///< 0: the path's duration (in a headwind, at the ground speed it leaves)
    std::optional<double> max_climb_deg, max_descent_deg;
    double clearance_m = 100.0, min_clearance_m = 30.0;
    double altitude_offset_m = 2.0;
    double wind_mps = 0.0, wind_from_deg = 0.0;
    std::string turbulence = "none";
    std::string wind_source = "estimated";
    bool timing = true;
    int log_every = 1;
    std::size_t max_expansions = 200000;
    // Cost weights (control::AerosondeTrackingWeights), for tuning.
    std::vector<double> w_position, w_effort, w_slope;
    std::string position_axes; ///< ned | path; empty: the preset's
    std::optional<double> w_beta, w_speed, w_energy, w_rates, w_course, w_climb, w_bank, w_pitch;
    std::vector<double> rate_limit;
    std::optional<bool> pitch_from_measured_alpha, effort_about_applied, rates_about_turn; ///< unset: the preset's
    std::optional<double> convergence_s;
    // The autopilot's guidance knobs (control::L1TecsSettings), for tuning; unset: its defaults.
    std::optional<double> l1_period_s, l1_damping, curvature_lead_s, max_bank_deg, idle_overspeed_mps;
    std::string out = "out/tracking_task";
    std::string record_dir; ///< --record-situations: every record_every-th solve as a SolveSituation file
    int record_every = 10;
};

/// The floors the tracking task must hold (tracking after the first 5 s; 2 m RMS at 10 Hz solves).
struct Floors {
    double rms_3d_m = 5.0, max_3d_m = 15.0, mean_beta_deg = 1.0;
    double rms_3d_fast_m = 2.0; ///< at 10 Hz solves
};

struct Planned {
    terrain::SyntheticValley valley;
    pl::KinematicModelSettings model;
    std::string limits_text;
    bool from_envelope = true;
    pl::Path path;
    pl::PlanStatus status = pl::PlanStatus::exhausted;
    double plan_time_s = 0.0;
};

Planned plan(const Options& o)
{
    Planned p;
    p.valley = terrain::make_synthetic_valley();
    const auto& v = p.valley;
    if (!o.max_climb_deg && !o.max_descent_deg) {
        mission::PlannerLimitSettings ls;
        ls.altitude_min_m = std::max(0.0, std::min(v.start.z(), v.exit.z()) - 300.0);
        ls.altitude_max_m = std::max(v.start.z(), v.exit.z()) + 500.0;
        const auto lim = mission::planner_limits(dynamics::make_aerosonde(), ls);
        p.model = lim.model;
        p.limits_text = lim.description();
    } else {
        // The planner's defaults (25 m/s, 150 m, 6 deg) with the given climb/descent limits.
        p.from_envelope = false;
        p.model.max_climb_rad = deg_to_rad(o.max_climb_deg.value_or(6.0));
        p.model.max_descent_rad = deg_to_rad(o.max_descent_deg.value_or(o.max_climb_deg.value_or(6.0)));
        char buf[256];
        std::snprintf(
            buf, sizeof buf,
            "planner limits from the flags: speed %.1f m/s, turn radius %.1f m, climb %.2f deg, descent %.2f deg\n",
            p.model.speed_mps, p.model.turn_radius_m, rad_to_deg(p.model.max_climb_rad),
            rad_to_deg(*p.model.max_descent_rad));
        p.limits_text = buf;
    }
    const pl::KinematicModel model(p.model);
    pl::TerrainValiditySettings vs;
    vs.min_clearance_m = o.clearance_m;
    vs.ceiling_m = 1300.0; // valley_way_out's ceiling: keeps the path inside the valley
    pl::GoalRegion goal;
    goal.position = v.exit;
    goal.tolerance_m = 300.0;
    goal.altitude_tolerance_m = 150.0;
    double heading = std::atan2(v.exit.y() - v.start.y(), v.exit.x() - v.start.x());
    if (v.centreline.size() >= 2) {
        const Vec3 d = v.centreline[1] - v.centreline[0];
        heading = std::atan2(d.y(), d.x());
    }
    pl::AnytimeSettings as;
    as.search.max_expansions = o.max_expansions;
    const auto t0 = std::chrono::steady_clock::now();
    auto r = pl::plan_anytime(model, pl::TerrainValidity(v.grid, vs), {v.start, heading, 0.0}, goal, as);
    p.plan_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    p.status = r.best.status;
    p.path = std::move(r.best.path);
    return p;
}

control::AerosondeTrackingWeights weights(const Options& o)
{
    // The preset for the solve rate (the damped 1 Hz set, or the receding set from 10 Hz on);
    // each flag given overrides it.
    auto w = control::AerosondeTrackingWeights::for_solve_rate(o.solve_hz);
    if (o.w_position.size() == 3) w.position_per_m2 = Vec3(o.w_position[0], o.w_position[1], o.w_position[2]);
    if (!o.position_axes.empty())
        w.position_axes = o.position_axes == "path" ? control::PositionAxes::path : control::PositionAxes::ned;
    if (o.w_effort.size() == 4) w.effort_per_unit2 = Eigen::Vector4d(o.w_effort.data());
    if (o.w_slope.size() == 4) w.slope_per_unit2 = Eigen::Vector4d(o.w_slope.data());
    if (o.w_beta) w.sideslip_per_rad2 = *o.w_beta;
    if (o.w_speed) w.airspeed_per_mps2 = *o.w_speed;
    if (o.w_energy) w.energy_per_m2 = *o.w_energy;
    if (o.w_rates) {
        w.rate_excess_per_radps2 = *o.w_rates;
        w.attitude_excess_per_rad2 = *o.w_rates;
    }
    if (o.w_course) w.course_per_rad2 = *o.w_course;
    if (o.w_climb) w.climb_per_rad2 = *o.w_climb;
    if (o.w_bank) w.bank_per_rad2 = *o.w_bank;
    if (o.w_pitch) w.pitch_per_rad2 = *o.w_pitch;
    if (o.pitch_from_measured_alpha) w.pitch_from_measured_alpha = *o.pitch_from_measured_alpha;
    if (o.effort_about_applied) w.effort_about_applied = *o.effort_about_applied;
    if (o.rates_about_turn) w.rates_about_reference_turn = *o.rates_about_turn;
    if (o.convergence_s) w.convergence_time_s = w.airspeed_convergence_time_s = *o.convergence_s;
    if (o.rate_limit.size() == 3) w.rate_limit_radps = Vec3(o.rate_limit[0], o.rate_limit[1], o.rate_limit[2]);
    return w;
}

io::Json weights_json(const control::AerosondeTrackingWeights& w)
{
    return {{"position_per_m2", io::to_json(w.position_per_m2)},
            {"position_axes", w.position_axes == control::PositionAxes::path ? "path" : "ned"},
            {"course_per_rad2", w.course_per_rad2},
            {"climb_per_rad2", w.climb_per_rad2},
            {"bank_per_rad2", w.bank_per_rad2},
            {"pitch_per_rad2", w.pitch_per_rad2},
            {"airspeed_per_mps2", w.airspeed_per_mps2},
            {"sideslip_per_rad2", w.sideslip_per_rad2},
            {"rate_limit_radps", io::to_json(w.rate_limit_radps)},
            {"rate_excess_per_radps2", w.rate_excess_per_radps2},
            {"max_bank_rad", w.max_bank_rad},
            {"max_pitch_rad", w.max_pitch_rad},
            {"attitude_excess_per_rad2", w.attitude_excess_per_rad2},
            {"effort_per_unit2", std::vector<double>(w.effort_per_unit2.data(), w.effort_per_unit2.data() + 4)},
            {"slope_per_unit2", std::vector<double>(w.slope_per_unit2.data(), w.slope_per_unit2.data() + 4)},
            {"clearance_margin_m", w.clearance_margin_m},
            {"clearance_per_m2", w.clearance_per_m2},
            {"pitch_from_measured_alpha", w.pitch_from_measured_alpha},
            {"effort_about_applied", w.effort_about_applied},
            {"rates_about_reference_turn", w.rates_about_reference_turn},
            {"convergence_time_s", w.convergence_time_s},
            {"airspeed_convergence_time_s", w.airspeed_convergence_time_s}};
}

control::L1TecsSettings l1tecs_settings(const Options& o)
{
    control::L1TecsSettings s;
    if (o.l1_period_s) s.l1_period_s = *o.l1_period_s;
    if (o.idle_overspeed_mps) s.idle_overspeed_mps = *o.idle_overspeed_mps;
    if (o.l1_damping) s.l1_damping = *o.l1_damping;
    if (o.curvature_lead_s) s.curvature_lead_s = *o.curvature_lead_s;
    if (o.max_bank_deg) s.max_bank_rad = deg_to_rad(*o.max_bank_deg);
    return s;
}

io::Json l1tecs_json(const control::L1TecsSettings& s)
{
    return {{"rate_hz", s.integration_hz},
            {"window_s", s.window_s},
            {"l1_period_s", s.l1_period_s},
            {"l1_damping", s.l1_damping},
            {"l1_min_m", s.l1_min_m},
            {"curvature_lead_s", s.curvature_lead_s},
            {"max_bank_rad", s.max_bank_rad},
            {"roll_pid", {s.roll_kp, s.roll_ki, s.roll_kd}},
            {"beta_pi_yaw_rate_d", {s.beta_kp, s.beta_ki, s.yaw_rate_kd}},
            {"height_gain", s.height_gain},
            {"speed_gain", s.speed_gain},
            {"max_climb_rad", s.max_climb_rad},
            {"max_accel_mps2", s.max_accel_mps2},
            {"speed_weight", s.speed_weight},
            {"idle_overspeed_mps", s.idle_overspeed_mps},
            {"throttle_pi_ff", {s.throttle_kp, s.throttle_ki, s.throttle_ff}},
            {"pitch_pi", {s.pitch_kp, s.pitch_ki}},
            {"max_pitch_rad", s.max_pitch_rad},
            {"pitch_attitude_pid", {s.pitch_att_kp, s.pitch_att_ki, s.pitch_att_kd}}};
}

/// The closed loop of the task: the whole path (or --duration-s), wind and turbulence on the plant.
mission::ClosedLoopSettings loop_settings(const Options& o, const Planned& p)
{
    // The flags the mission program shares mean what they mean there (mission::flight_loop_settings);
    // --duration-s 0 is the path's duration at the ground speed a full headwind leaves (the
    // reference is re-timed in wind), without the mission's margin.
    mission::FlightConditions c;
    c.optimizer = o.optimizer;
    c.seed = o.seed;
    c.wind_mps = o.wind_mps, c.wind_from_deg = o.wind_from_deg;
    c.turbulence = o.turbulence;
    c.duration_s = o.duration_s;
    c.threads = o.threads;
    c.wind_source = mission::wind_source_from_string(o.wind_source);
    c.controller = mission::controller_from_string(o.controller); // l1tecs: every 40 Hz step
    mission::ClosedLoopSettings cs = mission::flight_loop_settings(c, p.path, o.solve_hz, 0.0);
    cs.terrain = &p.valley.grid;
    cs.min_clearance_m = o.min_clearance_m;
    cs.log_every = o.log_every;
    return cs;
}

/// The flight against the floors: summary.json (j, with the planner's part already in it) and
/// the one-line report. True when the path was flown and every floor held.
bool report(const Options& o, const mission::FlightLog& log, const control::AerosondeTrackingWeights& w,
            const mission::StartOnPath& st, const mission::ClosedLoopSettings& cs, double wall,
            io::StagedOutputFolder& out, io::Json& j)
{
    const auto& s = log.summary;
    const Floors fl;
    const bool flown = s.stop == mission::StopReason::path_end || s.stop == mission::StopReason::time_limit;
    const bool clear = s.min_clearance_m >= o.min_clearance_m;
    const bool l1tecs = o.controller == "l1tecs";
    const double rms_floor = (l1tecs || o.solve_hz >= 10.0) ? fl.rms_3d_fast_m : fl.rms_3d_m;
    const bool floors = s.rms_3d_m < rms_floor && s.max_3d_m < fl.max_3d_m &&
                        rad_to_deg(s.mean_abs_beta_rad) < fl.mean_beta_deg && clear;
    j["status"] = !flown ? "mission_failed" : (floors ? "ok" : "floors_missed");
    j["tracking"] = mission::to_json(s);
    j["floors"] = {{"rms_3d_m", rms_floor},
                   {"max_3d_m", fl.max_3d_m},
                   {"mean_abs_beta_deg", fl.mean_beta_deg},
                   {"min_clearance_m", o.min_clearance_m},
                   {"held", floors}};
    j["controller"] = o.controller;
    if (l1tecs)
        j["l1tecs"] = l1tecs_json(l1tecs_settings(o));
    else
        j["nmpc"] = {{"optimizer", o.optimizer},
                     {"population", mission::optimizer_population(o.optimizer)},
                     {"max_generations", o.max_generations},
                     {"solve_hz", o.solve_hz},
                     {"integration_hz", 40.0},
                     {"prediction_s", o.prediction_s},
                     {"command_s", 1.0},
                     {"command_hz", 1.0},
                     {"threads", o.threads},
                     {"seed", o.seed},
                     {"weights", weights_json(w)}};
    j["start"] = {{"trim_status", std::string(dynamics::to_string(st.trim.status))},
                  {"trim_control", std::vector<double>(st.trim.control.data(), st.trim.control.data() + 4)},
                  {"altitude_offset_m", o.altitude_offset_m},
                  {"crab_deg", rad_to_deg(st.crab_rad)}};
    j["wind"] = {{"steady_ned_mps", io::to_json(cs.wind.steady_ned)},
                 {"from_deg", o.wind_from_deg},
                 {"turbulence", o.turbulence},
                 {"controller_wind", std::string(mission::to_string(cs.wind_estimation.source))},
                 {"estimate_time_constant_s", cs.wind_estimation.estimator.time_constant_s}};
    j["wall_s"] = wall;
    io::write_json(out.file("summary.json"), j);
    out.commit();
    const std::string who = l1tecs ? std::string("l1tecs") : "nmpc " + o.optimizer;
    std::printf("tracking_task (%s, %.0f Hz): %s after %.1f s (%s); after %.0f s: RMS x %.2f y %.2f z %.2f 3-D %.2f m, "
                "path %.2f m, max %.2f m, mean |beta| %.3f deg, min clearance %.0f m; solve p50 %.1f ms p99 %.1f ms, "
                "%.0f evaluations, mean cost %.3g; wall %.1f s\n",
                who.c_str(), cs.solve_hz, std::string(j["status"]).c_str(), s.flown_s,
                std::string(mission::to_string(s.stop)).c_str(), s.settle_s, s.rms_x_m, s.rms_y_m, s.rms_z_m,
                s.rms_3d_m, s.rms_path_distance_m, s.max_3d_m, rad_to_deg(s.mean_abs_beta_rad), s.min_clearance_m,
                s.solve_ms_p50, s.solve_ms_p99, s.mean_evaluations, s.mean_cost, wall);
    return flown && floors;
}

int run(const Options& o)
{
    MMS_CHECK(o.solve_hz > 0.0, "--solve-hz must be > 0, got ", o.solve_hz);
    MMS_CHECK(o.controller == "nmpc" || o.record_dir.empty(),
              "--record-situations records NMPC solves: not with --controller ", o.controller);
    io::StagedOutputFolder out(o.out); // every file in place together, summary.json last
    const Planned p = plan(o);
    std::printf("%s", p.limits_text.c_str());
    io::Json j;
    j["planner"] = {{"status", std::string(pl::to_string(p.status))},
                    {"time_s", p.plan_time_s},
                    {"limits_from", p.from_envelope ? "performance envelope" : "flags"},
                    {"limits", p.limits_text},
                    {"speed_mps", p.model.speed_mps},
                    {"turn_radius_m", p.model.turn_radius_m},
                    {"max_climb_deg", rad_to_deg(p.model.max_climb_rad)},
                    {"max_descent_deg", rad_to_deg(p.model.max_descent_rad.value_or(p.model.max_climb_rad))},
                    {"clearance_m", o.clearance_m}};
    io::write_terrain_csv(out.file("terrain.csv"), p.valley.grid);
    if (p.status != pl::PlanStatus::found) {
        j["status"] = "planning_failed";
        io::write_json(out.file("summary.json"), j);
        out.commit();
        std::printf("tracking_task: planning failed (%s)\n", std::string(pl::to_string(p.status)).c_str());
        return examples::exit_failed;
    }
    io::write_path_csv(out.file("path.csv"), p.path, std::nullopt);
    io::write_path_csv(out.file("path_dense.csv"), p.path, std::nullopt, true);
    j["path"] = {
        {"length_m", p.path.length()}, {"duration_s", p.path.duration()}, {"waypoints", p.path.waypoints().size()}};

    const auto model = dynamics::make_aerosonde();
    mission::InitialOffset below;
    below.position_m.z() = -o.altitude_offset_m;
    const mission::StartOnPath st = mission::start_on_path(
        model, p.path, mission::steady_wind(o.wind_mps, o.wind_from_deg).steady_ned, below, true);
    const auto& trim = st.trim;
    const auto w = weights(o);
    const auto cost = control::aerosonde_tracking_cost(trim.control, &p.valley.grid, o.min_clearance_m, w, trim.alpha);
    const mission::ClosedLoopSettings cs = loop_settings(o, p);
    mission::FlightLog log;
    double wall = 0.0;
    auto fly = [&](auto& ctl, auto supervisor) {
        mission::ClosedLoop loop(dynamics::QuaternionAerosonde(model), ctl, p.path, cs, std::move(supervisor),
                                 dynamics::EulerObservation{});
        const auto t0 = std::chrono::steady_clock::now();
        log = loop.run(dynamics::quaternion_state(st.x0), trim.control);
        wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    };
    if (mission::controller_from_string(o.controller) == mission::ControllerKind::l1tecs) {
        control::L1Tecs ctl(model, l1tecs_settings(o));
        fly(ctl, mission::NoSupervisor{});
    } else {
        ThreadPool pool(o.threads);
        examples::SituationRecorder rec;
        if (!o.record_dir.empty()) {
            char src[160];
            std::snprintf(src, sizeof src, "tracking_task --optimizer %s --solve-hz %g --seed %llu --record-every %d",
                          o.optimizer.c_str(), o.solve_hz, static_cast<unsigned long long>(o.seed), o.record_every);
            rec = examples::SituationRecorder(o.record_dir, "tracking", src, o.record_every);
        }
        auto settings = control::paper_nmpc_settings(o.max_generations);
        settings.horizon.prediction_s = o.prediction_s;
        control::Nmpc ctl(
            model,
            examples::RecordingOptimizer<optim::AnyOptimizer>{mission::make_optimizer(o.optimizer, o.seed), &rec}, cost,
            settings, &pool);
        fly(ctl, examples::RecordingSupervisor<>({}, &rec));
    }

    mission::TrajectoryCsvOptions to;
    to.timing = o.timing;
    mission::write_trajectory_csv(out.file("trajectory.csv"), log, to);
    mission::write_events_csv(out.file("events.csv"), log.events);

    return report(o, log, w, st, cs, wall, out, j) ? examples::exit_ok : examples::exit_failed;
}

} // namespace

int main(int argc, char** argv)
{
    CLI::App app("The paper's tracking task: KA* path through the valley, flown by the NMPC (section 5.1, Fig. 5-8) "
                 "or the L1/TECS autopilot",
                 "tracking_task");
    Options o;
    app.add_option("--controller", o.controller,
                   "nmpc (the paper's) | l1tecs (L1 guidance + TECS + PID loops at 40 Hz, the conventional autopilot)")
        ->check(CLI::IsMember({"nmpc", "l1tecs"}))
        ->capture_default_str();
    app.add_option("--optimizer", o.optimizer, "horizon optimizer: ga (SBX/PM, the paper) | pcx (G3-PCX) | rs | cem")
        ->check(CLI::IsMember({"ga", "pcx", "rs", "cem"}))
        ->capture_default_str();
    app.add_option(
           "--solve-hz", o.solve_hz,
           "NMPC solve rate (default: the measured best within 10 % of a core, mission/solve_rate.hpp; the paper: 1; 40 / rate must be whole)")
        ->capture_default_str();
    app.add_option("--max-generations", o.max_generations, "generation cap per solve")->capture_default_str();
    app.add_option("--prediction-s", o.prediction_s, "prediction horizon T_p (the paper: 1 s; T_c stays 1 s)")
        ->capture_default_str();
    app.add_option("--seed", o.seed, "seed of the optimizer (and turbulence)")->capture_default_str();
    app.add_option("--threads", o.threads, "threads for the rollouts (results do not depend on it)")
        ->capture_default_str();
    app.add_option("--duration-s", o.duration_s,
                   "flight time limit (0: the path's duration at the ground speed a full headwind leaves)")
        ->capture_default_str();
    app.add_option("--max-climb-deg", o.max_climb_deg, "plan with this climb limit instead of the envelope's (e.g. 6)");
    app.add_option("--max-descent-deg", o.max_descent_deg, "plan with this descent limit (default: the climb limit)");
    app.add_option("--clearance-m", o.clearance_m, "planned terrain clearance")->capture_default_str();
    app.add_option("--min-clearance-m", o.min_clearance_m, "clearance below which the flight stops (a violation)")
        ->capture_default_str();
    app.add_option("--altitude-offset-m", o.altitude_offset_m, "start this far below the path (the paper: 2 m)")
        ->capture_default_str();
    app.add_option("--wind-mps", o.wind_mps, "steady wind speed (plant only)")->capture_default_str();
    app.add_option("--wind-from-deg", o.wind_from_deg, "direction the wind blows from")->capture_default_str();
    app.add_option("--turbulence", o.turbulence,
                   "Dryden turbulence, MIL-F-8785C at the aircraft's height above the terrain: none | light "
                   "(W20 15 kt: sigma_w 0.77 m/s below 1000 ft) | moderate (30 kt: 1.54 m/s) | severe (45 kt: "
                   "2.32 m/s); docs/turbulence.md")
        ->check(CLI::IsMember({"none", "light", "moderate", "severe"}))
        ->capture_default_str();
    app.add_option("--wind-source", o.wind_source,
                   "the controller's wind: estimated (air data + GNSS) | oracle (the true steady wind, studies only) | "
                   "still-air (the paper's: none)")
        ->check(CLI::IsMember({"estimated", "oracle", "still-air"}))
        ->capture_default_str();
    app.add_flag("!--no-timing", o.timing, "write solve_ms as 0 (byte-identical trajectory.csv across runs)");
    app.add_option("--log-every", o.log_every, "keep every n-th 40 Hz step in trajectory.csv")->capture_default_str();
    app.add_option("--max-expansions", o.max_expansions, "KA* expansion bound per stage")->capture_default_str();
    auto* tune = app.add_option_group("tuning", "cost weights (control::AerosondeTrackingWeights)");
    tune->add_option("--w-position", o.w_position,
                     "position weights per m^2 (N,E,D; along,across,down with --position-axes path)")
        ->expected(3)
        ->delimiter(',');
    tune->add_option("--position-axes", o.position_axes,
                     "axes of the position weights: ned | path (default: the preset for --solve-hz)")
        ->check(CLI::IsMember({"ned", "path"}));
    tune->add_option("--w-effort", o.w_effort, "command effort weights (about trim)")->expected(4)->delimiter(',');
    tune->add_option("--w-slope", o.w_slope, "slope weights")->expected(4)->delimiter(',');
    tune->add_option("--w-beta", o.w_beta, "sideslip weight per rad^2");
    tune->add_option("--w-speed", o.w_speed, "airspeed weight per (m/s)^2");
    tune->add_option("--w-energy", o.w_energy, "specific total energy error weight per m^2 (0: off)");
    tune->add_option("--w-rates", o.w_rates, "rate and attitude excess weight");
    tune->add_option("--w-course", o.w_course, "course weight per rad^2");
    tune->add_option("--w-climb", o.w_climb, "climb weight per rad^2");
    tune->add_option("--w-bank", o.w_bank, "bank (coordinated-turn reference) weight per rad^2");
    tune->add_option("--w-pitch", o.w_pitch, "pitch (gamma + trim alpha) weight per rad^2");
    tune->add_option("--rate-limit", o.rate_limit,
                     "p,q,r beyond which rates cost (0,0,0: damping on all; default: the preset for --solve-hz)")
        ->expected(3)
        ->delimiter(',');
    tune->add_option(
        "--pitch-from-measured-alpha", o.pitch_from_measured_alpha,
        "pitch reference gamma* + measured alpha at each solve (0: + the start trim's alpha; default: the preset for --solve-hz)");
    tune->add_option(
        "--effort-about-applied", o.effort_about_applied,
        "command effort about the command applied at each solve (0: about the start trim; default: the preset)");
    tune->add_option(
        "--rates-about-turn", o.rates_about_turn,
        "rate damping about the reference turn's body rates (0: about zero; default: the preset for --solve-hz)");
    tune->add_option(
        "--convergence-s", o.convergence_s,
        "course/climb/airspeed references bent to close the offset in this time (0: off; default: the preset for --solve-hz)");
    auto* ap = app.add_option_group("l1tecs", "autopilot guidance (control::L1TecsSettings), --controller l1tecs");
    ap->add_option("--l1-period-s", o.l1_period_s, "L1 period (PX4's NAVL1_PERIOD)");
    ap->add_option("--l1-damping", o.l1_damping, "L1 damping");
    ap->add_option("--curvature-lead-s", o.curvature_lead_s, "the path's curvature read this far ahead");
    ap->add_option("--max-bank-deg", o.max_bank_deg, "bank limit");
    ap->add_option("--idle-overspeed-mps", o.idle_overspeed_mps,
                   "at idle and high, the pitch holds the height up to this airspeed over the reference (0: off)");
    app.add_option("--out", o.out, "output directory")->capture_default_str();
    app.add_option("--record-situations", o.record_dir,
                   "write every --record-every-th NMPC solve to this directory as a situation file (bench/data)");
    app.add_option("--record-every", o.record_every, "record every n-th solve")->capture_default_str();
    return mms::examples::run_example(app, argc, argv, [&] { return run(o); });
}
