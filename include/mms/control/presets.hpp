// mms/control/presets.hpp — the paper's NMPC settings for the Aerosonde (section 5: T_p = T_c =
// 1 s, 1 Hz commands, 40 Hz integration, slopes +-1 rad/s and +-1 /s, surfaces +-0.5 rad from the
// model, throttle 0..1) and the tracking cost whose weights were tuned on the tracking task
// (examples/tracking_task.cpp): one starting point for the examples, the bench and the mission.
#pragma once

#include <Eigen/Core>

#include "mms/control/cost_terms.hpp"
#include "mms/control/nmpc.hpp"
#include "mms/terrain/elevation_grid.hpp"

namespace mms::control {

/// Section 5's NMPC settings (command bounds come from the model: +-0.5 rad, throttle 0..1).
inline NmpcSettings paper_nmpc_settings(int max_generations = 60)
{
    NmpcSettings s;
    s.horizon = Horizon{1.0, 1.0, 1.0, 40.0};
    s.slope_lower = Eigen::Vector4d(-1.0, -1.0, -1.0, -1.0); // rad/s (surfaces), 1/s (throttle)
    s.slope_upper = -s.slope_lower;
    s.budget = optim::Budget::generations(max_generations);
    return s;
}

/// Weights of the Aerosonde tracking cost (per second of horizon; units in the names), tuned on
/// the tracking task (examples/tracking_task.cpp, 1 Hz, first 240 s of the valley path). With the
/// paper's 1 s horizon the prediction ends at the next solve, so what it leaves behind must be
/// weighted: course/climb and the coordinated-turn attitude act as the "D" of the position "P",
/// and rate damping on p, q, r (limit 0) is essential: at 20 instead of 50 the loop diverges
/// (RMS 33 m), at 200 it is sluggish (17 m).
struct AerosondeTrackingWeights {
    Vec3 position_per_m2 = Vec3(1.0, 1.0, 1.0);     ///< in position_axes: NED, or along, across, down
    PositionAxes position_axes = PositionAxes::ned;
    double course_per_rad2 = 1000.0, climb_per_rad2 = 500.0;
    double bank_per_rad2 = 300.0, pitch_per_rad2 = 100.0; ///< AttitudeTracking (pitch about gamma + trim alpha)
    /// Airspeed above the path's costs energy a 1 s prediction cannot see the price of: on a
    /// descent at the planner's 70 % of the idle glide the Aerosonde sheds only ~0.1 m/s^2, so
    /// a climb's overshoot (22.5 m/s on the tracking task at t = 697 s) runs it 22 m ahead of the
    /// reference. Measured on the full valley path at 1 Hz (tracking_task, seeds 1-6): RMS 3-D
    /// 3.5-4.6 m, max 12.5-22.8 m at 0.5; 2.5-2.8 m, max 9.8-11.6 m at 1.0; 2.4-2.7 m,
    /// max 10.1-11.9 m at 2.0.
    double airspeed_per_mps2 = 1.0;
    double sideslip_per_rad2 = 3000.0;              ///< 1 deg of beta costs ~0.9 per s
    Vec3 rate_limit_radps = Vec3(0.0, 0.0, 0.0);    ///< 0: every rate is damped
    double rate_excess_per_radps2 = 50.0;
    double max_bank_rad = 0.7, max_pitch_rad = 0.35, attitude_excess_per_rad2 = 50.0;
    Eigen::Vector4d effort_per_unit2 = Eigen::Vector4d(0.5, 0.5, 0.5, 0.05); ///< about the trim command
    Eigen::Vector4d slope_per_unit2 = Eigen::Vector4d(0.5, 0.5, 0.5, 0.1);
    double clearance_margin_m = 50.0, clearance_per_m2 = 1.0;
    /// Re-centre the pitch offset on the measured alpha and the effort nominal on the applied
    /// command at each solve (see AttitudeTracking, CommandEffort): without them the trim taken
    /// at the start biases the tracking elsewhere on the path.
    bool pitch_from_measured_alpha = false,
         effort_about_applied = false; ///< about applied: along-track 3.2 -> 4.1 m RMS at 1 Hz
    bool rates_about_reference_turn = false; ///< RateLimits::about_reference_turn
    /// CourseClimbTracking/AttitudeTracking::convergence_time_s: the tracking task's first 120 s
    /// (10 Hz / 1 Hz RMS 3-D) 4.24 / 5.42 m without, 2.97 / 3.63 m at 5 s, 2.84 / 3.19 m at 3 s.
    /// Off by default: on the full 1220 s valley path at 1 Hz the three re-centrings together gave
    /// RMS 5.09 m, max 21.4 m (660-960 s) against 3.88 / 13.5 m without (not yet understood).
    double convergence_time_s = 0.0;
    /// AirspeedHold::convergence_time_s: the airspeed bent to close an along-track lag (0: off).
    double airspeed_convergence_time_s = 0.0;
    /// AirspeedHold::energy_weight: the specific total energy error, per m^2 (0: off). The
    /// receding set weighs it at 1: over a 1 s prediction thrust shows in the energy, not yet in
    /// the height, so without it the throttle is nearly free and the GA leaves it at idle while
    /// the elevator trades airspeed for height. The default mission in light turbulence (5 m/s
    /// from 90 deg, 2 Hz) held its throttle at 0 for 25 s while the airspeed fell from 22 to
    /// 16 m/s, then lost 26 m to a downdraft (corridor_violation); at 1 it holds the corridor
    /// (9.7 m vertical at most), at 5 the vertical excursions grow again (14 m; moderate
    /// turbulence 98 m against 57 m at 1).
    double energy_per_m2 = 0.0;
    /// AirspeedHold::bend_floor_mps: the along-track bend never holds the airspeed below this
    /// (0: off). The Aerosonde's steepest steady climb is at 18 m/s (5.4 deg, 1.68 m/s at 900 m;
    /// examples/performance_envelope) and its elevator holds no slower level flight than ~17.5 m/s.
    /// The receding set floors it at 20 m/s, the cruise: ahead of its clock the aircraft idled
    /// down to 18 m/s and met a downdraft with no kinetic energy left (a 2.5 m/s, 20 s downdraft
    /// 30 m ahead: 24.3 m lost, 18.3 m floored; moderate campaign missions 0-59: 40 ok, was 39).
    /// An extra weight below the floor (30 per (m/s)^2) lost 1 m less in that downdraft but no
    /// campaign mission more (missions 0-39: 22 ok, 23 without it), so there is none.
    double airspeed_bend_floor_mps = 0.0;

    /// The weights for a solve rate. At the paper's 1 Hz, the weights above: the prediction ends
    /// at the next solve, so every body rate is damped. From 2 Hz on only part of each prediction
    /// is flown and the next solve takes over before the horizon ends (the receding set): the
    /// roll rate may run up to 1 rad/s and pitch and yaw 0.3 rad/s about the reference turn's
    /// rates (a slower roll cannot reverse the bank of the path's S-turns in a tailwind, where
    /// the ground turn asks for 30-38 deg), the three re-centrings (with an along-track airspeed
    /// bend, AirspeedHold) close the offsets the damped set leaves, and the position is weighed
    /// in the path's axes, across it ten times the along-track (PositionTracking): the clock
    /// of the re-timed reference is an estimate, the distance to the path is not. The specific
    /// total energy error is weighed too (energy_per_m2), so thrust answers a height or speed
    /// deficit the 1 s prediction would otherwise leave to the elevator. The course leads and the
    /// bank follows (course 3000 per rad^2, bank 100 per rad^2, the damped set's 1000 and 300): the
    /// bank reference is the coordinated bank of the path's turn at each stage, so a heavy bank
    /// weight holds the roll to the reference's schedule and forbids the lead a bank reversal needs
    /// (the path's S-turns reverse every 4 s) and the extra bank that closes an offset; in a
    /// crosswind the reference bank is also short by the crab angle's cosine. The optimizer was not
    /// the limit (G3-PCX and the cross-entropy method fly the old weights within 0.1 m of the GA).
    /// Across the path 10 per m^2 and the height 20, not 5 and 5: in 8 m/s and moderate
    /// turbulence the NMPC's error is its height (a metre of it weighed 5 costs little over the
    /// 1 s prediction against the pitch and airspeed that win it back from a gust), and the
    /// across-track weight keeps the S-turns in a tailwind (docs/wind_matrix.md, section 4).
    /// RMS distance to the path, 8 m/s from 225 / 0 / 270 deg and calm: 1.09 / 1.01 / 0.89 /
    /// 0.47 m with (1000, 300), 0.41 / 0.24 / 0.46 / 0.18 m with (3000, 100); bank 30 holds calm
    /// to 0.14 m but loses the tailwind turns (225 deg: max 8.4 m).
    /// Measured on the tracking task (300 s of the valley path, examples/tracking_task.cpp,
    /// docs/wind_matrix.md), RMS distance to the path at 2 Hz in 5 m/s from 270 deg: 1.21 m with
    /// the earlier receding set (roll 0.3 rad/s, NED position weights), 0.88 m with the roll at
    /// 1 rad/s, 0.60 m with pitch and yaw at 0.3 rad/s too; in calm air 0.69 m -> 0.49 m. At
    /// 1 Hz the receding set fails (25.8 m in the same wind): the prediction's last roll rate is
    /// what the next solve inherits.
    static AerosondeTrackingWeights for_solve_rate(double solve_hz)
    {
        AerosondeTrackingWeights w;
        if (solve_hz >= receding_solve_hz) {
            w.rate_limit_radps = Vec3(1.0, 0.3, 0.3);
            w.position_axes = PositionAxes::path;
            w.position_per_m2 = Vec3(1.0, 10.0, 20.0); // along, across, down
            w.pitch_from_measured_alpha = true;
            w.rates_about_reference_turn = true;
            w.convergence_time_s = 3.0;
            w.airspeed_convergence_time_s = 3.0;
            w.airspeed_per_mps2 = 2.0;
            w.energy_per_m2 = 1.0;
            w.airspeed_bend_floor_mps = 20.0;
            w.course_per_rad2 = 3000.0;
            w.bank_per_rad2 = 100.0;
        }
        return w;
    }
    /// The solve rate from which for_solve_rate gives the receding set.
    static constexpr double receding_solve_hz = 2.0;
};

/// The tracking cost for the Aerosonde about `trim_command` (the effort nominal); `grid` (may be
/// null) switches on the terrain barrier with +inf below `min_clearance_m`; `trim_alpha_rad` is the
/// pitch offset of the attitude reference.
inline TrackingCost aerosonde_tracking_cost(const Eigen::Vector4d& trim_command,
                                            const terrain::ElevationGrid* grid = nullptr, double min_clearance_m = 0.0,
                                            const AerosondeTrackingWeights& w = {}, double trim_alpha_rad = 0.0)
{
    TrackingCost c;
    c.get<PositionTracking>() = {w.position_per_m2, w.position_axes};
    c.get<CourseClimbTracking>() = {w.course_per_rad2, w.climb_per_rad2, w.convergence_time_s};
    c.get<AttitudeTracking>() = {
        w.bank_per_rad2, w.pitch_per_rad2, trim_alpha_rad, 9.81, w.pitch_from_measured_alpha, w.convergence_time_s};
    c.get<AirspeedHold>() = {w.airspeed_per_mps2, w.airspeed_convergence_time_s, w.energy_per_m2,
                             w.airspeed_bend_floor_mps};
    c.get<SideslipPenalty>().weight = w.sideslip_per_rad2;
    c.get<RateLimits>() = {w.rate_limit_radps, w.rate_excess_per_radps2, w.rates_about_reference_turn};
    c.get<AttitudeLimits>() = {w.max_bank_rad, w.max_pitch_rad, w.attitude_excess_per_rad2};
    c.get<CommandEffort>() = {w.effort_per_unit2, trim_command, w.effort_about_applied};
    c.get<SlopeEffort>().weight = w.slope_per_unit2;
    c.get<TerrainClearance>() = {grid, w.clearance_margin_m, min_clearance_m, w.clearance_per_m2};
    c.validate();
    return c;
}

} // namespace mms::control
