// mms/mission/sense_and_avoid.hpp — the sense & avoid supervisor of the closed loop (paper Fig. 1
// and section 5.2): before every NMPC solve it observes the obstacles with the spherical camera
// (sensing/detection.hpp), runs the mode logic (guidance/avoidance_modes.hpp) and sets the cost:
// tracking weights down and the feature term (control/feature_term.hpp) on while avoiding, both
// back when rejoining (with a re-sync of the reference to the closest point of the path); against
// a moving obstacle it also climbs or descends away from it (the vertical escape,
// SenseAndAvoidSettings::vertical_escape_m) by moving the reference window's altitude. It plugs
// into mission::ClosedLoop through its Supervisor hook (no second loop), adds the trajectory
// columns sigma_rad, zeta_rad, sigma_ref_rad, zeta_ref_rad, feature_err_rad, obstacle_range_m,
// mode/detection events, and a collision stop (the CG inside an obstacle's sphere).
//
// The controller's cost must hold a control::FeatureTerm (control::with_term adds one); its
// PositionTracking / CourseClimbTracking terms, when present, are scaled while avoiding.
// The sensor sees the plant's true state (the paper's noise-free navigation system); the range
// behind the prediction comes from the RangePolicy (sensing/detection.hpp; default: true range).
// Under RangeSource::tracked the camera is a real sensor (sensing/camera_measurement.hpp: frames at
// its rate, detection probability by range, bearing noise, angular size) and each non-cooperative
// obstacle's relative state is its bearings-only track with the looming cue
// (sensing/bearings_only_tracker.hpp; judged clear only while observable), started at its
// first detection, coasting through missed frames, "detected" while its last detection is at most
// track_timeout_s old. Under every source but true_range, a `cooperative` obstacle is known from its
// ADS-B-like reports (sensing/cooperative_source.hpp) instead. The frames and reports are taken in
// the per-step hook (stop(), every integration step) at their own rates; the sensors' noise is
// seeded by sensing_seed (mission::fly: the flight seed's stream 4).
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <tuple>
#include <type_traits>
#include <utility>
#include <vector>

#include "mms/control/cost_terms.hpp"
#include "mms/control/feature_term.hpp"
#include "mms/control/flight_sample.hpp"
#include "mms/control/reference_window.hpp"
#include "mms/core/angles.hpp"
#include "mms/core/error.hpp"
#include "mms/guidance/avoidance_modes.hpp"
#include "mms/guidance/reference.hpp"
#include "mms/mission/concepts.hpp" // CostWithTerm
#include "mms/mission/encounter_metrics.hpp"
#include "mms/mission/flight_log.hpp"
#include "mms/sensing/bearings_only_tracker.hpp"
#include "mms/sensing/camera_measurement.hpp"
#include "mms/sensing/cooperative_source.hpp"
#include "mms/sensing/detection.hpp"
#include "mms/terrain/elevation_grid.hpp"
#include "mms/terrain/segment_query.hpp"

namespace mms::mission {

/// The range source of a program's flag: tracked (the camera's bearings-only tracker) or oracle
/// (the simulator's truth, sensing::RangeSource::true_range: studies only).
inline sensing::RangeSource range_source_from_string(std::string_view name)
{
    if (name == "tracked") return sensing::RangeSource::tracked;
    MMS_CHECK(name == "oracle", "range source must be tracked or oracle, got '", std::string(name), "'");
    return sensing::RangeSource::true_range;
}

/// Which abeam side the feature reference puts the obstacle on.
enum class AvoidanceSide {
    fixed,   ///< the configured reference as given (the paper: (90, 90) deg, starboard)
    nearest, ///< zeta* = +-|zeta_ref| on the side the obstacle is seen at when avoidance starts
    /// Behind an intruder crossing the line of sight, else starboard, decided when avoidance starts
    /// (guidance::choose_passing_side).
    behind,
};

/// How the feature reference is set while avoiding.
enum class FeatureReferencePolicy {
    /// The configured reference throughout (the paper: f* = (90, 90) deg). Keeping an obstacle
    /// abeam at the range it was seen at holds that range: the aircraft turns ~90 deg at once and
    /// would circle the obstacle if tracking did not pull it back.
    constant,
    /// zeta* = the bearing the obstacle has from the nearest heading that passes it at
    /// R_c = radius + cone_margin * safety radius (guidance::passing_bearing, from the range
    /// policy's relative state): for a static obstacle asin(R_c / R), the edge of its collision
    /// cone (a tangent to the passing circle), reaching the paper's 90 deg at R = R_c (abeam at the
    /// passing distance) and moving aft inside it; for an intruder the velocity-obstacle edge.
    /// sigma is not weighed (the cone is horizontal; sigma* = 90 deg would steer the aircraft to
    /// the obstacle's altitude). zeta* is a bound here (FeatureTerm::zeta_one_sided): an obstacle
    /// already farther aft costs nothing, so the aircraft flies the tangent and passes instead of
    /// holding the obstacle abeam; and the feature is taken in the heading frame
    /// (FeatureTerm::level_frame), where the bearing of an obstacle below or above stays defined.
    safety_cone,
};

struct SenseAndAvoidSettings {
    sensing::SensorSettings sensor{};
    sensing::RangePolicy range{};
    guidance::AvoidanceSettings modes{};
    sensing::Feature reference = control::paper_feature_reference;
    /// Default behind: with fixed (and nearest) the aircraft turned away ahead of an intruder
    /// crossing from the right at 32-60 m/s closing and passed it at 56-106 m or hit it.
    AvoidanceSide side = AvoidanceSide::behind;
    /// Default safety_cone: the paper's constant (90, 90) deg was measured to turn ~90 deg at
    /// detection and then chatter between avoiding and rejoining or circle the obstacle
    /// (examples/collision_avoidance.cpp --reference paper; tests/sensing/sense_and_avoid.test.cpp).
    FeatureReferencePolicy reference_policy = FeatureReferencePolicy::safety_cone;
    /// safety_cone: passing distance / safety radius (>= 1: margin). 1.5: at 1.25 the Aerosonde
    /// passed obstacles 50 m off the path and detected at 1 km at 135-144 m (< 150 m).
    double cone_margin = 1.5;
    /// The feature term's weights while avoiding [per rad^2], against position tracking weights of
    /// ~1 per m^2 (control::aerosonde_tracking_cost) scaled by tracking_scale_avoiding. 300 and 0.2
    /// were chosen on the Aerosonde (examples/collision_avoidance.cpp sweep: 1e3-1e4 throws it into
    /// violent manoeuvres against its rate and attitude penalties, 30 lets tracking cut the cone).
    double sigma_weight = 300.0, zeta_weight = 300.0;
    /// Factor on the tracking terms' weights while avoiding ("tracking down"); 1 when tracking and
    /// rejoining. Not 0: with the cone bound satisfied, tracking is what keeps the heading (at 0
    /// the heading wanders, measured on the point mass; at 0.05 the Aerosonde flew on away).
    double tracking_scale_avoiding = 0.2;
    /// false: detect, run the modes and log, but never touch the cost (the no-avoidance baseline).
    bool steer = true;
    /// A collision course is also judged along the planned path ahead (Threat::intent_cpa, from
    /// the path's point closest to the aircraft, over the look-ahead), not only on the present
    /// course. Why: the encounter campaign's mission 228 (an intruder overtaking from behind at
    /// 52 m/s, seen 51 s before its CPA) passed 161 m from the centre on the present course, just
    /// outside the protected volume, for 36 s while the path ahead led to an NMAC; the avoidance
    /// started 15 s before the CPA beside terrain that left no room. false: the present course only.
    bool judge_along_plan = true;
    /// When no course of the cone clears the terrain (keep_terrain_clear's last step), the
    /// aircraft heads back to the planned path (verified clear of the terrain at its altitude)
    /// if the line to it clears the terrain better than the cone's clearest course: terrain
    /// before traffic, as TAWS warnings take precedence over TCAS. Why: campaign --encounters
    /// mission 574 (an intruder alongside at ~250 m for 40 s) flew the cone's clearest course
    /// 200-280 m off a path climbing at full throttle, fell 40 m below it and hit the rising
    /// ground. false: the cone's clearest course and a climb only.
    bool terrain_back_to_path = true;
    /// ... unless that way is a collision course whose CPA comes sooner than this [s]: then no
    /// time is left to turn away from it on the path (a static obstacle on the path just ahead).
    /// A later one is met from the path, once the terrain is cleared: 574's intruder, whose CPA
    /// along the path was 45 s away, is passed at 156.6 m (with a guard against any collision
    /// course on the way back, 574 ended on the terrain again).
    double back_to_path_min_cpa_s = 15.0;
    /// ... and only when the cone's clearest course clears the terrain by less than this [m] (the
    /// default mission's promise: 100 m planned less the corridor's 50 m allowance): a course a
    /// few metres short of terrain_side_margin_m is flown with the climb, not left for the path.
    /// Why: campaign mission 73's cone course cleared by 94.9 m, the path 304 m; back to the
    /// path, where the intruder's CPA lay 28 s ahead, it became an NMAC at 27.9 m.
    double back_to_path_below_m = 50.0;
    /// Rejoin glide: while rejoining, the reference window is the path shifted by the offset the
    /// aircraft had from it when the rejoin started, decaying as exp(-t / tau) [s]; 0: the path
    /// itself. Why: with the paper's 1 s horizon the NMPC sees a 200 m step back to the path as
    /// one huge position error and weaves across the path (measured on the Aerosonde); a glide
    /// keeps the error small. tau = 8 s brings a 200 m offset under 10 m in ~24 s.
    double rejoin_time_constant_s = 8.0;
    /// How each obstacle's encounter is judged (NMAC, well clear; SenseAndAvoidSummary::encounters).
    EncounterThresholds encounter{};
    /// The behind side is kept only if the straight line along its heading clears the terrain by
    /// terrain_side_margin_m over terrain_side_look_ahead_m (at the own altitude); else the other
    /// side when it clears more. Why: an intruder from over the valley wall, passed behind, turned
    /// the aircraft into the wall (two intruders in sequence, measured: terrain contact at 157 s).
    /// The same test runs at every solve while avoiding, along the cone's course being flown
    /// (keep_terrain_clear: the course turned further from the obstacle by up to 90 deg, the
    /// other side, further on, the descent ended, else the clearest course and a climb). Why: once chosen, nothing
    /// looked at the terrain again, and three long avoidances flew a level course into a valley wall that stood
    /// 300-1000 m above them within 1 km (campaign --encounters --range-source tracked, missions 429, 565, 597: terrain
    /// contact 3-4 s after the rejoin, the NMPC's 1 s horizon too short to clear it). 0: no terrain test.
    double terrain_side_look_ahead_m = 1000.0, terrain_side_margin_m = 100.0;
    /// Vertical escape from a moving obstacle (an intruder): while avoiding one predicted to pass
    /// within vertical_escape_m of the own altitude at its CPA, the reference window's altitude is
    /// moved away from it, ramped at vertical_escape_rate_mps up to vertical_escape_m, on top of
    /// the horizontal passing. The direction (climb, descend, or none) is chosen when its avoidance
    /// starts, by the vertical miss each gives at the predicted CPA with the offset reachable by
    /// then; descending only where the level line ahead clears the terrain by
    /// terrain_descent_margin_m after the descent. Why: a horizontal turn cannot open the miss in time
    /// against an intruder from the beam or behind that is faster than the Aerosonde (a 25 deg bank
    /// turns 10 deg/s), while an NMAC needs less than 100 ft (30.5 m) of vertical separation: 60 m
    /// of climb at 2.5 m/s (6 deg at 25 m/s, the planner's climb limit) takes 24 s. Static
    /// obstacles are passed horizontally (the cone always passes them; which count as static:
    /// vertical_escape_credible_only). 0: off.
    double vertical_escape_m = 60.0, vertical_escape_rate_mps = 2.5;
    /// A descent is chosen only where the level line ahead, lowered by the descent it adds by the
    /// CPA, clears the terrain by this much (the side choice's terrain_side_margin_m, the planned
    /// clearance, is kept for the courses). Why less than that: the terrain barrier of the NMPC
    /// is at half the planned clearance (50 m), and an intruder seen late, 4-6 s before its CPA
    /// and 25-30 m above, is missed by 100 ft only with the 6-15 m of descent that time allows:
    /// at 100 m the terrain 90-110 m below forbade it (the encounter campaign's mission 48: an
    /// NMAC at 31.2 m; 63.7 m, 62.3 m vertical, at 75 m). 75 m keeps the barrier 25 m below the
    /// descent's end: the corridor's 20 m vertical band of tracking error and 5 m to spare. The
    /// look-ahead over the avoidance flown (keep_terrain_clear) still holds the whole descent to
    /// terrain_side_margin_m along the course, and ends it where no course clears that.
    double terrain_descent_margin_m = 75.0;
    /// true: the escape only for an obstacle whose own estimate moves beyond doubt
    /// (estimate_moving: a track's moment-matched velocity above 0.5 m/s by two of its sigmas),
    /// judged again while a track is young. false (the default, as before): any whose most urgent
    /// credible estimate shows 0.5 m/s. Why not the default yet: it keeps the default mission's
    /// static obstacle, seen by the camera (--range-source tracked), from the 60 m climb its young
    /// track's noise started, but that climb was what kept the lingering avoidance that follows
    /// (the track stays unobservable; re-planned at 82.5 s) clear of the valley wall: level, it
    /// passes the terrain at 29.6 m, inside the 50 m promised (139 m with the climb). With the
    /// terrain look-ahead over the avoidance flown (keep_terrain_clear) it is ok on with 213 m
    /// (the other side taken at 68.5 s); the encounter campaigns with it on were not measured, so
    /// it stays off.
    bool vertical_escape_credible_only = false;
    /// While avoiding an obstacle that moves beyond doubt (its speed above 0.5 m/s by two of its
    /// track's velocity sigmas: credibly_moving; the vertical escape then judged for it, climbing,
    /// descending or level), the height's tracking weights (PositionTracking's down axis,
    /// CourseClimbTracking's climb) keep their nominal values instead of tracking_scale_avoiding:
    /// the cone is horizontal, and the height is the escape's (or the path's) to hold. Why: scaled
    /// down with the rest, the NMPC paid for the hard turn with height, towards an intruder
    /// passing below: told to climb, the Aerosonde sank 18 m in a 50 deg bank, from 52 m above a
    /// 59 m/s beam intruder to 30 m (an NMAC the unmitigated flight did not have: campaign
    /// --encounters, mission 10). false: every tracking weight scaled (as before).
    bool hold_height_avoiding = true;
    /// Under the safety cone, an obstacle avoided alone that moves beyond doubt (credibly_moving)
    /// and whose horizontal range opens (past its CPA) is held at its present bearing rather than
    /// turned further aft (update_reference). A static obstacle keeps the cone's bound: held past
    /// it, the default mission in 12 m/s from 45 deg + light turbulence passed it at 144.5 m
    /// (151.0 m with the bound). false: the cone's bound throughout (as before).
    bool hold_course_past_cpa = true;
    /// The camera as a real sensor and the tracker behind it (range source `tracked`; the tracker's
    /// assumed bearing noise is its own setting, 3 mrad as the camera's by default), and the
    /// cooperative traffic's reports (every source but true_range).
    sensing::CameraSettings camera{};
    sensing::TrackerSettings tracker{};
    sensing::CooperativeSettings cooperative{};
    /// A track counts as a detection while its last detection is at most this old [s] (20 frames
    /// at 10 Hz: at the default p_d a close obstacle is never lost, one near 2 km comes and goes);
    /// a track with no detection for track_drop_s is dropped and started afresh at the next one.
    double track_timeout_s = 2.0, track_drop_s = 10.0;
    /// A tracked obstacle is given to the mode logic and the feature term as the most urgent EKF of
    /// its bank with at least this weight that is on a collision course, else as the bank's mean.
    /// Why: on a collision course the bearing stands still and the range stays unobservable until
    /// the aircraft manoeuvres; the mean alone (a range prior's middle, the intruder's velocity
    /// prior 0) put the CPA beyond the look-ahead and started the avoidance 67 s after the
    /// detection where the oracle started at once (campaign --encounters mission 3).
    double credible_weight = 0.05;
    /// While a tracked obstacle's track is not observable, each credible EKF is also tested with
    /// its velocity along the line of sight (what the bearings do not see) closing faster by
    /// young_track_sigmas of that EKF's own uncertainty along it, the intruder's speed at most
    /// young_track_max_speed_mps (the encounter campaign draws up to 60 m/s), its velocity across
    /// the line of sight (what the bearings do see) kept; the earlier collision course of the two
    /// is the threat. Why: a constant bearing fits an intruder on a collision course and one pacing
    /// the own ship alike, and from the velocity prior's mean (0) every EKF took the pacing one:
    /// two intruders closing at ~40 m/s from ~2 km were avoided 9.5 and 10 s after their first
    /// detection where the oracle avoided them at once (campaign --encounters, missions 42 and 45).
    /// 0 sigmas: the EKFs' means only.
    /// The test starts once the track is young_track_after_s old (0: at its first detection). At
    /// the first frame the bank's nearest EKFs (a few hundred metres for an intruder seen at
    /// 1.9 km) are still credible and, closing faster, can turn the aircraft hard at once (63 deg,
    /// into the valley floor later: encounter mission 36). Measured on the encounter campaign's
    /// first 50 missions (docs/campaign.md): 0 s, 2 NMACs and that terrain contact; 1 s, no
    /// terrain contact but 6 NMACs (the late detections lose the second). 0 is the default; since
    /// the size's likelihood rules those EKFs out at the first frame
    /// (sensing::TrackerSettings::size_weight_exponent), 0 s has no terrain contact there either.
    double young_track_sigmas = 2.0, young_track_max_speed_mps = 60.0, young_track_after_s = 0.0;
    /// The vertical escape's direction (climb, descend, none) is chosen by its worst case over the
    /// obstacle's height at its CPA within vertical_support_sigmas of the estimate's uncertainty
    /// (a tracked obstacle's covariance; the oracle's and the reports' are taken as exact), and
    /// while the track is not observable it is chosen again at each solve, kept unless another is
    /// better in the worst case. Why: 0.5 s after a first detection the track put a descending
    /// intruder 30 m above at its CPA (truth: 33 m below) and the aircraft descended into it
    /// (campaign --encounters mission 43). 0: the credible estimate the mode logic was given,
    /// chosen once (as before).
    double vertical_support_sigmas = 1.0;
    /// The vertical escape's direction is judged over the whole encounter the avoidance flies, not
    /// at the CPA of the present course alone: from that CPA to the CPA of the passing course (the
    /// side's heading change at the first choice, the cone's course at a re-choice), the worst
    /// vertical miss of the span; and against a moving obstacle (credibly_moving) it is judged
    /// again at each solve while avoiding it (kept unless another direction is better in the worst
    /// case), as the turn flown moves the CPA. Why: the horizontal passing slows the closing (a
    /// faster intruder put astern, or followed behind), which moves the CPA seconds later, and a
    /// descending intruder comes down to the own altitude meanwhile: one predicted 65 m above at
    /// its CPA in 9.4 s (no escape) was passed 27.7 m vertically 16 s later, and one 40 m above
    /// at 31 s, 32 m vertically 49 s later, both NMACs the unmitigated flights did not have
    /// (campaign --encounters, missions 219 and 505). false: at the present course's CPA, chosen
    /// once for a known velocity (as before). Default false: on, the default mission under the
    /// tracker (a static obstacle whose young track passes credibly_moving) re-chose its escape
    /// every 1-2 s and ended in a corridor violation (`io: mission valley-tracked`), and the
    /// first 50 encounter missions under the oracle had one NMAC more (docs/campaign.md).
    bool vertical_over_encounter = false;
    /// The tracker fuses the camera's angular size of each obstacle (the looming cue,
    /// sensing/bearings_only_tracker.hpp update_size) besides its bearing. false: bearings only.
    bool looming = true;
    /// A tracked obstacle's track is observable while its range 1-sigma is at most
    /// observable_range_fraction of the range and its velocity 1-sigma (worst direction) at most
    /// observable_velocity_sigma_mps; the mode logic judges only an observable obstacle clear
    /// (guidance::Threat::observable). Why: on a constant bearing the bearings-only range is the
    /// prior's, and during the avoidance turn its estimate swung: a static obstacle 2 km ahead was
    /// taken as pacing at ~40 m/s, judged clear and flown into (the default mission, hit at 122 s).
    double observable_range_fraction = 0.2, observable_velocity_sigma_mps = 5.0;
    std::uint64_t sensing_seed = 1; ///< the camera's and the reports' noise

    void validate() const
    {
        camera.validate();
        tracker.validate();
        cooperative.validate();
        require_positive(track_timeout_s, "sense & avoid track_timeout_s");
        require_positive(observable_range_fraction, "sense & avoid observable_range_fraction");
        require_positive(observable_velocity_sigma_mps, "sense & avoid observable_velocity_sigma_mps");
        MMS_CHECK(std::isfinite(young_track_sigmas) && young_track_sigmas >= 0.0 &&
                      std::isfinite(young_track_max_speed_mps) && young_track_max_speed_mps >= 0.0 &&
                      std::isfinite(young_track_after_s) && young_track_after_s >= 0.0 &&
                      std::isfinite(vertical_support_sigmas) && vertical_support_sigmas >= 0.0,
                  "sense & avoid: young_track_sigmas, young_track_max_speed_mps, young_track_after_s and "
                  "vertical_support_sigmas must be finite and >= 0, got ",
                  young_track_sigmas, ", ", young_track_max_speed_mps, ", ", young_track_after_s, ", ",
                  vertical_support_sigmas);
        MMS_CHECK(credible_weight >= 0.0 && credible_weight <= 1.0,
                  "sense & avoid credible_weight must be in [0, 1], got ", credible_weight);
        MMS_CHECK(std::isfinite(track_drop_s) && track_drop_s >= track_timeout_s,
                  "sense & avoid track_drop_s must be finite and >= track_timeout_s, got ", track_drop_s);
        encounter.validate();
        sensor.validate();
        range.validate();
        modes.validate();
        MMS_CHECK(std::isfinite(tracking_scale_avoiding) && tracking_scale_avoiding >= 0.0,
                  "sense & avoid: tracking_scale_avoiding must be finite and >= 0, got ", tracking_scale_avoiding);
        MMS_CHECK(std::isfinite(rejoin_time_constant_s) && rejoin_time_constant_s >= 0.0,
                  "sense & avoid: rejoin_time_constant_s must be finite and >= 0, got ", rejoin_time_constant_s);
        MMS_CHECK(std::isfinite(terrain_side_look_ahead_m) && terrain_side_look_ahead_m >= 0.0 &&
                      std::isfinite(terrain_side_margin_m) && terrain_side_margin_m >= 0.0,
                  "sense & avoid: terrain_side_look_ahead_m and terrain_side_margin_m must be finite and >= 0, got ",
                  terrain_side_look_ahead_m, ", ", terrain_side_margin_m);
        MMS_CHECK(std::isfinite(back_to_path_min_cpa_s) && back_to_path_min_cpa_s >= 0.0 &&
                      std::isfinite(back_to_path_below_m),
                  "sense & avoid: back_to_path_min_cpa_s must be finite and >= 0 and back_to_path_below_m finite, got ",
                  back_to_path_min_cpa_s, ", ", back_to_path_below_m);
        MMS_CHECK(std::isfinite(terrain_descent_margin_m) && terrain_descent_margin_m >= 0.0,
                  "sense & avoid: terrain_descent_margin_m must be finite and >= 0, got ", terrain_descent_margin_m);
        MMS_CHECK(
            std::isfinite(vertical_escape_m) && vertical_escape_m >= 0.0 && std::isfinite(vertical_escape_rate_mps) &&
                vertical_escape_rate_mps > 0.0,
            "sense & avoid: vertical_escape_m must be finite and >= 0 and vertical_escape_rate_mps finite and > 0, "
            "got ",
            vertical_escape_m, ", ", vertical_escape_rate_mps);
        MMS_CHECK(std::isfinite(cone_margin) && cone_margin >= 1.0,
                  "sense & avoid: cone_margin must be finite and >= 1, got ", cone_margin);
        control::FeatureTerm probe;
        probe.reference = reference;
        probe.sigma_weight = sigma_weight;
        probe.zeta_weight = zeta_weight;
        probe.validate();
    }
};

/// One obstacle's sensing over a flight: what the solves were given against the truth.
struct SensingRecord {
    int obstacle_id = 0;
    sensing::RangeSource source = sensing::RangeSource::true_range;
    int frames = 0, detections = 0, reports = 0; ///< camera frames taken, detections among them; reports heard
    int solves = 0; ///< solves that had an estimate of it
    double range_error_sq_sum_m2 = 0.0; ///< sum over those solves of (estimated - true range)^2
    double max_abs_range_error_m = 0.0;
    double first_estimate_t_s = std::numeric_limits<double>::quiet_NaN();
    double first_estimate_range_m = std::numeric_limits<double>::quiet_NaN(); ///< true range then

    [[nodiscard]] double rms_range_error_m() const noexcept
    {
        return solves > 0 ? std::sqrt(range_error_sq_sum_m2 / solves) : std::numeric_limits<double>::quiet_NaN();
    }
};

/// What the avoidance did, for summary.json and the closing note.
struct SenseAndAvoidSummary {
    double min_separation_m = std::numeric_limits<double>::infinity(); ///< to any obstacle's surface
    int min_separation_obstacle = -1;
    double min_separation_t_s = 0.0;
    double first_detection_t_s = std::numeric_limits<double>::quiet_NaN();
    double avoid_start_t_s = std::numeric_limits<double>::quiet_NaN();
    double rejoin_start_t_s = std::numeric_limits<double>::quiet_NaN(); ///< avoiding -> rejoining
    double tracking_again_t_s = std::numeric_limits<double>::quiet_NaN(); ///< rejoining -> tracking
    bool collided = false;
    /// Feature error norm [rad] at each solve while avoiding (t, error), as the term weighs it
    /// (one-sided under the cone policy): the paper's Fig. 10.
    std::vector<std::pair<double, double>> avoiding_feature_error;
    /// Per obstacle, in the order given: the closest approach, NMAC and loss of well clear (true
    /// state, every integration step).
    std::vector<EncounterRecord> encounters;
    /// Per obstacle, in the order given: what its sensor gave (frames and detections of the camera,
    /// or reports) and the range error of the estimate the solves used.
    std::vector<SensingRecord> sensing;
    /// What the avoidance promises (its protection, guidance::AvoidanceSettings), and so what a
    /// verdict holds the flight to: under the safety radius no obstacle's surface nearer than
    /// `promised_separation_m`; under well clear no encounter that lost well clear.
    guidance::Protection protection = guidance::Protection::safety_radius;
    double promised_separation_m = 0.0;
    [[nodiscard]] bool separation_kept() const noexcept
    {
        if (protection == guidance::Protection::well_clear)
            return std::none_of(encounters.begin(), encounters.end(),
                                [](const EncounterRecord& e) { return e.lost_well_clear; });
        return !(min_separation_m < promised_separation_m);
    }
};

/// The supervisor. `obstacles` in the local frame; `terrain` (optional) occludes the camera.
class SenseAndAvoid {
public:
    SenseAndAvoid(std::vector<sensing::Obstacle> obstacles, SenseAndAvoidSettings settings = {},
                  const terrain::ElevationGrid* terrain = nullptr)
        : obstacles_(std::move(obstacles)), s_(std::move(settings)), terrain_(terrain), logic_(s_.modes)
    {
        s_.validate();
        for (const auto& o : obstacles_) o.validate();
        seen_.assign(obstacles_.size(), false);
        sensed_.assign(obstacles_.size(), Sensed{});
        reference_ = s_.reference;
        sum_.protection = s_.modes.protection;
        sum_.promised_separation_m = s_.modes.safety_radius_m;
        for (const auto& o : obstacles_) {
            sum_.encounters.push_back({.obstacle_id = o.id});
            sum_.sensing.push_back({.obstacle_id = o.id, .source = source_of(o)});
        }
    }

    /// Where obstacle o's relative state comes from under these settings.
    [[nodiscard]] sensing::RangeSource source_of(const sensing::Obstacle& o) const noexcept
    {
        if (o.cooperative && s_.range.source != sensing::RangeSource::true_range)
            return sensing::RangeSource::cooperative;
        return s_.range.source;
    }

    [[nodiscard]] guidance::AvoidanceMode mode() const noexcept { return logic_.mode(); }
    [[nodiscard]] const guidance::AvoidanceModeLogic& logic() const noexcept { return logic_; }
    [[nodiscard]] const SenseAndAvoidSummary& summary() const noexcept { return sum_; }
    [[nodiscard]] const std::vector<sensing::Obstacle>& obstacles() const noexcept { return obstacles_; }
    [[nodiscard]] const SenseAndAvoidSettings& settings() const noexcept { return s_; }
    /// The feature reference in force (after the side choice).
    [[nodiscard]] const sensing::Feature& reference() const noexcept { return reference_; }
    /// The detected obstacles' threats at the last solve, as the mode logic was given them (from
    /// the range source's estimate, not the truth).
    [[nodiscard]] std::span<const guidance::Threat> threats() const noexcept { return threats_; }

    /// The closed loop now follows another path (re-planning, mission/replanning.hpp), which starts
    /// at the aircraft: a rejoin glide in progress has no offset left to decay.
    void path_switched() noexcept { rejoin_offset_ned_ = Vec3::Zero(); }

    /// The ClosedLoop hook: detect, run the mode logic, set the cost for this solve.
    template <class Ctx>
    void before_solve(Ctx& ctx)
    {
        using Cost = std::remove_cvref_t<decltype(ctx.controller.cost())>;
        static_assert(CostWithTerm<Cost, control::FeatureTerm>,
                      "SenseAndAvoid: the controller's cost needs a control::FeatureTerm (control::with_term)");
        const sensing::OwnShip own = own_ship(ctx.flight);
        threats_.clear();
        detections_.clear();
        // The path's course at the own ground speed: what the rejoin will fly.
        const control::ReferencePoint& r0 = ctx.reference.points.front();
        const Vec3 path_velocity = own.velocity_ned().norm() * ned_from_local(direction_local(r0.course, r0.climb));
        // The planned path ahead of the aircraft (its intent) as displacements from its CG.
        if ((s_.judge_along_plan || (s_.terrain_back_to_path && terrain_ != nullptr)) && !obstacles_.empty()) {
            ctx.path_reference.ahead_from_closest(
                own.position_ned, ctx.path_reference.path_time(ctx.t_s), intent_step_s,
                static_cast<int>(std::ceil(s_.modes.look_ahead_s / intent_step_s)), intent_ahead_);
            for (Vec3& a : intent_ahead_) a -= own.position_ned;
        }
        for (std::size_t i = 0; i < obstacles_.size(); ++i) {
            const sensing::Obstacle& ob = obstacles_[i];
            const sensing::Detection d = sensing::observe(ob, ctx.t_s, own, s_.sensor, terrain_);
            const std::optional<sensing::RelativeEstimate> est = estimate_of(i, d, own, ctx.t_s);
            const bool detected = est.has_value();
            if (detected != seen_[i]) {
                seen_[i] = detected;
                const std::string why = source_of(ob) == sensing::RangeSource::tracked ? "no detection for a while"
                                        : source_of(ob) == sensing::RangeSource::cooperative
                                            ? "no recent report"
                                            : sensing::to_string(d.visibility);
                ctx.events.add(ctx.t_s, "detection",
                               mms::detail::concat("obstacle ", ob.id, detected ? " detected" : " lost (",
                                                   detected ? "" : why, detected ? "" : ")", " at ",
                                                   guidance::detail::one_decimal(d.true_range_m), " m"));
                if (detected && std::isnan(sum_.first_detection_t_s)) sum_.first_detection_t_s = ctx.t_s;
            }
            if (!detected) continue;
            record_estimate(i, *est, d, ctx.t_s);
            const bool obs = observable(i, own, ctx.t_s);
            const sensing::RelativeEstimate e = most_urgent_credible(i, *est, own, path_velocity, ctx.t_s, obs);
            threats_.push_back(threat_of(i, e.relative_ned, e.velocity_ned, own, path_velocity));
            threats_.back().observable = obs;
            threats_.back().moving = estimate_moving(i, e, own, ctx.t_s);
            // Whether the avoidance may end is judged on the rejoin it would start (a static
            // obstacle; a moving one's future position is the estimate's to guess).
            if (s_.steer && logic_.mode() == guidance::AvoidanceMode::avoiding && !credibly_moving(i, e, own, ctx.t_s))
                judge_rejoin(threats_.back(), ctx.path_reference, ctx.t_s, own.position_ned);
            detections_.push_back({d, e, i});
        }
        const double cross_track =
            ctx.path_reference.distance_near(own.position_ned, ctx.path_reference.path_time(ctx.t_s));
        const std::size_t before = logic_.transitions().size();
        const guidance::AvoidanceMode from = logic_.mode();
        logic_.update(ctx.t_s, threats_, cross_track);
        const guidance::AvoidanceMode to = logic_.mode();
        // The side is decided once, at the avoid transition (no flip mid-way), and logged with it.
        std::string side_reason;
        // The own height over the path's altitude (the window as filled from the path).
        const double above_path = ctx.reference.points.front().position_ned.z() - own.position_ned.z();
        // The path's own climb there (m/s up): the escape's offsets ride on it.
        const double path_climb_mps =
            control::ground_speed_of(ctx.reference.points.front()) * std::sin(ctx.reference.points.front().climb);
        // choose_vertical after choose_side (it tests the terrain along the side's heading): two
        // statements, as operands and arguments are not sequenced.
        if (to == guidance::AvoidanceMode::avoiding && from != guidance::AvoidanceMode::avoiding)
            if (const Seen* act = active_seen()) {
                side_reason = choose_side(*act, own);
                side_reason += choose_vertical(*act, own, above_path, path_climb_mps, ctx.t_s, true);
            }
        // A more urgent obstacle took over: its side is chosen afresh (the last one's side can
        // be the wrong one for it), once, and logged.
        if (to == guidance::AvoidanceMode::avoiding && from == guidance::AvoidanceMode::avoiding &&
            logic_.active_obstacle() != side_obstacle_)
            if (const Seen* act = active_seen()) {
                const std::string side = choose_side(*act, own);
                const std::string vertical = choose_vertical(*act, own, above_path, path_climb_mps, ctx.t_s, true);
                ctx.events.add(ctx.t_s, "mode",
                               mms::detail::concat("avoiding: obstacle ", obstacles_[act->index].id,
                                                   " is now the most urgent", side, vertical));
            }
        // A direction chosen from a track not yet observable is chosen again as the track grows,
        // and against a moving obstacle as the turn flown moves its CPA (vertical_over_encounter;
        // kept unless another is better in the worst case), and each change is logged.
        if (to == guidance::AvoidanceMode::avoiding && from == guidance::AvoidanceMode::avoiding &&
            logic_.active_obstacle() == side_obstacle_)
            if (const Seen* act = active_seen();
                act != nullptr && (vertical_provisional_ || (s_.vertical_over_encounter && vertical_judged_))) {
                const double before_target = vertical_target_m_;
                const std::string vertical =
                    choose_vertical(*act, own, above_path, path_climb_mps, ctx.t_s, false, before_target);
                if (vertical_target_m_ != before_target)
                    ctx.events.add(ctx.t_s, "mode",
                                   mms::detail::concat("avoiding: vertical escape from obstacle ",
                                                       obstacles_[act->index].id, " chosen again", vertical));
            }
        if (to != guidance::AvoidanceMode::avoiding) {
            side_obstacle_.reset();
            vertical_provisional_ = false;
            vertical_judged_ = false;
            vertical_target_m_ = vertical_now_m_ = 0.0; // the rejoin glide takes the aircraft back
            vertical_t_s_ = std::numeric_limits<double>::quiet_NaN();
            terrain_action_ = TerrainAction::none;
            terrain_no_descent_ = terrain_side_flipped_ = false;
        }
        for (std::size_t k = before; k < logic_.transitions().size(); ++k) {
            guidance::ModeTransition tr = logic_.transitions()[k];
            if (tr.to == guidance::AvoidanceMode::avoiding && !side_reason.empty()) tr.reason += side_reason;
            log_transition(ctx, tr);
        }
        if (from == guidance::AvoidanceMode::avoiding && to == guidance::AvoidanceMode::rejoining) {
            // Back to the path from where the aircraft is, not from where the timed reference went.
            ctx.path_reference.resync(ctx.t_s, own.position_ned);
            ctx.path_reference.fill(ctx.t_s, own.position_ned, ctx.controller.steps(), ctx.controller.dt(),
                                    ctx.reference);
            ctx.events.add(ctx.t_s, "resync", "rejoin from the closest point of the path");
            rejoin_t0_ = ctx.t_s;
            rejoin_offset_ned_ = own.position_ned - ctx.reference.points.front().position_ned;
        }
        if (s_.steer && to == guidance::AvoidanceMode::rejoining && s_.rejoin_time_constant_s > 0.0)
            for (auto& p : ctx.reference.points)
                p.position_ned += rejoin_glide_offset(p.t_s - rejoin_t0_, rejoin_offset_ned_);
        if (to == guidance::AvoidanceMode::avoiding) escape_vertically(ctx.t_s, ctx.reference);
        configure_cost(ctx, own, to);
    }

    /// Extra trajectory columns (the output schema of docs/ARCHITECTURE.md: units in the names).
    [[nodiscard]] std::vector<std::string> columns() const
    {
        return {"sigma_rad", "zeta_rad", "sigma_ref_rad", "zeta_ref_rad", "feature_err_rad", "obstacle_range_m"};
    }

    /// Per-step log: the feature of the obstacle being avoided (else the nearest detected one; NaN
    /// when none is detected), the reference, the error norm, and the true range.
    template <class View>
    void log(const View& v, std::span<double> out)
    {
        const double nan = std::numeric_limits<double>::quiet_NaN();
        for (double& x : out) x = nan;
        out[2] = reference_.sigma;
        out[3] = reference_.zeta;
        const sensing::OwnShip own = own_ship(v.flight);
        const std::optional<std::size_t> i = logged_obstacle(v.t_s, own);
        if (!i) return;
        const sensing::Detection d = sensing::observe(obstacles_[*i], v.t_s, own, s_.sensor, terrain_);
        out[0] = d.feature.sigma;
        out[1] = d.feature.zeta;
        out[4] = shown_error(d.feature);
        out[5] = d.true_range_m;
    }

    /// The per-step hook: the sensors' frames and reports due at this step (tracked and cooperative
    /// sources), then the collision stop: the CG inside an obstacle's sphere (truth). Also tracks
    /// the minimum separation.
    template <class View>
    std::optional<std::string> stop(const View& v)
    {
        sense(v.t_s, own_ship(v.flight));
        const Vec3 cg = v.flight.position_ned;
        const double dt = std::isfinite(last_stop_t_) ? v.t_s - last_stop_t_ : 0.0;
        last_stop_t_ = v.t_s;
        for (std::size_t i = 0; i < obstacles_.size(); ++i) {
            const sensing::Obstacle& ob = obstacles_[i];
            const Vec3 rel = ned_from_local(ob.position_at(v.t_s)) - cg;
            sum_.encounters[i].add(v.t_s, dt, rel, s_.encounter);
            const double sep = rel.norm() - ob.radius_m;
            if (sep < sum_.min_separation_m) {
                sum_.min_separation_m = sep;
                sum_.min_separation_obstacle = ob.id;
                sum_.min_separation_t_s = v.t_s;
            }
            if (sep < 0.0) {
                sum_.collided = true;
                return mms::detail::concat("collision with obstacle ", ob.id, " (", guidance::detail::one_decimal(-sep),
                                           " m inside its ", ob.radius_m, " m radius)");
            }
        }
        return std::nullopt;
    }

private:
    /// One obstacle's sensor state: its bearings-only track, or its last cooperative report.
    struct Sensed {
        std::optional<sensing::BearingsOnlyTracker> track;
        double last_detection_t_s = -std::numeric_limits<double>::infinity();
        double track_start_t_s = 0.0; ///< the track's first detection
        std::int64_t next_frame = 0;
        std::optional<sensing::CooperativeReport> report;
        std::int64_t next_report = 0;
    };

    /// The frames and reports due at time t (every integration step calls this).
    void sense(double t, const sensing::OwnShip& own)
    {
        for (std::size_t i = 0; i < obstacles_.size(); ++i) {
            const sensing::Obstacle& ob = obstacles_[i];
            Sensed& s = sensed_[i];
            SensingRecord& rec = sum_.sensing[i];
            switch (source_of(ob)) {
            case sensing::RangeSource::cooperative:
                for (; static_cast<double>(s.next_report) / s_.cooperative.update_hz <= t + 1e-9; ++s.next_report)
                    if (auto r = sensing::cooperative_report(ob, s.next_report, own.position_ned, s_.cooperative,
                                                             s_.sensing_seed)) {
                        s.report = *r;
                        ++rec.reports;
                    }
                break;
            case sensing::RangeSource::tracked: {
                const std::int64_t k = sensing::frame_index(t, s_.camera);
                if (k < s.next_frame) break;
                s.next_frame = k + 1;
                ++rec.frames;
                const sensing::Detection d = sensing::observe(ob, t, own, s_.sensor, terrain_);
                const sensing::BearingMeasurement m = sensing::measure_bearing(d, own, k, s_.camera, s_.sensing_seed);
                if (s.track && t - s.last_detection_t_s > s_.track_drop_s) s.track.reset();
                if (!m.detected) {
                    if (s.track) s.track->predict(t, own.position_ned); // coast through the missed frame
                    break;
                }
                ++rec.detections;
                if (!s.track) {
                    s.track.emplace(s_.tracker);
                    s.track->initialise(t, m.unit_ned, own.position_ned);
                    s.track_start_t_s = t;
                } else {
                    s.track->predict(t, own.position_ned);
                    s.track->update(m.unit_ned);
                }
                // The looming cue: the disc's angular size, with the obstacle's known radius.
                if (s_.looming && ob.radius_m > 0.0) s.track->update_size(m.angular_radius_rad, ob.radius_m);
                s.last_detection_t_s = t;
                break;
            }
            case sensing::RangeSource::true_range:
            case sensing::RangeSource::assumed:
            case sensing::RangeSource::estimated: break; // one detection at each solve: no sensor state
            }
        }
    }

    /// The relative state the solve at t may use for obstacle i (empty: not detected), from its
    /// source: the geometry's detection and the range policy, its track, or its reports.
    std::optional<sensing::RelativeEstimate> estimate_of(std::size_t i, const sensing::Detection& d,
                                                         const sensing::OwnShip& own, double t) const
    {
        const Sensed& s = sensed_[i];
        sensing::RelativeEstimate e;
        switch (source_of(obstacles_[i])) {
        case sensing::RangeSource::cooperative:
            if (!s.report || t - s.report->t_s > s_.cooperative.stale_after_reports / s_.cooperative.update_hz)
                return std::nullopt;
            e.relative_ned = s.report->position_at(t) - own.position_ned;
            e.velocity_ned = s.report->velocity_ned;
            e.range_m = e.relative_ned.norm();
            e.source = sensing::RangeSource::cooperative;
            return e;
        case sensing::RangeSource::tracked: {
            if (!s.track || t - s.last_detection_t_s > s_.track_timeout_s) return std::nullopt;
            const sensing::TrackEstimate te = s.track->estimate_at(std::max(t, s.track->time_s()), own.position_ned);
            e.relative_ned = te.relative_ned;
            e.velocity_ned = te.velocity_ned;
            e.range_m = te.range_m;
            e.source = sensing::RangeSource::tracked;
            return e;
        }
        case sensing::RangeSource::true_range:
        case sensing::RangeSource::assumed:
        case sensing::RangeSource::estimated: break;
        }
        if (!d.detected()) return std::nullopt;
        return sensing::estimate_relative(d, own, s_.range);
    }

    /// The rejoin's offset from the path `elapsed_s` into its glide: the offset the aircraft had
    /// when the rejoin started, decaying over rejoin_time_constant_s (0: none, the path itself).
    /// One form for the reference flown (before_solve) and the rejoin predicted (judge_rejoin).
    [[nodiscard]] Vec3 rejoin_glide_offset(double elapsed_s, const Vec3& offset) const
    {
        const double tau = s_.rejoin_time_constant_s;
        return tau > 0.0 ? Vec3(std::exp(-elapsed_s / tau) * offset) : Vec3::Zero();
    }

    /// Predicts the rejoin a transition to rejoining at t would fly (the resync to the closest
    /// point of the path, then the glide: the path re-timed in the controller's wind estimate,
    /// shifted by the offset from it decaying over rejoin_time_constant_s; see before_solve) at
    /// 1 s steps over the mode logic's look-ahead, and sets `th`'s rejoin_clear (every point
    /// outside the logic's rejoin volume) and rejoin_miss_m against the obstacle where it is now.
    /// Why: in a 12 m/s wind from 45 deg the default mission's plan weaves by +-45 deg of ground
    /// course; the path's course at the aircraft's point said "behind" while the aircraft was
    /// still abeam of the obstacle along the path, and each rejoin cut back towards it (5 rejoins
    /// in 23 s, 224.5 -> 151.0 m from its surface, and 145.2 m at 202 s: separation_violation).
    void judge_rejoin(guidance::Threat& th, const guidance::PathReference& pref, double t, const Vec3& own_ned) const
    {
        const planning::Path& path = pref.path();
        const Vec3 obstacle = own_ned + th.relative_ned;
        double tp = pref.resync_path_time(t, own_ned);
        const Vec3 offset = own_ned - ned_from_local(path.sample(tp).position);
        constexpr double step_s = 1.0;
        th.rejoin_clear = true;
        th.rejoin_miss_m = std::numeric_limits<double>::infinity();
        for (double s = step_s; s <= s_.modes.look_ahead_s && tp < path.duration(); s += step_s) {
            tp += pref.rate(tp) * step_s;
            const Vec3 p = ned_from_local(path.sample(tp).position) + rejoin_glide_offset(s, offset);
            const Vec3 rel = obstacle - p;
            th.rejoin_clear = th.rejoin_clear && logic_.rejoin_point_clear(th, rel);
            th.rejoin_miss_m = std::min(th.rejoin_miss_m, rel.norm() - th.radius_m);
        }
    }

    /// Whether obstacle i moves beyond doubt (the height hold's condition, hold_height_avoiding):
    /// its speed above the 0.5 m/s a static one's noise gives, by two of its track's velocity
    /// sigmas for a tracked one (a known velocity, cooperative or the oracle's, has none). Why: a
    /// static obstacle's young track shows a few m/s; holding the height against it kept the
    /// default mission's turn shallow (passed at 112 m instead of 219 m, --range-source tracked).
    bool credibly_moving(std::size_t i, const sensing::RelativeEstimate& e, const sensing::OwnShip& own, double t) const
    {
        double sigma = 0.0;
        if (e.source == sensing::RangeSource::tracked && sensed_[i].track) {
            const sensing::BearingsOnlyTracker& tr = *sensed_[i].track;
            sigma = tr.estimate_at(std::max(t, tr.time_s()), own.position_ned).velocity_sigma_mps;
        }
        return moves_beyond_doubt(e.velocity_ned.norm(), sigma);
    }

    /// A speed above the 0.5 m/s a static obstacle's noise gives, by two of its estimate's
    /// velocity sigmas: the one test of credibly_moving and estimate_moving.
    static bool moves_beyond_doubt(double speed_mps, double sigma_mps) noexcept
    {
        return speed_mps > 0.5 + 2.0 * sigma_mps;
    }

    /// Whether obstacle i's own estimate moves beyond doubt (the vertical escape's condition): a
    /// tracked one's track as a whole, the bank's moment-matched velocity above 0.5 m/s by two of
    /// its sigmas; any other as credibly_moving. Not the most urgent credible hypothesis `e` the
    /// threat is built from: while the track is young that one may carry a closing speed of two
    /// sigmas along the line of sight (young_track_sigmas), and judged against the bank's sigma
    /// it took the default mission's static obstacle, seen at 2 km, as moving (--range-source
    /// tracked: climbed 60 m at 27 s).
    bool estimate_moving(std::size_t i, const sensing::RelativeEstimate& e, const sensing::OwnShip& own, double t) const
    {
        if (e.source != sensing::RangeSource::tracked || !sensed_[i].track) return credibly_moving(i, e, own, t);
        const sensing::BearingsOnlyTracker& tr = *sensed_[i].track;
        const sensing::TrackEstimate te = tr.estimate_at(std::max(t, tr.time_s()), own.position_ned);
        return moves_beyond_doubt(te.velocity_ned.norm(), te.velocity_sigma_mps);
    }

    /// Whether obstacle i's relative state is known well enough to judge it clear: always but for
    /// a tracked one, whose track must meet the observable_* bounds.
    bool observable(std::size_t i, const sensing::OwnShip& own, double t) const
    {
        if (source_of(obstacles_[i]) != sensing::RangeSource::tracked || !sensed_[i].track) return true;
        const sensing::BearingsOnlyTracker& tr = *sensed_[i].track;
        const sensing::TrackEstimate te = tr.estimate_at(std::max(t, tr.time_s()), own.position_ned);
        return te.range_sigma_m <= s_.observable_range_fraction * te.range_m &&
               te.velocity_sigma_mps <= s_.observable_velocity_sigma_mps;
    }

    /// Obstacle i's threat from an estimate of it: the CPAs on the present course and on the
    /// path's course (guidance::assess_threat), and along the planned path ahead (judge_along_plan).
    guidance::Threat threat_of(std::size_t i, const Vec3& relative, const Vec3& velocity, const sensing::OwnShip& own,
                               const Vec3& path_velocity) const
    {
        guidance::Threat th = guidance::assess_threat(obstacles_[i].id, relative, velocity, own.velocity_ned(),
                                                      obstacles_[i].radius_m, path_velocity);
        if (s_.judge_along_plan)
            th.intent_cpa = guidance::closest_approach_along(relative, velocity, intent_ahead_, intent_step_s,
                                                             th.relative_at_intent_cpa);
        return th;
    }

    /// For a tracked obstacle: the credible EKF of its bank on a collision course (on the present
    /// course, the path's or along the planned path) with the earliest CPA, else `mean` (see credible_weight); while
    /// the track is not `observable`, each EKF also closing faster along the line of sight (young_track_velocity).
    sensing::RelativeEstimate most_urgent_credible(std::size_t i, const sensing::RelativeEstimate& mean,
                                                   const sensing::OwnShip& own, const Vec3& path_velocity, double t,
                                                   bool observable) const
    {
        if (mean.source != sensing::RangeSource::tracked) return mean;
        const sensing::BearingsOnlyTracker& tr = *sensed_[i].track;
        sensing::RelativeEstimate best = mean;
        double best_t = std::numeric_limits<double>::infinity();
        const auto consider = [&](const Vec3& relative, const Vec3& velocity) {
            const guidance::Threat th = threat_of(i, relative, velocity, own, path_velocity);
            const bool threat = logic_.on_collision_course(th) || logic_.on_collision_course_along_path(th);
            const double when =
                std::min({th.cpa.time_s >= 0.0 ? th.cpa.time_s : best_t,
                          th.path_cpa.time_s >= 0.0 ? th.path_cpa.time_s : best_t, logic_.collision_time_s(th)});
            if (threat && when < best_t) {
                best_t = when;
                best.relative_ned = relative;
                best.velocity_ned = velocity;
                best.range_m = relative.norm();
            }
        };
        for (const auto& h : tr.hypotheses_at(std::max(t, tr.time_s()), own.position_ned)) {
            if (h.weight < s_.credible_weight) continue;
            consider(h.relative_ned, h.velocity_ned);
            if (!observable && s_.young_track_sigmas > 0.0 && t - sensed_[i].track_start_t_s >= s_.young_track_after_s)
                consider(h.relative_ned, young_track_velocity(h));
        }
        return best;
    }

    /// An EKF's velocity with its component along the line of sight moved towards the own ship by
    /// young_track_sigmas of its standard deviation there, the speed capped at
    /// young_track_max_speed_mps (never below the EKF's own speed), the part across the line of
    /// sight as estimated: the faster closing a constant bearing cannot rule out.
    Vec3 young_track_velocity(const sensing::TrackHypothesis& h) const
    {
        const double range = h.relative_ned.norm();
        if (!(range > 0.0)) return h.velocity_ned;
        const Vec3 u = h.relative_ned / range; // towards the obstacle
        const double along = h.velocity_ned.dot(u); // < 0: towards the own ship
        const Vec3 across = h.velocity_ned - along * u;
        const double sigma = std::sqrt(std::max(0.0, u.dot(h.velocity_covariance * u)));
        const double cap = std::max(s_.young_track_max_speed_mps, h.velocity_ned.norm());
        const double room = std::sqrt(std::max(0.0, cap * cap - across.squaredNorm()));
        // room >= -along: the cap is at least the EKF's own speed.
        return across - std::min(room, -along + s_.young_track_sigmas * sigma) * u;
    }

    /// A tracked obstacle's height over the own CG `t_cpa` from now by its track's mean, and that
    /// height's standard deviation by the track's covariance [m]; empty for other sources.
    std::optional<std::pair<double, double>> tracked_height_at(std::size_t i, const sensing::OwnShip& own, double t,
                                                               double t_cpa) const
    {
        if (source_of(obstacles_[i]) != sensing::RangeSource::tracked || !sensed_[i].track) return std::nullopt;
        const sensing::BearingsOnlyTracker& tr = *sensed_[i].track;
        const sensing::TrackEstimate te = tr.estimate_at(std::max(t, tr.time_s()), own.position_ned);
        // Height up: -(z + t vz_rel); the own vertical velocity is known, so its variance is the track's.
        const double above = -(te.relative_ned.z() + t_cpa * (te.velocity_ned.z() - own.velocity_ned().z()));
        const double var =
            te.covariance(2, 2) + 2.0 * t_cpa * te.covariance(2, 5) + t_cpa * t_cpa * te.covariance(5, 5);
        return std::pair{above, std::sqrt(std::max(0.0, var))};
    }

    /// Whether obstacle i was observable at this solve (its threat's flag).
    bool observable_now(std::size_t i) const noexcept
    {
        for (const guidance::Threat& t : threats_)
            if (t.obstacle_id == obstacles_[i].id) return t.observable;
        return true;
    }

    void record_estimate(std::size_t i, const sensing::RelativeEstimate& e, const sensing::Detection& d, double t)
    {
        SensingRecord& rec = sum_.sensing[i];
        const double err = e.range_m - d.true_range_m;
        if (rec.solves == 0) {
            rec.first_estimate_t_s = t;
            rec.first_estimate_range_m = d.true_range_m;
        }
        ++rec.solves;
        rec.range_error_sq_sum_m2 += err * err;
        rec.max_abs_range_error_m = std::max(rec.max_abs_range_error_m, std::abs(err));
    }

    struct Seen {
        sensing::Detection detection;
        sensing::RelativeEstimate estimate;
        std::size_t index;
    };

    static sensing::OwnShip own_ship(const control::FlightSample& f) noexcept
    {
        sensing::OwnShip o;
        o.position_ned = f.position_ned;
        o.phi = f.phi;
        o.theta = f.theta;
        o.psi = f.psi;
        o.velocity_body = f.velocity_body;
        o.rates_body = f.rates_body;
        return o;
    }

    std::optional<std::size_t> logged_obstacle(double t, const sensing::OwnShip& own) const
    {
        if (const auto id = logic_.active_obstacle())
            for (std::size_t i = 0; i < obstacles_.size(); ++i)
                if (obstacles_[i].id == *id) return i;
        std::optional<std::size_t> best;
        double best_r = std::numeric_limits<double>::infinity();
        for (std::size_t i = 0; i < obstacles_.size(); ++i) {
            const double r = (ned_from_local(obstacles_[i].position_at(t)) - own.position_ned).norm();
            if (seen_[i] && r < best_r) {
                best_r = r;
                best = i;
            }
        }
        return best;
    }

    template <class Ctx>
    void log_transition(Ctx& ctx, const guidance::ModeTransition& tr)
    {
        ctx.events.add(
            tr.t_s, "mode",
            mms::detail::concat(guidance::to_string(tr.from), " -> ", guidance::to_string(tr.to), ": ", tr.reason));
        if (tr.to == guidance::AvoidanceMode::avoiding && std::isnan(sum_.avoid_start_t_s))
            sum_.avoid_start_t_s = tr.t_s;
        if (tr.to == guidance::AvoidanceMode::rejoining) sum_.rejoin_start_t_s = tr.t_s;
        if (tr.from == guidance::AvoidanceMode::rejoining && tr.to == guidance::AvoidanceMode::tracking)
            sum_.tracking_again_t_s = tr.t_s;
    }

    template <class Ctx>
    void configure_cost(Ctx& ctx, const sensing::OwnShip& own, guidance::AvoidanceMode to)
    {
        auto& cost = ctx.controller.cost();
        control::FeatureTerm& ft = cost.template get<control::FeatureTerm>();
        using Cost = std::remove_cvref_t<decltype(cost)>;
        if (!nominal_saved_) {
            if constexpr (CostWithTerm<Cost, control::PositionTracking>)
                nominal_position_ = cost.template get<control::PositionTracking>().weight;
            if constexpr (CostWithTerm<Cost, control::CourseClimbTracking>) {
                nominal_course_ = cost.template get<control::CourseClimbTracking>().course_weight;
                nominal_climb_ = cost.template get<control::CourseClimbTracking>().climb_weight;
                nominal_convergence_ = cost.template get<control::CourseClimbTracking>().convergence_time_s;
            }
            nominal_saved_ = true;
        }
        const bool avoiding = s_.steer && to == guidance::AvoidanceMode::avoiding;
        const double scale = avoiding ? s_.tracking_scale_avoiding : 1.0;
        // The feature weights were chosen against position weights of ~1 per m^2: while avoiding,
        // the largest position weight is brought to tracking_scale_avoiding per m^2 whatever the
        // preset's (the receding set weighs across the path at 5: scaled by 0.2 alone it pulled
        // the default mission back 1.2 m inside the safety radius, docs/wind_matrix.md).
        // The terrain look-ahead's climb or ended descent is held as the escape's (keep_terrain_clear).
        const bool hold_height =
            avoiding && ((s_.hold_height_avoiding && vertical_judged_) || terrain_action_ != TerrainAction::none);
        if constexpr (CostWithTerm<Cost, control::PositionTracking>) {
            Vec3 w = avoiding ? Vec3(scale / std::max(1.0, nominal_position_.maxCoeff()) * nominal_position_)
                              : nominal_position_;
            if (hold_height) w.z() = nominal_position_.z(); // down in either axes (PositionAxes)
            cost.template get<control::PositionTracking>().weight = w;
        }
        // Likewise the course weight, chosen against the damped set's 1000 per rad^2: the receding
        // set's 3000 scaled by 0.2 alone held the course against the feature term, and the default
        // mission passed its obstacle at 136 m, inside the 150 m safety radius (175 m at 1000).
        if constexpr (CostWithTerm<Cost, control::CourseClimbTracking>) {
            cost.template get<control::CourseClimbTracking>().course_weight =
                avoiding ? scale * std::min(nominal_course_, avoiding_course_basis_per_rad2) : nominal_course_;
            cost.template get<control::CourseClimbTracking>().climb_weight =
                hold_height ? nominal_climb_ : scale * nominal_climb_;
            cost.template get<control::CourseClimbTracking>().convergence_time_s = nominal_convergence_;
        }
        ft.active = false;
        if (!avoiding) return;
        const Seen* act = active_seen();
        if (act == nullptr) return;
        update_reference(*act, own, ctx.wind_ned, ctx.t_s);
        if (!terrain_note_.empty()) {
            ctx.events.add(ctx.t_s, "terrain", terrain_note_);
            terrain_note_.clear();
        }
        if (s_.reference_policy == FeatureReferencePolicy::safety_cone) {
            // The course term flies the cone's course, not the path's bent back towards it: held
            // on the path's, it cancelled the feature term's bound (the turn fell 0.1-0.5 rad short).
            for (auto& p : ctx.reference.points) p.course = cone_course_;
            if constexpr (CostWithTerm<Cost, control::CourseClimbTracking>)
                cost.template get<control::CourseClimbTracking>().convergence_time_s = 0.0;
        }
        ft.active = true;
        ft.t0_s = ctx.t_s;
        ft.obstacle_ned = own.position_ned + act->estimate.relative_ned;
        ft.obstacle_velocity_ned = act->estimate.velocity_ned;
        ft.obstacle_radius_m = obstacles_[act->index].radius_m;
        ft.reference = reference_;
        // The cone is horizontal: under it sigma is left free. Driving sigma to 90 deg steers the
        // aircraft to the obstacle's altitude: measured, it flew into an obstacle 50 m below.
        ft.sigma_weight = s_.reference_policy == FeatureReferencePolicy::safety_cone ? 0.0 : s_.sigma_weight;
        ft.zeta_weight = s_.zeta_weight;
        ft.zeta_one_sided = s_.reference_policy == FeatureReferencePolicy::safety_cone;
        ft.zeta_clear_side = side_sign_;
        ft.level_frame = s_.reference_policy == FeatureReferencePolicy::safety_cone;
        sum_.avoiding_feature_error.emplace_back(ctx.t_s, ft.error(act->detection.feature).norm());
    }

    /// The feature error as the term weighs it (one-sided under the cone policy), norm [rad].
    double shown_error(const sensing::Feature& f) const noexcept
    {
        control::FeatureTerm t;
        t.reference = reference_;
        t.zeta_one_sided = s_.reference_policy == FeatureReferencePolicy::safety_cone;
        t.zeta_clear_side = side_sign_;
        return t.error(f).norm();
    }

    const Seen* active_seen() const noexcept
    {
        const auto id = logic_.active_obstacle();
        if (!id) return nullptr;
        for (const auto& s : detections_)
            if (obstacles_[s.index].id == *id) return &s;
        return nullptr;
    }

    /// The side of the avoidance, fixed when it starts (so the reference never flips mid-way);
    /// returns the clause for the mode event's reason.
    std::string choose_side(const Seen& act, const sensing::OwnShip& own)
    {
        side_obstacle_ = obstacles_[act.index].id;
        side_sign_ = s_.reference.zeta < 0.0 ? -1.0 : 1.0;
        side_turn_rad_ = 0.0;
        std::string why = "the configured side";
        // An obstacle within ~0.6 deg of the nose counts as starboard (the paper's side).
        if (s_.side == AvoidanceSide::nearest) {
            side_sign_ = act.detection.feature.zeta < -1e-2 ? -1.0 : 1.0;
            why = "the side it is seen on";
        } else if (s_.side == AvoidanceSide::behind) {
            const double rc = passing_distance(act.index);
            const guidance::PassingSide p = guidance::choose_passing_side(
                act.estimate.relative_ned, act.estimate.velocity_ned, own.velocity_ned(), rc);
            side_sign_ = p.side;
            const double own_turn = p.side > 0.0 ? p.turn_starboard_rad : p.turn_port_rad;
            side_turn_rad_ = own_turn;
            const double other_turn = p.side > 0.0 ? p.turn_port_rad : p.turn_starboard_rad;
            const double own_clear = terrain_clearance_ahead(own, own_turn);
            std::string terrain_why;
            if (own_clear < s_.terrain_side_margin_m) {
                const double other_clear = terrain_clearance_ahead(own, other_turn);
                if (other_clear > own_clear) {
                    side_sign_ = -p.side;
                    side_turn_rad_ = other_turn;
                    terrain_why = mms::detail::concat(
                        "; the other side: terrain ", guidance::detail::one_decimal(own_clear), " m below the heading ",
                        "behind it, ", guidance::detail::one_decimal(other_clear), " m on this side");
                }
            }
            why = mms::detail::concat(
                p.side < 0.0 ? "behind it: " : "", "moving ", guidance::detail::one_decimal(p.across_mps),
                " m/s across the line of sight; heading change ",
                guidance::detail::one_decimal(rad_to_deg(p.turn_starboard_rad)), " deg keeping it to starboard, ",
                guidance::detail::one_decimal(rad_to_deg(p.turn_port_rad)), " deg to port", terrain_why);
        }
        return mms::detail::concat("; pass with it to ", side_sign_ > 0.0 ? "starboard" : "port", " (", why, ")");
    }

    /// The vertical escape from the obstacle being avoided (see vertical_escape_m), chosen with its
    /// side: the target offset from the path's altitude (up positive, 0: none); returns the clause
    /// for the mode event's reason. A re-choice keeps the offset reached and ramps on from it; a
    /// new avoidance (e.g. from a rejoin still above the path) starts from the own height over the
    /// path, `above_path_m`, so the window does not step back to the path's altitude first (nor
    /// when no escape is chosen: it ramps back). The directions are judged in the path's frame:
    /// the own height at the CPA is the path's there (`path_climb_mps` on) plus the offset the
    /// window will hold then, not the present vertical speed carried on. Why: leaving a rejoin's
    /// glide 48 m above a level intruder's altitude the aircraft sank at 7.5 m/s, which carried
    /// over 13.5 s put it 45 m below the intruder: no escape was chosen and the window stepped
    /// back to the path, through the intruder's altitude (5.5 m apart at the closest point, the
    /// overtaking test with the height weighed 20 per m^2).
    /// Each direction is judged by its worst case over the obstacle's height at its CPA +- its
    /// uncertainty (vertical_support_sigmas); `incumbent_m` (a re-choice's target so far, 0 for
    /// a first choice) is kept unless another direction is better in that worst case (a direction
    /// held is not given up for none), over the span of vertical_over_encounter: the passing
    /// course's turn is the side's heading change when `side_just_chosen`, else the cone's course
    /// less the present one.
    std::string choose_vertical(const Seen& act, const sensing::OwnShip& own, double above_path_m,
                                double path_climb_mps, double t, bool side_just_chosen, double incumbent_m = 0.0)
    {
        vertical_target_m_ = 0.0;
        vertical_judged_ = false;
        const bool fresh = !std::isfinite(vertical_t_s_); // a new avoidance, nothing flown yet
        if (fresh) vertical_now_m_ = 0.0;
        const bool on = s_.steer && s_.vertical_escape_m > 0.0;
        // Static obstacles stay with the horizontal cone: under vertical_escape_credible_only those
        // whose own estimate does not move beyond doubt (a young track judged again at the next
        // solves while it is not observable, so an intruder whose motion the track shows later
        // still escapes), else those under 0.5 m/s (a tracked static one's noise can be more: the
        // default mission's young track showed 2.3 m/s across the line of sight and climbed 60 m).
        // (A direction held is kept: see below.)
        const bool stays_level = on && incumbent_m == 0.0 &&
                                 (s_.vertical_escape_credible_only ? !estimate_moving(act.index, act.estimate, own, t)
                                                                   : act.estimate.velocity_ned.norm() < 0.5);
        // Chosen again at the next solves while a track is not observable: a static one under
        // vertical_escape_credible_only, a judged one under vertical_support_sigmas.
        vertical_provisional_ = on && act.estimate.source == sensing::RangeSource::tracked &&
                                sensed_[act.index].track && !observable_now(act.index) &&
                                (stays_level ? s_.vertical_escape_credible_only : s_.vertical_support_sigmas > 0.0);
        if (!on || stays_level) return "";
        vertical_judged_ = credibly_moving(act.index, act.estimate, own, t);
        // Over the encounter only against an obstacle that moves beyond doubt: a static one's
        // noisy young track keeps the choice at its CPA (with the span and the terrain along the
        // turn left, the default mission under the tracker passed its obstacle at 138 m).
        const bool over_encounter = s_.vertical_over_encounter && vertical_judged_;
        const Vec3 vrel = act.estimate.velocity_ned - own.velocity_ned();
        const double t_cpa = std::max(0.0, sensing::closest_approach(act.estimate.relative_ned, vrel).time_s);
        // The CPA of the passing course: the own velocity turned by what is left of the turn (the
        // side's heading change before it is flown, then the cone's course less the present one).
        // Also the heading the terrain ahead is tested along (at a re-choice the side's heading
        // change is flown already).
        const Vec3 v = own.velocity_ned();
        const double turn =
            side_just_chosen || !over_encounter ? side_turn_rad_ : angle_diff(cone_course_, std::atan2(v.y(), v.x()));
        double t_pass = t_cpa;
        if (over_encounter) {
            const double c = std::cos(turn), sn = std::sin(turn);
            const Vec3 turned(c * v.x() - sn * v.y(), sn * v.x() + c * v.y(), v.z());
            t_pass = std::clamp(
                sensing::closest_approach(act.estimate.relative_ned, act.estimate.velocity_ned - turned).time_s, 0.0,
                s_.modes.look_ahead_s);
        }
        // The obstacle's height over the path's altitude at t s from now, and its spread.
        const auto height_at = [&](double tk) {
            double above = -(act.estimate.relative_ned + tk * vrel).z(); // its height over the CG then
            double spread = 0.0;
            // A track: its mean height then, and the spread its covariance leaves; chosen again at
            // the next solves while it is not observable.
            if (const auto h =
                    s_.vertical_support_sigmas > 0.0 ? tracked_height_at(act.index, own, t, tk) : std::nullopt) {
                above = h->first;
                spread = s_.vertical_support_sigmas * h->second;
            }
            // From over the CG carried at its vertical speed to over the path's altitude then.
            above += above_path_m + tk * (-own.velocity_ned().z() - path_climb_mps);
            return std::pair{above, spread};
        };
        // The span judged: the present course's CPA to the passing course's, at <= 1 s steps.
        const double t_lo = std::min(t_cpa, t_pass), t_hi = std::max(t_cpa, t_pass);
        const int steps = static_cast<int>(std::ceil(t_hi - t_lo));
        // Its length is the span's seconds, which no setting bounds (the present course's CPA can
        // be far): a buffer kept between solves, not a fixed-size array.
        std::vector<std::tuple<double, double, double>>& span = vertical_span_; // (t, above, spread)
        span.clear();
        for (int k = 0; k <= steps; ++k) {
            const double tk = steps > 0 ? t_lo + (t_hi - t_lo) * k / steps : t_lo;
            const auto [above, spread] = height_at(tk);
            span.emplace_back(tk, above, spread);
        }
        const auto [above, spread] = height_at(t_cpa); // for the reason's clause
        if (fresh) vertical_now_m_ = std::clamp(above_path_m, -s_.vertical_escape_m, s_.vertical_escape_m);
        const double clear_ahead = std::min(terrain_clearance_ahead(own, 0.0), terrain_clearance_ahead(own, turn));
        // The offset reachable tk s from now, from the one already flown, for a target (up
        // positive; 0: back towards the path, reached by then or not).
        const auto reached = [&](double target, double tk) {
            const double ramp = s_.vertical_escape_rate_mps * tk;
            if (target > 0.0) return std::min(s_.vertical_escape_m, vertical_now_m_ + ramp);
            if (target < 0.0) return -std::min(s_.vertical_escape_m, -vertical_now_m_ + ramp);
            return vertical_now_m_ > 0.0 ? std::max(0.0, vertical_now_m_ - ramp)
                                         : std::min(0.0, vertical_now_m_ + ramp);
        };
        // The smallest vertical miss over the span and the heights [above - spread, above +
        // spread] with the target's offset.
        const auto worst = [&](double target) {
            double w = std::numeric_limits<double>::infinity();
            for (const auto& [tk, a, sp] : span) {
                const double offset = reached(target, tk), lo = a - sp - offset, hi = a + sp - offset;
                w = std::min(w, lo <= 0.0 && hi >= 0.0 ? 0.0 : std::min(std::abs(lo), std::abs(hi)));
            }
            return w;
        };
        if (worst(0.0) >= s_.vertical_escape_m && incumbent_m == 0.0) return "";
        // The terrain ahead is measured from the aircraft, which flies above_path_m over the path
        // already: what the descent adds is the offset it reaches by the CPA less that one. (Adding
        // the whole offset counted a descent flown twice: 45 m down of a 60 m escape, a descending
        // intruder 2 s from its CPA, the escape was ended as the terrain's, and the climb back to
        // the path met the intruder 3 s after its CPA, inside 100 ft with the height weighed 20.)
        const bool may_descend =
            !terrain_no_descent_ && clear_ahead + reached(-1.0, t_cpa) - above_path_m >= s_.terrain_descent_margin_m;
        if (incumbent_m > 0.0 || (incumbent_m < 0.0 && may_descend)) vertical_target_m_ = incumbent_m;
        double best = worst(vertical_target_m_);
        // A direction held is given up only for the other one: back to none and on again, as the
        // estimate's CPA time moved, lost the offset flown (measured: a toggle every 1-2 s).
        if (vertical_target_m_ == 0.0 && worst(0.0) > best) best = worst(0.0);
        if (worst(1.0) > best) {
            best = worst(1.0);
            vertical_target_m_ = s_.vertical_escape_m;
        }
        if (may_descend && worst(-1.0) > best) {
            best = worst(-1.0);
            vertical_target_m_ = -s_.vertical_escape_m;
        }
        const std::string when = mms::detail::concat(
            guidance::detail::one_decimal(above),
            spread > 0.0 ? mms::detail::concat(" +- ", guidance::detail::one_decimal(spread)) : "",
            " m above the path at its CPA in ", guidance::detail::one_decimal(t_cpa), " s",
            t_hi > t_lo
                ? mms::detail::concat(
                      ", ", guidance::detail::one_decimal(std::get<1>(span[t_pass >= t_cpa ? span.size() - 1 : 0])),
                      " m at the passing course's in ", guidance::detail::one_decimal(t_pass), " s")
                : "");
        if (vertical_target_m_ == 0.0) {
            return mms::detail::concat("; no vertical escape (it passes ", when,
                                       may_descend ? "" : "; the terrain ahead forbids a descent", ")");
        }
        return mms::detail::concat("; ", vertical_target_m_ > 0.0 ? "climb" : "descend", " up to ",
                                   guidance::detail::one_decimal(s_.vertical_escape_m), " m (it passes ", when, ": ",
                                   guidance::detail::one_decimal(best), " m then",
                                   may_descend ? "" : "; the terrain ahead forbids a descent", ")");
    }

    /// Moves the reference window's altitude by the vertical escape: the offset reached so far
    /// ramps towards the target at vertical_escape_rate_mps, through the window too (its climb
    /// angle follows), so the NMPC's short horizon sees a climb, not a step.
    template <class Window>
    void escape_vertically(double t, Window& w)
    {
        const double rate = s_.vertical_escape_rate_mps;
        const auto towards_target = [&](double from, double dt) {
            const double step = rate * std::max(0.0, dt);
            return vertical_target_m_ > from ? std::min(vertical_target_m_, from + step)
                                             : std::max(vertical_target_m_, from - step);
        };
        if (std::isfinite(vertical_t_s_)) vertical_now_m_ = towards_target(vertical_now_m_, t - vertical_t_s_);
        vertical_t_s_ = t;
        if (vertical_target_m_ == 0.0 && vertical_now_m_ == 0.0) return;
        for (auto& p : w.points) {
            const double off = towards_target(vertical_now_m_, p.t_s - t);
            p.position_ned.z() -= off;
            if (off != vertical_target_m_) {
                const double v = std::max(rate, control::ground_speed_of(p));
                p.climb += (vertical_target_m_ > off ? 1.0 : -1.0) * std::asin(rate / v);
            }
        }
    }

    void update_reference(const Seen& act, const sensing::OwnShip& own, const Vec3& wind_ned, double t)
    {
        reference_ = s_.reference;
        reference_.zeta = side_sign_ * std::abs(s_.reference.zeta);
        if (s_.reference_policy == FeatureReferencePolicy::safety_cone) {
            // The heading passes the most urgent obstacle and, where one exists on this side, every
            // other detected one too (several intruders at once).
            keep_out_.clear();
            for (const Seen& o : detections_)
                if (o.index != act.index)
                    keep_out_.push_back({o.estimate.relative_ned, o.estimate.velocity_ned, passing_distance(o.index),
                                         s_.modes.look_ahead_s});
            // passing_bearing is the obstacle's bearing from the ground course that passes (the cone
            // is one of relative motion); the term measures it from the heading (the level frame).
            // In wind the two differ by the crab angle of that course: held off the nose at the
            // cone's bearing, the aircraft's track pointed at the obstacle (12 m/s from 0 deg: a
            // 35 deg crab, passed at 121 m of the 150 m safety radius). The crab comes from the wind
            // triangle of the course asked for, with the controller's wind estimate, not from the
            // heading flown now (that one swings with every turn and fed back into the reference).
            double bearing_from_course =
                guidance::passing_bearing(act.estimate.relative_ned, act.estimate.velocity_ned, own.velocity_ned(),
                                          passing_distance(act.index), side_sign_, keep_out_);
            const Vec3& r = act.estimate.relative_ned;
            // Past its CPA (the horizontal range opening) and alone, the obstacle is not pushed
            // further aft: the bound is held at its present bearing from the ground course, so
            // the aircraft flies on until it is behind. Why: inside the passing distance the cone
            // turns the obstacle aft (passing_bearing), and after the CPA that hard turn only
            // cost height: it sank the Aerosonde 25 m towards a 59 m/s intruder passing below,
            // inside 100 ft of it 3 s after the CPA (campaign --encounters, mission 10). Only for
            // a moving one: the wind drifts the aircraft back onto a static one it stopped turning from.
            const Vec3 vrel = act.estimate.velocity_ned - own.velocity_ned();
            if (s_.hold_course_past_cpa && keep_out_.empty() && r.head<2>().dot(vrel.head<2>()) > 0.0 &&
                credibly_moving(act.index, act.estimate, own, t)) {
                const Vec3 v = own.velocity_ned();
                const double present = wrap_pi(std::atan2(r.y(), r.x()) - std::atan2(v.y(), v.x()));
                bearing_from_course = side_sign_ * std::min(side_sign_ * bearing_from_course, side_sign_ * present);
            }
            bearing_from_course = keep_terrain_clear(act, own, bearing_from_course);
            cone_course_ = wrap_pi(std::atan2(r.y(), r.x()) - bearing_from_course);
            const Vec3 air = own.velocity_ned() - wind_ned;
            reference_.zeta =
                wrap_pi(bearing_from_course + guidance::crab_angle(cone_course_, air.head<2>().norm(), wind_ned));
        }
    }

    /// The lowest terrain clearance of the line from the aircraft along its course turned by
    /// `turn` [m], over terrain_side_look_ahead_m (cut at the grid's edge), level or ending
    /// `rise_m` above the aircraft (negative: below, a descent); infinity without terrain or
    /// look-ahead.
    double terrain_clearance_ahead(const sensing::OwnShip& own, double turn, double rise_m = 0.0) const
    {
        if (terrain_ == nullptr || s_.terrain_side_look_ahead_m <= 0.0) return std::numeric_limits<double>::infinity();
        const Vec3 a = own.position_local();
        if (!terrain_->contains(a.x(), a.y())) return std::numeric_limits<double>::infinity();
        const Vec3 v = own.velocity_ned();
        const double h = std::atan2(v.y(), v.x()) + turn;
        const Vec3 dir(std::cos(h), std::sin(h), 0.0);
        double len = s_.terrain_side_look_ahead_m;
        while (len > 1.0 && !terrain_->contains((a + len * dir).x(), (a + len * dir).y())) len *= 0.5;
        const Vec3 rise(0.0, 0.0, rise_m * len / s_.terrain_side_look_ahead_m);
        return terrain::min_clearance_along(*terrain_, a, a + len * dir + rise);
    }

    /// The height the vertical escape will move the window by over the terrain look-ahead [m, up]:
    /// from the offset flown towards its target at vertical_escape_rate_mps, for the time the
    /// look-ahead takes at the own ground speed.
    double escape_rise_ahead(const sensing::OwnShip& own) const
    {
        const double t = s_.terrain_side_look_ahead_m / std::max(1.0, own.velocity_ned().head<2>().norm());
        const double most = s_.vertical_escape_rate_mps * t;
        return std::clamp(vertical_target_m_ - vertical_now_m_, -most, most);
    }

    /// The terrain look-ahead over the avoidance being flown, at each avoiding solve under the
    /// safety cone: the line along the course of `bearing_from_course` (the cone's, from the
    /// obstacle's line of sight), ending where the vertical escape will have moved the window
    /// (escape_rise_ahead), must clear the terrain by terrain_side_margin_m over
    /// terrain_side_look_ahead_m (terrain_clearance_ahead, the side choice's test). When it does
    /// not, in this order: (1) the course is turned further from the obstacle in 10 deg steps, by
    /// up to 90 deg: the cone's bound is one-sided (an obstacle farther aft costs nothing), so the
    /// passing is kept; (2) the other side's cone course, once per avoidance (as the side choice
    /// takes it for terrain); (3) further from the obstacle on, up to putting it astern (a
    /// retreat); (4) a descent is ended (the escape's target back to the path's altitude, and no
    /// descent chosen again in this avoidance): after the turns, as the descent is the vertical
    /// miss from an intruder (ended first, three oracle encounters of missions 0-99 became NMACs);
    /// (5) none clears, the clearest by less than back_to_path_below_m: back to the planned path
    /// where the line to it clears better and is no collision course within
    /// back_to_path_min_cpa_s (terrain_back_to_path, course_back_to_path), no descent; (6) else the clearest course of
    /// this side and a climb (the escape's target up to vertical_escape_m). Returns the bearing from the course to fly;
    /// a change of what it does is left in terrain_note_ for the event log.
    double keep_terrain_clear(const Seen& act, const sensing::OwnShip& own, double bearing_from_course)
    {
        if (terrain_ == nullptr || s_.terrain_side_look_ahead_m <= 0.0 || !s_.steer) return bearing_from_course;
        const Vec3& r = act.estimate.relative_ned;
        const Vec3 v = own.velocity_ned();
        const double los = std::atan2(r.y(), r.x()), course_now = std::atan2(v.y(), v.x());
        const auto clearance = [&](double bearing) {
            return terrain_clearance_ahead(own, wrap_pi(los - bearing - course_now), escape_rise_ahead(own));
        };
        const double margin = s_.terrain_side_margin_m;
        const double first = clearance(bearing_from_course);
        const auto note = [&](TerrainAction a, const std::string& what) {
            if (a != terrain_action_)
                terrain_note_ = mms::detail::concat(
                    "obstacle ", obstacles_[act.index].id, ": the cone's course clears the terrain by ",
                    guidance::detail::one_decimal(first), " m within ",
                    guidance::detail::one_decimal(s_.terrain_side_look_ahead_m), " m (margin ",
                    guidance::detail::one_decimal(margin), " m); ", what);
            terrain_action_ = a;
        };
        if (first >= margin) {
            if (terrain_action_ != TerrainAction::none)
                terrain_note_ = mms::detail::concat("obstacle ", obstacles_[act.index].id,
                                                    ": the cone's course clears the terrain again (",
                                                    guidance::detail::one_decimal(first), " m)");
            terrain_action_ = TerrainAction::none;
            return bearing_from_course;
        }
        // (1) Further from the obstacle by up to a quarter turn, (2) the other side's cone course
        // (once), (3) further on up to putting it astern (a retreat: the last resort before a climb).
        const double sign = side_sign_, from = side_sign_ * bearing_from_course; // the cone's, on its side
        constexpr double step = std::numbers::pi / 18.0, quarter = std::numbers::pi / 2.0;
        double best_b = bearing_from_course, best_c = first;
        const auto further = [&](double lo, double hi) -> std::optional<double> {
            for (double b = lo; b <= hi + 1e-9; b += step) {
                const double c = clearance(sign * b);
                if (c >= margin) {
                    note(TerrainAction::turned_further,
                         mms::detail::concat("turned ", guidance::detail::one_decimal(rad_to_deg(b - from)),
                                             " deg further from it (", guidance::detail::one_decimal(c), " m)"));
                    return sign * b;
                }
                if (c > best_c) best_b = sign * b, best_c = c;
            }
            return std::nullopt;
        };
        const double near_hi = std::min(std::numbers::pi, from + quarter);
        if (const auto b = further(from + step, near_hi)) return *b;
        if (!terrain_side_flipped_) {
            const double other = guidance::passing_bearing(r, act.estimate.velocity_ned, v, passing_distance(act.index),
                                                           -side_sign_, keep_out_);
            const double c = clearance(other);
            if (c >= margin) {
                terrain_side_flipped_ = true;
                side_sign_ = -side_sign_;
                note(TerrainAction::other_side,
                     mms::detail::concat("passed on the other side, to ", side_sign_ > 0.0 ? "starboard" : "port", " (",
                                         guidance::detail::one_decimal(c), " m)"));
                return other;
            }
        }
        // (4) End a descent (the turns above keep it: it is the vertical miss of an intruder).
        if (vertical_target_m_ < 0.0 || vertical_now_m_ < 0.0) {
            terrain_no_descent_ = true;
            vertical_target_m_ = std::max(0.0, vertical_target_m_);
            const double c = clearance(bearing_from_course);
            if (c >= margin) {
                note(TerrainAction::descent_ended,
                     mms::detail::concat("the descent ended (", guidance::detail::one_decimal(c), " m)"));
                return bearing_from_course;
            }
        }
        if (const auto b = further(near_hi + step, std::numbers::pi)) return *b;
        // (5) The clearest course short of back_to_path_below_m: back to the planned path where
        // the line to it clears the terrain better and is no collision course with a CPA within
        // back_to_path_min_cpa_s for any obstacle detected.
        const auto collides_on = [&](double course) {
            const Vec3 on = v.head<2>().norm() * Vec3(std::cos(course), std::sin(course), 0.0) + Vec3(0.0, 0.0, v.z());
            return std::any_of(detections_.begin(), detections_.end(), [&](const Seen& o) {
                const guidance::Threat th =
                    guidance::assess_threat(obstacles_[o.index].id, o.estimate.relative_ned, o.estimate.velocity_ned,
                                            on, obstacles_[o.index].radius_m, on);
                return logic_.on_collision_course_now(th) && th.cpa.time_s < s_.back_to_path_min_cpa_s;
            });
        };
        if (const auto path = best_c < s_.back_to_path_below_m ? course_back_to_path(own) : std::nullopt;
            path && path->second > best_c && !collides_on(path->first)) {
            vertical_target_m_ = std::max(0.0, vertical_target_m_);
            terrain_no_descent_ = true;
            note(TerrainAction::back_to_path,
                 mms::detail::concat("no course of the cone clears it (the clearest ",
                                     guidance::detail::one_decimal(best_c), " m): back to the planned path (",
                                     guidance::detail::one_decimal(path->second), " m)"));
            return wrap_pi(los - path->first);
        }
        // (6) The clearest course of this side, climbing.
        if (s_.vertical_escape_m > 0.0) vertical_target_m_ = s_.vertical_escape_m;
        terrain_no_descent_ = true;
        note(TerrainAction::climb,
             mms::detail::concat("no course clears it: the clearest (",
                                 guidance::detail::one_decimal(rad_to_deg(sign * best_b - from)),
                                 " deg further from it, ", guidance::detail::one_decimal(best_c),
                                 " m), climbing up to ", guidance::detail::one_decimal(s_.vertical_escape_m), " m"));
        return best_b;
    }

    /// The ground course to the planned path's point at half the terrain look-ahead ahead (or
    /// twice the distance to the path, if more: an intercept of at most ~30 deg) and the terrain
    /// clearance of the line to it [rad, m]; none without the path ahead or the setting.
    std::optional<std::pair<double, double>> course_back_to_path(const sensing::OwnShip& own) const
    {
        if (!s_.terrain_back_to_path || intent_ahead_.empty()) return std::nullopt;
        const double off = intent_ahead_.front().head<2>().norm();
        const double want = std::max(0.5 * s_.terrain_side_look_ahead_m, 2.0 * off);
        const auto it = std::find_if(intent_ahead_.begin(), intent_ahead_.end(),
                                     [&](const Vec3& d) { return d.head<2>().norm() >= want; });
        const Vec3& d = it != intent_ahead_.end() ? *it : intent_ahead_.back();
        if (d.head<2>().norm() < 1.0) return std::nullopt;
        const Vec3 a = own.position_local(), b = a + local_from_ned(d);
        if (!terrain_->contains(a.x(), a.y()) || !terrain_->contains(b.x(), b.y())) return std::nullopt;
        return std::pair{std::atan2(d.y(), d.x()), terrain::min_clearance_along(*terrain_, a, b)};
    }

    /// The horizontal distance from obstacle i's centre the cone passes at [m].
    double passing_distance(std::size_t i) const noexcept
    {
        return obstacles_[i].radius_m + s_.modes.passing_margin_m(s_.cone_margin);
    }

    std::vector<sensing::Obstacle> obstacles_;
    SenseAndAvoidSettings s_;
    const terrain::ElevationGrid* terrain_;
    guidance::AvoidanceModeLogic logic_;
    std::vector<bool> seen_;
    std::vector<Sensed> sensed_;
    std::vector<guidance::Threat> threats_;
    /// The planned path ahead as displacements from the CG, every intent_step_s (judge_along_plan,
    /// terrain_back_to_path).
    std::vector<Vec3> intent_ahead_;
    static constexpr double intent_step_s = 1.0;
    std::vector<Seen> detections_;
    sensing::Feature reference_{};
    double side_sign_ = 1.0;
    std::optional<int> side_obstacle_; ///< the obstacle the side was chosen for
    double side_turn_rad_ = 0.0; ///< the heading change of that side (behind), 0 otherwise
    /// The vertical escape: its target offset, the offset reached at the last avoiding solve (up
    /// positive, metres from the path's altitude) and that solve's time.
    double vertical_target_m_ = 0.0, vertical_now_m_ = 0.0;
    double vertical_t_s_ = std::numeric_limits<double>::quiet_NaN();
    /// The direction was chosen from a track not yet observable: chosen again at the next solve.
    bool vertical_provisional_ = false;
    std::vector<std::tuple<double, double, double>> vertical_span_; ///< choose_vertical's samples
    /// The obstacle avoided is one the escape was judged for and it moves beyond doubt
    /// (credibly_moving): its height is held (hold_height_avoiding).
    bool vertical_judged_ = false;
    std::vector<guidance::KeepOut> keep_out_;
    /// What the terrain look-ahead (keep_terrain_clear) does in this avoidance, and its note for
    /// the next event; no descent chosen again once it ended one; the other side taken once.
    enum class TerrainAction { none, descent_ended, turned_further, other_side, back_to_path, climb };
    TerrainAction terrain_action_ = TerrainAction::none;
    std::string terrain_note_;
    bool terrain_no_descent_ = false, terrain_side_flipped_ = false;
    double last_stop_t_ = std::numeric_limits<double>::quiet_NaN();
    SenseAndAvoidSummary sum_;
    double rejoin_t0_ = 0.0;
    Vec3 rejoin_offset_ned_ = Vec3::Zero();
    bool nominal_saved_ = false;
    Vec3 nominal_position_ = Vec3::Zero();
    double nominal_course_ = 0.0, nominal_climb_ = 0.0, nominal_convergence_ = 0.0;
    double cone_course_ = 0.0; ///< the ground course the cone's bearing asks for [rad]
    /// The course weight the feature weights were chosen against (the damped set's, per rad^2).
    static constexpr double avoiding_course_basis_per_rad2 = 1000.0;
};

} // namespace mms::mission
