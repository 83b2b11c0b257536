// mms/guidance/avoidance_modes.hpp — the sense & avoid mode logic of the guidance system (paper
// section 2-3, Fig. 1: the GS merges the path with the S&A unit's output; 5.2: avoid, then go back
// to the reference path): tracking -> avoiding -> rejoining -> tracking, each transition logged
// with its time and reason.
//
//   tracking  -> avoiding : a detected obstacle is on a collision course — its closest point of
//                           approach (CPA) lies ahead within `look_ahead_s` and inside the
//                           protected volume (below), on the present course or along the planned
//                           path ahead (Threat::intent_cpa, where the supervisor gives it: a path
//                           that turns towards an intruder is a collision course the present
//                           course does not show); the earliest CPA is the most urgent (while
//                           avoiding, judged on the present course: the course flown).
//   avoiding  -> rejoining: (a) the one being avoided is behind — its CPA is past (the range is
//                           opening), also for a flight along the path's course, by at least
//                           `behind_distance_m` of relative travel along that course — and no
//                           obstacle is on a collision course (safety-radius protection only:
//                           under well clear a rejoin 150 m past the CPA cuts back into the
//                           cylinder); or (b) every detected obstacle is clear (is_clear: no
//                           collision course, outside `clear_factor` times the protected volume
//                           at its CPA, and behind or clear along the path's course), so
//                           avoidance also ends for an intruder that diverges or turns away and is
//                           never "behind" along the path; or (c) it is no longer detected.
//                           Why a distance past the CPA: the rejoin cuts back towards the path, and
//                           a cut started abeam would head back into the safety circle. Why not a
//                           separation test alone: once the range opens the closest approach is
//                           over, and an aircraft told to keep avoiding there would orbit it.
//                           If rejoining turns back into a collision course, avoiding resumes.
//                           (a) and (b) also need the rejoin's predicted track clear
//                           (Threat::rejoin_clear: outside rejoin_clear_factor times the protected
//                           volume, judged by the supervisor, which knows the rejoin it flies):
//                           behind along the path's course is not behind along the path when
//                           the path weaves (a plan in a strong wind), and the rejoin then cuts
//                           back towards the obstacle.
//                           (a) and (b) need an observable threat (Threat::observable: a tracked
//                           obstacle's covariance within bounds): an estimate that may be far off
//                           is never taken as behind or clear, so the avoidance goes on.
//   rejoining -> tracking : the cross-track error to the path is below `rejoin_cross_track_m`.
//   rejoining -> avoiding : a (new) collision course, as from tracking.
// Protection: `safety_radius` (a sphere of safety_radius_m about the obstacle's surface, the
// default) or `well_clear` (the DO-365B non-cooperative well-clear cylinder about its centre,
// 2200 ft horizontal and 450 ft vertical by default, configurable).
// The logic only decides the mode; what each mode does (weights, feature reference) is the
// supervisor's business (mission/sense_and_avoid.hpp).
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <optional>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "mms/core/angles.hpp"
#include "mms/core/error.hpp"
#include "mms/sensing/detection.hpp"

namespace mms::guidance {

namespace detail {
/// A length or time for a log line, one decimal ("12.3"), not the 17 digits of mms::detail::concat.
inline std::string one_decimal(double v)
{
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.1f", v);
    return buf;
}
} // namespace detail

/// The guidance mode; the integer values are the `mode` column of trajectory.csv.
enum class AvoidanceMode : int { tracking = 0, avoiding = 1, rejoining = 2 };

inline const char* to_string(AvoidanceMode m) noexcept
{
    switch (m) {
    case AvoidanceMode::tracking: return "tracking";
    case AvoidanceMode::avoiding: return "avoiding";
    case AvoidanceMode::rejoining: return "rejoining";
    }
    return "?";
}

/// What the avoidance keeps free of other traffic.
enum class Protection {
    safety_radius, ///< a sphere of safety_radius_m about the obstacle's surface (the default)
    well_clear,    ///< the DO-365-style well-clear cylinder (WellClear), about the obstacle's centre
};

inline const char* to_string(Protection p) noexcept
{
    return p == Protection::well_clear ? "well_clear" : "safety_radius";
}

/// A well-clear cylinder: horizontal and vertical separations of two aircraft's centres.
/// Defaults: DO-365B's non-cooperative volume (2200 ft and 450 ft, no time threshold: a
/// non-cooperative intruder's range rate is not trusted enough for tau).
struct WellClear {
    double horizontal_m = 2200.0 * 0.3048;
    double vertical_m = 450.0 * 0.3048;

    /// True when a relative position (NED) is inside the cylinder.
    bool inside(const Vec3& relative_ned) const noexcept
    {
        return relative_ned.head<2>().norm() < horizontal_m && std::abs(relative_ned.z()) < vertical_m;
    }
    void validate() const
    {
        require_positive(horizontal_m, "well clear horizontal_m");
        require_positive(vertical_m, "well clear vertical_m");
    }
};

/// Thresholds of the mode logic.
struct AvoidanceSettings {
    /// Required clearance from an obstacle's surface [m]. 150 m is the Aerosonde's turn radius
    /// at 25 m/s and a 25 deg bank (V^2 / (g tan 25 deg) = 137 m) rounded up: an aircraft that
    /// keeps this clearance can still turn through 180 deg away from the obstacle without coming
    /// closer, and the margin covers the NMPC's few-metre tracking error.
    double safety_radius_m = 150.0;
    /// A CPA farther ahead than this is not yet a threat [s]. 90 s covers the paper's 2 km
    /// detection range at the 25 m/s cruise (80 s), so an obstacle on the path is a threat as soon
    /// as it is seen (paper 5.2), while a slow distant crossing does not trigger a manoeuvre.
    double look_ahead_s = 90.0;
    /// Relative travel past the CPA before the rejoin starts [m]. The default, one safety radius,
    /// keeps a rejoin that cuts back at right angles from re-entering the safety circle (its line
    /// then passes the obstacle at least this far away).
    double behind_distance_m = 150.0;
    /// Cross-track error below which the path is rejoined [m] (the avoidance ends "back below 10 m").
    double rejoin_cross_track_m = 10.0;
    Protection protection = Protection::safety_radius;
    WellClear well_clear{}; ///< the volume of Protection::well_clear
    /// "Clear" (the general end of avoidance) is this many times outside the protected volume.
    /// 2: a static obstacle passed on the cone (1.5 safety radii) is clear about one safety radius
    /// past abeam, as with behind_distance_m, so a rejoin started there does not cut back in.
    double clear_factor = 2.0;
    /// The rejoin's predicted track (Threat::rejoin_clear) must stay outside this many times the
    /// protected volume. 1.25 (187.5 m from the surface under the safety radius), chosen, not swept:
    /// room for the aircraft's lag behind the glide's reference and for the gusts, below the cone's
    /// passing distance (1.5) that the avoidance flies at.
    double rejoin_clear_factor = 1.25;

    /// The horizontal distance the passing keeps from an obstacle's centre beyond its radius [m]:
    /// `cone_margin` safety radii, or the well-clear radius plus the same absolute margin.
    double passing_margin_m(double cone_margin) const noexcept
    {
        return protection == Protection::well_clear ? well_clear.horizontal_m + (cone_margin - 1.0) * safety_radius_m
                                                    : cone_margin * safety_radius_m;
    }

    void validate() const
    {
        well_clear.validate();
        MMS_CHECK(std::isfinite(clear_factor) && clear_factor >= 1.0,
                  "avoidance clear_factor must be finite and >= 1, got ", clear_factor);
        MMS_CHECK(std::isfinite(rejoin_clear_factor) && rejoin_clear_factor >= 1.0,
                  "avoidance rejoin_clear_factor must be finite and >= 1, got ", rejoin_clear_factor);
        require_positive(safety_radius_m, "avoidance safety_radius_m");
        require_positive(look_ahead_s, "avoidance look_ahead_s");
        require_positive(rejoin_cross_track_m, "avoidance rejoin_cross_track_m");
        MMS_CHECK(std::isfinite(behind_distance_m) && behind_distance_m >= 0.0,
                  "avoidance behind_distance_m must be finite and >= 0, got ", behind_distance_m);
    }
};

/// What the mode logic knows about one detected obstacle: the CPA of its centre (from the range
/// policy's relative state, sensing::estimate_relative) and its radius.
struct Threat {
    int obstacle_id = 0;
    double separation_m = 0.0;     ///< now, to the surface
    sensing::ClosestApproach cpa{}; ///< of the centre
    double radius_m = 0.0;
    /// The CPA and relative speed if the aircraft flew the path's course instead (what the rejoin
    /// will do); the same as `cpa` when no path velocity was given.
    sensing::ClosestApproach path_cpa{};
    double path_relative_speed_mps = 0.0;
    Vec3 relative_ned = Vec3::Zero();       ///< now, centre minus own CG
    Vec3 relative_velocity_ned = Vec3::Zero(); ///< obstacle's minus own
    Vec3 path_relative_velocity_ned = Vec3::Zero(); ///< obstacle's minus the path course's
    /// The relative state is known well enough to judge the obstacle clear (a tracked obstacle's
    /// covariance within bounds, mission/sense_and_avoid.hpp); false: never clear nor behind, the
    /// avoidance goes on (it still ends when the obstacle is no longer detected).
    bool observable = true;
    /// A rejoin started now stays outside AvoidanceSettings::rejoin_clear_factor times the protected
    /// volume along its predicted track over the ground (the supervisor's glide back to the path,
    /// mission/sense_and_avoid.hpp); false: never clear nor behind, the avoidance goes on.
    /// `rejoin_miss_m`: that track's closest approach to the obstacle's surface (infinity: not
    /// predicted, e.g. by a supervisor without a path, or for a moving obstacle).
    bool rejoin_clear = true;
    double rejoin_miss_m = std::numeric_limits<double>::infinity();
    /// The obstacle moves beyond doubt (the supervisor's judgement of its estimate,
    /// mission/sense_and_avoid.hpp estimate_moving); true where nothing judges it (as before).
    bool moving = true;
    /// The CPA (of the centre, within the look-ahead) if the aircraft flew the planned path ahead
    /// from its closest point, turns and climbs included (closest_approach_along), and the relative
    /// position then; empty where no supervisor predicts it (no path).
    std::optional<sensing::ClosestApproach> intent_cpa;
    Vec3 relative_at_intent_cpa = Vec3::Zero();

    double cpa_separation_m() const noexcept { return cpa.distance_m - radius_m; }
    /// The relative position (NED) at the CPA (now when it is past).
    Vec3 relative_at_cpa() const noexcept { return relative_ned + std::max(cpa.time_s, 0.0) * relative_velocity_ned; }
    Vec3 relative_at_path_cpa() const noexcept
    {
        return relative_ned + std::max(path_cpa.time_s, 0.0) * path_relative_velocity_ned;
    }
    /// Relative travel since the CPA along the path's course [m] (negative before it).
    double past_cpa_m() const noexcept { return -path_cpa.time_s * path_relative_speed_mps; }
};

/// The threat for a relative state: obstacle centre minus own CG and velocities, NED.
/// `path_velocity_ned` (optional) is the velocity along the path's course at the own speed: the
/// "behind" test of the rejoin uses it, so an aircraft that turned away is not taken as past the
/// obstacle because it flies away from it.
inline Threat assess_threat(int obstacle_id, const Vec3& relative_ned, const Vec3& obstacle_velocity_ned,
                            const Vec3& own_velocity_ned, double radius_m,
                            const std::optional<Vec3>& path_velocity_ned = std::nullopt)
{
    Threat t;
    t.obstacle_id = obstacle_id;
    t.radius_m = radius_m;
    t.cpa = sensing::closest_approach(relative_ned, obstacle_velocity_ned - own_velocity_ned);
    const Vec3 vp = obstacle_velocity_ned - path_velocity_ned.value_or(own_velocity_ned);
    t.path_cpa = sensing::closest_approach(relative_ned, vp);
    t.path_relative_speed_mps = vp.norm();
    t.separation_m = relative_ned.norm() - radius_m;
    t.relative_ned = relative_ned;
    t.relative_velocity_ned = obstacle_velocity_ned - own_velocity_ned;
    t.path_relative_velocity_ned = vp;
    return t;
}

/// The closest approach of an obstacle at `relative_ned` now (centre minus own CG) moving at
/// `obstacle_velocity_ned` to an aircraft displaced by `own_displacement_ned[k]` from its CG now
/// k * dt_s later (its planned path ahead): the nearest point of the relative track, linear
/// within each step. `relative_at_cpa` receives the relative position there. Throws mms::Error
/// on fewer than two samples or a step that is not positive.
inline sensing::ClosestApproach closest_approach_along(const Vec3& relative_ned, const Vec3& obstacle_velocity_ned,
                                                       std::span<const Vec3> own_displacement_ned, double dt_s,
                                                       Vec3& relative_at_cpa)
{
    MMS_CHECK(own_displacement_ned.size() >= 2 && std::isfinite(dt_s) && dt_s > 0.0,
              "closest_approach_along: need >= 2 samples and dt > 0, got ", own_displacement_ned.size(), " and ", dt_s,
              " s");
    sensing::ClosestApproach best{0.0, std::numeric_limits<double>::infinity()};
    Vec3 r0 = relative_ned - own_displacement_ned[0];
    for (std::size_t k = 0; k + 1 < own_displacement_ned.size(); ++k) {
        const Vec3 r1 =
            relative_ned + (static_cast<double>(k + 1) * dt_s) * obstacle_velocity_ned - own_displacement_ned[k + 1];
        const Vec3 seg = r1 - r0;
        const double l2 = seg.squaredNorm();
        const double f = l2 > 0.0 ? std::clamp(-r0.dot(seg) / l2, 0.0, 1.0) : 0.0;
        const Vec3 r = r0 + f * seg;
        if (r.norm() < best.distance_m) {
            best = {(static_cast<double>(k) + f) * dt_s, r.norm()};
            relative_at_cpa = r;
        }
        r0 = r1;
    }
    return best;
}

/// The obstacle bearing (from the nose, horizontal, positive right) that the nearest heading
/// passing it at `pass_m` would give: the heading offset delta in [0, pi] from the intercept
/// heading (the line of sight for a static or head-on obstacle), turned away on `side` (+1: keep
/// the obstacle to the right, -1: to the left), the smallest one whose horizontal CPA with the
/// relative velocity is >= pass_m (or whose range opens). Returns the obstacle's bearing from that
/// heading (side * delta when static). A static obstacle gives asin(pass / R) (the edge of its collision cone); a
/// moving one the velocity-obstacle edge for the own ground speed. Inside pass_m (R < pass_m) the offset moves aft, to
/// pi/2 + acos(R / pass), so the aircraft opens the range instead of circling. Another obstacle a passing heading must
/// also keep clear of (several intruders at once: the most urgent one is steered on, the heading chosen is safe against
/// all of them).
struct KeepOut {
    Vec3 relative_ned = Vec3::Zero(); ///< centre minus own CG
    Vec3 velocity_ned = Vec3::Zero(); ///< its inertial velocity
    double pass_m = 0.0; ///< horizontal distance to keep from its centre
    /// A CPA later than this does not count (the mode logic's look-ahead) [s].
    double horizon_s = std::numeric_limits<double>::infinity();
};

/// `others`: obstacles the heading must pass as well (horizontal CPA >= their pass_m, or past,
/// or beyond their horizon); the first heading on `side` clear of all of them is taken, and when
/// none is, the one clear of this obstacle alone (the most urgent one first).
inline double passing_bearing(const Vec3& relative_ned, const Vec3& obstacle_velocity_ned, const Vec3& own_velocity_ned,
                              double pass_m, double side, std::span<const KeepOut> others = {})
{
    const Eigen::Vector2d r = relative_ned.head<2>(), vo = obstacle_velocity_ned.head<2>();
    const double range = r.norm(), speed = own_velocity_ned.head<2>().norm();
    MMS_CHECK(std::isfinite(range) && vo.allFinite() && std::isfinite(speed) && pass_m > 0.0,
              "passing_bearing: non-finite geometry or pass distance ", pass_m);
    if (range < pass_m) return side * (0.5 * pi + std::acos(range / pass_m));
    if (speed <= 0.0) return side * std::asin(pass_m / range);
    const double los = std::atan2(r.y(), r.x());
    // The scan starts inside the collision set: at the intercept heading (the relative velocity
    // straight at the obstacle: the own velocity matches the obstacle's across the line of sight),
    // which is the line of sight for a static or head-on one. Why not the line of sight itself:
    // flying at a crossing intruder's present position passes behind it, so a scan from there
    // stopped at once and returned a bearing of 0 on either side; a one-sided bound of 0 then let
    // the aircraft hold the constant-bearing collision course (measured: 56-106 m and a collision
    // at 32-60 m/s closing).
    const Eigen::Vector2d u = r / range;
    const double vo_along = vo.dot(u);
    const Eigen::Vector2d vo_across = vo - vo_along * u;
    double centre = los;
    if (vo_across.norm() < speed) {
        const double own_along = std::sqrt(speed * speed - vo_across.squaredNorm());
        if (own_along > vo_along) {
            const Eigen::Vector2d vi = vo_across + own_along * u;
            centre = std::atan2(vi.y(), vi.x());
        }
    }
    // An intruder overtaking from behind puts the intercept heading aft of abeam: a scan from
    // there returned a near reversal (159 deg, measured) that the aircraft never finished before
    // it was hit. From the own course a small turn away already lets the faster intruder by.
    const double course = std::atan2(own_velocity_ned.y(), own_velocity_ned.x());
    if (std::abs(angle_diff(centre, course)) > 0.5 * pi) centre = course;
    const auto bearing_at = [&](double delta) { return angle_diff(los, centre - side * delta); };
    for (const KeepOut& k : others)
        MMS_CHECK(k.relative_ned.allFinite() && k.velocity_ned.allFinite() && k.pass_m > 0.0 &&
                      !std::isnan(k.horizon_s),
                  "passing_bearing: non-finite keep-out geometry or pass distance ", k.pass_m);
    const auto clears = [&](const Eigen::Vector2d& rr, const Eigen::Vector2d& vobs, double pass, double horizon,
                            const Eigen::Vector2d& own) {
        const Eigen::Vector2d vrel = vobs - own;
        const double vv = vrel.squaredNorm();
        const double t = vv > 1e-12 ? -rr.dot(vrel) / vv : 0.0;
        return t <= 0.0 || t > horizon || (rr + t * vrel).norm() >= pass;
    };
    const auto passes = [&](double delta, bool with_others) {
        const double h = centre - side * delta;
        const Eigen::Vector2d own = speed * Eigen::Vector2d(std::cos(h), std::sin(h));
        if (!clears(r, vo, pass_m, std::numeric_limits<double>::infinity(), own)) return false;
        if (with_others)
            for (const KeepOut& k : others)
                if (!clears(k.relative_ned.head<2>(), k.velocity_ned.head<2>(), k.pass_m, k.horizon_s, own))
                    return false;
        return true;
    };
    // Scan in 1-degree steps for the first passing offset, then bisect it to 1e-6 rad.
    constexpr int scan = 180;
    for (const bool with_others : {true, false}) {
        if (!with_others && others.empty()) break;
        double lo = 0.0;
        if (passes(0.0, with_others)) return bearing_at(0.0);
        for (int k = 1; k <= scan; ++k) {
            double hi = pi * k / scan;
            if (passes(hi, with_others)) {
                for (int it = 0; it < 30 && hi - lo > 1e-6; ++it) {
                    const double mid = 0.5 * (lo + hi);
                    (passes(mid, with_others) ? hi : lo) = mid;
                }
                return bearing_at(hi);
            }
            lo = hi;
        }
    }
    return side * pi; // nothing passes (an intruder faster than us, dead astern): put it behind
}

/// The crab angle (ground course minus heading, rad) that flies the ground course `course` at the
/// horizontal airspeed `airspeed_mps` in the wind `wind_ned`: asin of the wind across the course
/// (to its right) over the airspeed. The heading course - crab then has ground course `course`.
/// A wind across the course at or above the airspeed has no such heading: the crab is held at
/// asin(0.95) (72 deg); below 1 m/s of airspeed it is 0.
inline double crab_angle(double course, double airspeed_mps, const Vec3& wind_ned) noexcept
{
    constexpr double min_airspeed_mps = 1.0, max_sin_crab = 0.95;
    if (!(airspeed_mps > min_airspeed_mps)) return 0.0;
    const double across = -wind_ned.x() * std::sin(course) + wind_ned.y() * std::cos(course);
    return std::asin(std::clamp(across / airspeed_mps, -max_sin_crab, max_sin_crab));
}

/// The passing side chosen when avoidance starts, and the heading change each side's
/// velocity-obstacle edge (passing_bearing) needs from the current course.
struct PassingSide {
    double side = 1.0; ///< +1: keep the obstacle to the right, -1: to the left
    double bearing_rad = 0.0; ///< passing_bearing on that side
    double across_mps = 0.0; ///< obstacle velocity across the line of sight (+: to the right)
    double turn_starboard_rad = 0.0; ///< heading change keeping it to the right (<0: turn left)
    double turn_port_rad = 0.0; ///< heading change keeping it to the left (>0: turn right)
};

/// Chooses the side of a passing once, when avoidance starts: behind an obstacle that moves across
/// the line of sight faster than `across_tie_mps` (turn towards where it comes from: from the
/// right, keep it to port), else starboard, the paper's side (f* = (90, 90) deg; static, head-on,
/// overtaken). Why behind and not the smaller heading change: against a crossing intruder the edge
/// ahead of it is the nearer one (the own velocity is closer to the velocity obstacle's apex
/// there), but it means flying along with the intruder at a small relative speed, so the margin
/// erodes with any lag of the turn; the fixed starboard side did that against traffic from the
/// right (measured on the Aerosonde, 32-60 m/s closing: 56-106 m and a collision). Behind it the
/// intruder moves away from the own track: a late or slow turn still passes.
inline PassingSide choose_passing_side(const Vec3& relative_ned, const Vec3& obstacle_velocity_ned,
                                       const Vec3& own_velocity_ned, double pass_m, double across_tie_mps = 1.0)
{
    const Eigen::Vector2d r = relative_ned.head<2>(), v = own_velocity_ned.head<2>(),
                          vo = obstacle_velocity_ned.head<2>();
    MMS_CHECK(r.allFinite() && v.allFinite() && vo.allFinite() && r.norm() > 0.0 && std::isfinite(across_tie_mps) &&
                  across_tie_mps >= 0.0,
              "choose_passing_side: non-finite or zero geometry, or a bad tie speed ", across_tie_mps);
    PassingSide p;
    // NED: x north, y east; a positive 2-D cross product of the line of sight and the velocity is
    // a motion to the right of the line of sight.
    const Eigen::Vector2d u = r.normalized();
    p.across_mps = u.x() * vo.y() - u.y() * vo.x();
    const double course = v.squaredNorm() > 0.0 ? std::atan2(v.y(), v.x()) : 0.0;
    const double bearing = angle_diff(std::atan2(r.y(), r.x()), course);
    const double b_stbd = passing_bearing(relative_ned, obstacle_velocity_ned, own_velocity_ned, pass_m, 1.0);
    const double b_port = passing_bearing(relative_ned, obstacle_velocity_ned, own_velocity_ned, pass_m, -1.0);
    p.turn_starboard_rad = angle_diff(bearing, b_stbd);
    p.turn_port_rad = angle_diff(bearing, b_port);
    // Moving to the left across the line of sight (came from the right): pass behind = keep it to port.
    p.side = p.across_mps < -across_tie_mps ? -1.0 : 1.0;
    p.bearing_rad = p.side > 0.0 ? b_stbd : b_port;
    return p;
}

/// One logged change of mode.
struct ModeTransition {
    double t_s = 0.0;
    AvoidanceMode from = AvoidanceMode::tracking, to = AvoidanceMode::tracking;
    int obstacle_id = -1; ///< the obstacle concerned, -1 when none (rejoined)
    std::string reason;
};

/// The tracking / avoiding / rejoining state machine. Call update() once per guidance step.
class AvoidanceModeLogic {
public:
    explicit AvoidanceModeLogic(AvoidanceSettings settings = {}) : s_(settings) { s_.validate(); }

    AvoidanceMode mode() const noexcept { return mode_; }
    const AvoidanceSettings& settings() const noexcept { return s_; }
    /// The obstacle being avoided (set on entering avoiding; kept through rejoining).
    std::optional<int> active_obstacle() const noexcept { return active_; }
    const std::vector<ModeTransition>& transitions() const noexcept { return log_; }

    /// True when `t` is a collision course under the settings: its CPA, on the present course or
    /// along the planned path ahead, lies ahead within the look-ahead and inside the protected volume.
    bool on_collision_course(const Threat& t) const noexcept
    {
        return on_collision_course_now(t) || on_collision_course_along_plan(t);
    }

    /// The test on the present course alone.
    bool on_collision_course_now(const Threat& t) const noexcept
    {
        return t.cpa.time_s >= 0.0 && t.cpa.time_s <= s_.look_ahead_s && inside_protected(t, t.relative_at_cpa(), 1.0);
    }

    /// The same test along the planned path ahead (Threat::intent_cpa; false where not given). A
    /// nearest point at the end of the look-ahead is not a CPA within it (the range still closing).
    bool on_collision_course_along_plan(const Threat& t) const noexcept
    {
        return t.intent_cpa && t.intent_cpa->time_s < s_.look_ahead_s &&
               inside_protected(t, t.relative_at_intent_cpa, 1.0);
    }

    /// When the collision course's CPA comes, for the urgency: the present course's where that is
    /// one, else (along_plan) the planned path's; infinity when neither is.
    double collision_time_s(const Threat& t, bool along_plan = true) const noexcept
    {
        if (on_collision_course_now(t)) return t.cpa.time_s;
        if (along_plan && on_collision_course_along_plan(t)) return t.intent_cpa->time_s;
        return std::numeric_limits<double>::infinity();
    }

    /// The same test if the aircraft flew the path's course (what the rejoin will do).
    bool on_collision_course_along_path(const Threat& t) const noexcept
    {
        return t.path_cpa.time_s >= 0.0 && t.path_cpa.time_s <= s_.look_ahead_s &&
               inside_protected(t, t.relative_at_path_cpa(), 1.0);
    }

    /// Clear: no collision course on the present course; outside clear_factor times the
    /// protected volume now if the range is opening, or at the CPA if it is closing; and along
    /// the path's course behind by behind_distance_m (CPA past) or passing outside clear_factor
    /// times the volume (CPA ahead). Why the path's course: the rejoin cuts back to the path, so
    /// an obstacle clear of the present course only is not done with. A diverging intruder (one
    /// that turned away) ends up clear however it goes, and a static obstacle falls behind as the
    /// aircraft flies on, so avoidance always ends; what keeps it going is an obstacle that stays
    /// on the path ahead.
    bool is_clear(const Threat& t) const noexcept
    {
        if (!t.observable || !t.rejoin_clear || on_collision_course(t) ||
            inside_protected(t, t.relative_at_cpa(), s_.clear_factor))
            return false;
        if (t.path_cpa.time_s < 0.0) return t.past_cpa_m() >= s_.behind_distance_m;
        return !inside_protected(t, t.relative_at_path_cpa(), s_.clear_factor);
    }

    /// Whether a point of the rejoin's predicted track, at relative position `relative_ned` (the
    /// obstacle's centre minus that point), is outside rejoin_clear_factor times the protected
    /// volume (what Threat::rejoin_clear asks of every point).
    bool rejoin_point_clear(const Threat& t, const Vec3& relative_ned) const noexcept
    {
        return !inside_protected(t, relative_ned, s_.rejoin_clear_factor);
    }

    /// Advances the logic at time t_s with the threats of the detected obstacles and the current
    /// cross-track error; returns the (possibly new) mode. Throws on non-finite input or time
    /// going backwards.
    AvoidanceMode update(double t_s, std::span<const Threat> threats, double cross_track_m)
    {
        require_finite(t_s, "avoidance update time [s]");
        require_finite(cross_track_m, "avoidance cross-track error [m]");
        MMS_CHECK(t_s >= last_t_, "avoidance update time went backwards: ", t_s, " after ", last_t_);
        last_t_ = t_s;
        // While avoiding, the urgency is judged on the course flown, not on the plan left: ranked by
        // the plan, a passed intruder stayed the one steered on while one overtaking on the course
        // flown closed to 85 m (campaign mission 663). The plan still keeps the avoidance going
        // (is_clear) while it leads into an obstacle.
        const Threat* urgent = most_urgent(threats, mode_ != AvoidanceMode::avoiding);
        switch (mode_) {
        case AvoidanceMode::tracking:
        case AvoidanceMode::rejoining:
            if (urgent != nullptr) {
                start_avoiding(t_s, *urgent);
            } else if (mode_ == AvoidanceMode::rejoining && std::abs(cross_track_m) < s_.rejoin_cross_track_m) {
                change(t_s, AvoidanceMode::tracking, -1,
                       mms::detail::concat("cross-track error ", detail::one_decimal(std::abs(cross_track_m)), " m < ",
                                           s_.rejoin_cross_track_m, " m"));
                active_.reset();
            }
            break;
        case AvoidanceMode::avoiding:
            if (urgent != nullptr) {
                active_ = urgent->obstacle_id; // follow the most urgent one
            } else {
                const Threat* act = find(threats, *active_);
                const bool all_clear =
                    std::all_of(threats.begin(), threats.end(), [&](const Threat& t) { return is_clear(t); });
                if (act == nullptr) {
                    change(t_s, AvoidanceMode::rejoining, *active_, "obstacle no longer detected");
                } else if (s_.protection == Protection::safety_radius && act->observable && act->rejoin_clear &&
                           act->cpa.time_s < 0.0 && act->path_cpa.time_s < 0.0 &&
                           act->past_cpa_m() >= s_.behind_distance_m && !on_collision_course_along_plan(*act)) {
                    change(t_s, AvoidanceMode::rejoining, act->obstacle_id,
                           mms::detail::concat("obstacle behind (path CPA ", detail::one_decimal(-act->path_cpa.time_s),
                                               " s, ", detail::one_decimal(act->past_cpa_m()),
                                               " m ago) and clear (separation ", detail::one_decimal(act->separation_m),
                                               " m, no collision course", rejoin_clause(*act), ")"));
                } else if (all_clear) {
                    change(t_s, AvoidanceMode::rejoining, act->obstacle_id,
                           mms::detail::concat("every obstacle clear (", threats.size(),
                                               " detected: none on a collision course, ranges opening, obstacle ",
                                               act->obstacle_id, " at ", detail::one_decimal(act->separation_m),
                                               " m from its surface", rejoin_clause(*act), ")"));
                }
            }
            break;
        }
        return mode_;
    }

private:
    /// Inside `factor` times the protected volume at relative position `rel` (centre minus CG).
    bool inside_protected(const Threat& t, const Vec3& rel, double factor) const noexcept
    {
        if (s_.protection == Protection::well_clear)
            return rel.head<2>().norm() - t.radius_m < factor * s_.well_clear.horizontal_m &&
                   std::abs(rel.z()) - t.radius_m < factor * s_.well_clear.vertical_m;
        return rel.norm() - t.radius_m < factor * s_.safety_radius_m;
    }

    /// The rejoin's predicted miss for a transition's reason ("" when not predicted).
    static std::string rejoin_clause(const Threat& t)
    {
        if (!std::isfinite(t.rejoin_miss_m)) return "";
        return mms::detail::concat("; the rejoin passes ", detail::one_decimal(t.rejoin_miss_m), " m from its surface");
    }

    /// The collision-course threat with the earliest CPA (on the present course, or also along
    /// the plan when `along_plan`), or nullptr.
    const Threat* most_urgent(std::span<const Threat> threats, bool along_plan) const noexcept
    {
        const Threat* best = nullptr;
        double best_t = std::numeric_limits<double>::infinity();
        for (const Threat& t : threats)
            if (const double when = collision_time_s(t, along_plan); when < best_t) best = &t, best_t = when;
        return best;
    }

    static const Threat* find(std::span<const Threat> threats, int id) noexcept
    {
        for (const Threat& t : threats)
            if (t.obstacle_id == id) return &t;
        return nullptr;
    }

    void start_avoiding(double t_s, const Threat& t)
    {
        active_ = t.obstacle_id;
        const bool present = on_collision_course_now(t);
        change(t_s, AvoidanceMode::avoiding, t.obstacle_id,
               mms::detail::concat(
                   "obstacle ", t.obstacle_id, " on a collision course", present ? "" : " along the planned path",
                   ": CPA ", detail::one_decimal((present ? t.cpa.distance_m : t.intent_cpa->distance_m) - t.radius_m),
                   " m from its surface in ", detail::one_decimal(present ? t.cpa.time_s : t.intent_cpa->time_s),
                   " s (",
                   s_.protection == Protection::well_clear
                       ? mms::detail::concat("well clear ", detail::one_decimal(s_.well_clear.horizontal_m), " m / ",
                                             detail::one_decimal(s_.well_clear.vertical_m), " m")
                       : mms::detail::concat("safety radius ", s_.safety_radius_m, " m"),
                   ")"));
    }

    void change(double t_s, AvoidanceMode to, int id, std::string reason)
    {
        log_.push_back({t_s, mode_, to, id, std::move(reason)});
        mode_ = to;
    }

    AvoidanceSettings s_;
    AvoidanceMode mode_ = AvoidanceMode::tracking;
    std::optional<int> active_;
    std::vector<ModeTransition> log_;
    double last_t_ = -std::numeric_limits<double>::infinity();
};

} // namespace mms::guidance
