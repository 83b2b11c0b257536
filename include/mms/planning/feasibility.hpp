// mms/planning/feasibility.hpp — an independent check of any planned path against the kinematic
// limits of eq. 1 and the terrain: turn rate vs V/R, |gamma| vs gamma_max, speed, minimum terrain
// clearance along every segment (exact on the bilinear DEM, not only at waypoints), map bounds,
// ceiling, start and goal match. Used by every planner test and reported by the examples.
//
// Rates and angles are measured from the geometry of the dense samples (chord headings and
// slopes), not only read from the reported chi and gamma, so bookkeeping bugs show too. The turn
// rate at a sample is the change of chord course over the mean duration of its two chords (exact
// for a uniformly sampled arc); a polyline corner between long legs shows as a course mismatch
// (the reported chi jumps where the chords do not turn smoothly).
//
// The limits come from the model (feasibility_limits(model, h_min)): speed range, climb and
// descent angles, turn rate, so a user's variable-speed model is checked against its own
// envelope. The terrain is a grid or a terrain::SourceSurface (the DEM as read, at its own
// resolution): verify against the source, not the grid the planner searched on.
//
// In a forecast wind (FeasibilityLimits::wind; docs/planning.md) the limits are the air mass's and the
// path is the ground track: at each chord the verifier takes the wind there and checks the ground
// turn rate against what an air-mass turn at max_turn_rate gives over the ground on that course,
// (V/R) sqrt(Vh^2 - w_n^2) / Vg (Vh the horizontal airspeed, w_n the crosswind, Vg the ground
// speed along the course: downwind a turn of radius R in the air is a ground turn of radius
// R (V + W)^2 / V^2), the chord's flight-path angle against the steepest one the climb and descent
// limits give on that course, atan(V sin(gamma_max) / Vg), and each sample's airspeed
// |ground velocity - wind| against the speed range. The turn rate between two chords is held to
// the largest limit over the courses between theirs (the ground course passes through them all),
// and a chord's speed is checked as the airspeed of its mean velocity, |chord / dt - wind|. A
// chord's slope and course are compared with those of the chord of its air-mass arc (the ends'
// air headings from their courses, the chord sinc(dpsi / 2) times the arc): exact for
// the model's flights in any wind it allows, where the ground-only measures drifted near the
// cusps of upwind turns.
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "mms/core/angles.hpp"
#include "mms/core/error.hpp"
#include "mms/planning/goal_region.hpp"
#include "mms/planning/concepts.hpp"
#include "mms/planning/path.hpp"
#include "mms/planning/wind_field.hpp"
#include "mms/terrain/elevation_grid.hpp"
#include "mms/terrain/segment_query.hpp"
#include "mms/terrain/source_surface.hpp"

namespace mms::planning {

struct FeasibilityLimits {
    double speed_mps = 25.0;                   ///< V of a constant-speed model
    std::optional<double> min_speed_mps;       ///< speed range (each defaults to speed_mps)
    std::optional<double> max_speed_mps;
    double max_turn_rate_radps = 25.0 / 150.0; ///< V/R
    double max_climb_rad = deg_to_rad(6.0);
    std::optional<double> max_descent_rad;     ///< largest |gamma| going down (default max_climb_rad)
    double min_clearance_m = 100.0;
    std::optional<double> ceiling_m;
    /// The wind the path must be flyable in: the speed, turn-rate and climb limits above are the
    /// air mass's (calm: they apply over the ground, as in still air).
    WindField wind;

    double speed_low() const noexcept { return min_speed_mps.value_or(speed_mps); }
    double speed_high() const noexcept { return max_speed_mps.value_or(speed_mps); }
    double descent() const noexcept { return max_descent_rad.value_or(max_climb_rad); }
};

/// The limits a path of model m must respect, read from the model (StatesLimits,
/// planning/concepts.hpp). Optional capabilities: `min_speed()` / `max_speed()` (SpeedRange, m/s;
/// without them the model flies at constant speed, that of speed(State{}), or airspeed(State{})
/// with ReportsAirspeed), `min_climb_angle()` (DescentLimit, rad, the steepest descent as a
/// negative angle; without it descent is limited like climb), `wind_field()` (FliesInWindField).
template <StatesLimits M>
FeasibilityLimits feasibility_limits(const M& m, double min_clearance_m, std::optional<double> ceiling_m = std::nullopt)
{
    static_assert(detail::VehicleCapabilities<M>::checked);
    FeasibilityLimits l;
    if constexpr (SpeedRange<M>) {
        l.min_speed_mps = static_cast<double>(m.min_speed());
        l.max_speed_mps = static_cast<double>(m.max_speed());
        l.speed_mps = *l.max_speed_mps;
    } else {
        static_assert(std::default_initializable<typename M::State>,
                      "feasibility_limits: a model without min_speed()/max_speed() is taken to fly "
                      "at constant speed, read from speed(State{}); its State must be default-constructible");
        // A model flying in a wind states its airspeed (speed() is over the ground).
        if constexpr (ReportsAirspeed<M>)
            l.speed_mps = static_cast<double>(m.airspeed(typename M::State{}));
        else
            l.speed_mps = static_cast<double>(m.speed(typename M::State{}));
    }
    l.max_turn_rate_radps = static_cast<double>(m.max_turn_rate());
    l.max_climb_rad = static_cast<double>(m.max_climb_angle());
    if constexpr (DescentLimit<M>) l.max_descent_rad = -static_cast<double>(m.min_climb_angle());
    l.min_clearance_m = min_clearance_m;
    l.ceiling_m = ceiling_m;
    if constexpr (FliesInWindField<M>) l.wind = m.wind_field();
    return l;
}

struct FeasibilityTolerances {
    double relative = 1e-3;          ///< on turn rate, climb angle and speed limits
    double clearance_m = 1e-6;       ///< on the clearance floor
    double start_m = 1e-6;           ///< first sample vs the start position
    double heading_rad = 0.02;       ///< chord heading vs the reported chi
};

struct FeasibilityReport {
    bool feasible = false;
    double max_turn_rate_radps = 0.0; ///< from chord headings of consecutive dense segments
    double max_turn_rate_limit = 0.0;
    double max_abs_gamma_rad = 0.0;   ///< max of reported |gamma| and segment slope angles
    double max_gamma_limit = 0.0;
    double max_gamma_rad = 0.0;       ///< steepest climb (reported or chord), rad
    double min_gamma_rad = 0.0;       ///< steepest descent (reported or chord), rad, <= 0
    double max_descent_limit = 0.0;
    /// Largest of: a reported speed's distance outside [min, max speed], and |segment length / dt
    /// - mean reported speed| (the chord, so slightly short on arcs). In wind the airspeeds: each
    /// sample's, and each chord's |segment / dt - wind| outside [min speed sinc(omega dt / 2), max
    /// speed] (omega the turn rate limit: the chord of the air-mass arc).
    double max_speed_error_mps = 0.0;
    double min_clearance_m = std::numeric_limits<double>::infinity(); ///< along every segment
    double min_clearance_limit = 0.0;
    double max_altitude_m = -std::numeric_limits<double>::infinity();
    /// Chord course vs the reported chi: the mean of the ends' (in wind, the ground course of
    /// the air chord along the mean of the ends' air headings).
    double max_heading_mismatch_rad = 0.0;
    double start_error_m = 0.0;
    double goal_horizontal_error_m = 0.0;
    double goal_altitude_error_m = 0.0;
    /// In wind: the largest ratio of the measured ground turn rate, climb and descent angle to
    /// the limit the aircraft has on that course in that wind (<= 1 flyable; 0 in still air).
    double max_turn_rate_ratio = 0.0;
    double max_climb_ratio = 0.0;
    double max_descent_ratio = 0.0;
    bool inside_map = true;
    bool goal_reached = false;
    std::vector<std::string> violations; ///< one line per failed check
};

namespace detail {
inline double clearance_along(const terrain::ElevationGrid& g, const Vec3& a, const Vec3& b)
{
    return terrain::min_clearance_along(g, a, b);
}
inline double clearance_along(const terrain::SourceSurface& s, const Vec3& a, const Vec3& b)
{
    return s.min_clearance_along(a, b);
}
inline double clearance_at(const terrain::ElevationGrid& g, const Vec3& p) { return g.clearance(p); }
inline double clearance_at(const terrain::SourceSurface& s, const Vec3& p) { return s.clearance(p); }

template <class Surface>
FeasibilityReport verify_path_on(const Path& path, const Surface& grid, const FeasibilityLimits& lim, const Vec3& start,
                                 const GoalRegion& goal, const FeasibilityTolerances& tol);
} // namespace detail

/// Checks `path` (its dense samples) against the limits on the bilinear surface of `grid`.
/// Never throws for an infeasible path: the report says what fails. Throws mms::Error only for
/// NaN limits or an empty path.
inline FeasibilityReport verify_path(const Path& path, const terrain::ElevationGrid& grid, const FeasibilityLimits& lim,
                                     const Vec3& start, const GoalRegion& goal, const FeasibilityTolerances& tol = {})
{
    return detail::verify_path_on(path, grid, lim, start, goal, tol);
}

/// The same check with the clearance measured on the source DEM at its own resolution.
inline FeasibilityReport verify_path(const Path& path, const terrain::SourceSurface& source,
                                     const FeasibilityLimits& lim, const Vec3& start, const GoalRegion& goal,
                                     const FeasibilityTolerances& tol = {})
{
    return detail::verify_path_on(path, source, lim, start, goal, tol);
}

/// The check with the limits read from the model (feasibility_limits).
template <StatesLimits M, class Surface>
FeasibilityReport verify_path(const Path& path, const Surface& surface, const M& model, double min_clearance_m,
                              const Vec3& start, const GoalRegion& goal, std::optional<double> ceiling_m = std::nullopt,
                              const FeasibilityTolerances& tol = {})
{
    return detail::verify_path_on(path, surface, feasibility_limits(model, min_clearance_m, ceiling_m), start, goal,
                                  tol);
}

namespace detail {

inline void check_feasibility_limits(const FeasibilityLimits& lim)
{
    require_positive(lim.speed_low(), "feasibility minimum speed");
    MMS_CHECK(lim.speed_high() >= lim.speed_low(), "feasibility speed range [", lim.speed_low(), ", ", lim.speed_high(),
              "] m/s is empty");
    require_positive(lim.descent(), "feasibility max_descent_rad");
    require_positive(lim.max_turn_rate_radps, "feasibility max_turn_rate_radps");
    require_positive(lim.max_climb_rad, "feasibility max_climb_rad");
    require_finite(lim.min_clearance_m, "feasibility min_clearance_m");
}

/// What each dense sample reports: flight-path angles, altitude, speed against the range, map.
/// In wind the range bounds the airspeed, |ground velocity - the limits' wind there|.
template <class Surface>
void measure_samples(const std::vector<Waypoint>& d, const Surface& grid, const FeasibilityLimits& lim,
                     FeasibilityReport& r)
{
    for (const Waypoint& w : d) {
        r.max_gamma_rad = std::max(r.max_gamma_rad, w.gamma);
        r.min_gamma_rad = std::min(r.min_gamma_rad, w.gamma);
        r.max_altitude_m = std::max(r.max_altitude_m, w.position.z());
        const double air = lim.wind.calm() ? w.speed : (ground_velocity(w) - lim.wind.at(w.position)).norm();
        const double outside = std::max({0.0, lim.speed_low() - air, air - lim.speed_high()});
        r.max_speed_error_mps = std::max(r.max_speed_error_mps, outside);
        if (!grid.contains(w.position.x(), w.position.y())) r.inside_map = false;
    }
}

/// What the chords between samples show: speed against the path's own geometry, slope, turn
/// rate, the reported course against the chord's, terrain clearance along each chord.
template <class Surface>
void measure_segments(const std::vector<Waypoint>& d, const Surface& grid, const FeasibilityLimits& lim,
                      FeasibilityReport& r)
{
    double prev_course = 0.0;
    for (std::size_t i = 1; i < d.size(); ++i) {
        const Vec3 a = d[i - 1].position, b = d[i].position;
        const double dt = d[i].t_s - d[i - 1].t_s;
        const Vec3 delta = b - a;
        const double horiz = std::hypot(delta.x(), delta.y());
        if (lim.wind.calm()) {
            const double mean_speed = 0.5 * (d[i - 1].speed + d[i].speed);
            r.max_speed_error_mps = std::max(r.max_speed_error_mps, std::abs(delta.norm() / dt - mean_speed));
        } else {
            // In wind the ground speed along a turn is not the mean of its ends' (it swings by
            // 2 W per air-mass circle), and it jumps at a node where the climb command changes (a
            // node reports the incoming step's). The chord's air-mass velocity, delta / dt - W, is
            // the mean of the air velocity over it: at a constant airspeed V turning at most at
            // omega its magnitude lies in [V sinc(omega dt / 2), V] (the chord of the air-mass arc).
            const double air = (delta / dt - lim.wind.at(a + 0.5 * delta)).norm();
            const double half_turn = 0.5 * lim.max_turn_rate_radps * dt;
            const double low = lim.speed_low() * (half_turn > 0.0 ? std::sin(half_turn) / half_turn : 1.0);
            r.max_speed_error_mps = std::max({r.max_speed_error_mps, low - air, air - lim.speed_high()});
        }
        const double slope = std::atan2(delta.z(), horiz);
        r.max_gamma_rad = std::max(r.max_gamma_rad, slope);
        r.min_gamma_rad = std::min(r.min_gamma_rad, slope);
        const double course = std::atan2(delta.y(), delta.x());
        if (horiz > 1e-9) {
            // The chord of an arc runs along the mean of its end courses (in wind, of the air
            // headings: measure_drifted).
            if (lim.wind.calm()) {
                const double mean_chi = wrap_pi(d[i - 1].chi + 0.5 * angle_diff(d[i].chi, d[i - 1].chi));
                r.max_heading_mismatch_rad =
                    std::max(r.max_heading_mismatch_rad, std::abs(angle_diff(course, mean_chi)));
            }
            if (i >= 2) {
                const double dt_prev = d[i - 1].t_s - d[i - 2].t_s;
                const double rate = std::abs(angle_diff(course, prev_course)) / (0.5 * (dt + dt_prev));
                r.max_turn_rate_radps = std::max(r.max_turn_rate_radps, rate);
            }
            prev_course = course;
        }
        if (grid.contains(a.x(), a.y()) && grid.contains(b.x(), b.y()))
            r.min_clearance_m = std::min(r.min_clearance_m, clearance_along(grid, a, b));
    }
}

/// The limits over the ground on course chi in the horizontal wind w, for an aircraft at airspeed
/// v whose vertical speed is vz (the turn) or that climbs at its limit (the angles).
struct DriftedLimits {
    /// The ground course rate of an air-mass turn at rate `air_rate`: air_rate Vh cos(crab) / Vg.
    static double turn_rate(double air_rate, double v, double vz, double chi, const Vec3& w) noexcept
    {
        const double vh = std::sqrt(std::max(v * v - vz * vz, 0.0));
        const double w_n = -w.x() * std::sin(chi) + w.y() * std::cos(chi);
        const double w_t = w.x() * std::cos(chi) + w.y() * std::sin(chi);
        const double along = std::sqrt(std::max(vh * vh - w_n * w_n, 0.0)); // Vh cos(crab)
        const double vg = w_t + along;
        return vg > 0.0 ? air_rate * along / vg : 0.0;
    }
    /// The largest turn_rate over the courses from chi_a to chi_b (the shorter way round): the
    /// ground course of a turn passes through every course between two chords', and the limit
    /// peaks on the course into the wind, falling monotonically from there to downwind on either
    /// side (with theta the course's angle from the course into the wind, the limit is
    /// 1 / (1 - W cos(theta) / Vh cos(crab)) times air_rate, and cos(theta) / Vh cos(crab) has the
    /// derivative sin(theta) (W^2 - Vh^2) / (Vh cos(crab))^3 < 0 on (0, pi) for W < Vh). So its
    /// maximum over the courses is there when they include it, else at an end.
    static double max_turn_rate_between(double air_rate, double v, double vz, double chi_a, double chi_b,
                                        const Vec3& w) noexcept
    {
        double m = std::max(turn_rate(air_rate, v, vz, chi_a, w), turn_rate(air_rate, v, vz, chi_b, w));
        if (w.x() == 0.0 && w.y() == 0.0) return m;
        const double sweep = angle_diff(chi_b, chi_a);
        const double into = angle_diff(std::atan2(-w.y(), -w.x()), chi_a);
        if (sweep * into > 0.0 && std::abs(into) < std::abs(sweep))
            m = std::max(m, turn_rate(air_rate, v, vz, chi_a + into, w));
        return m;
    }
    /// The ground flight-path angle of a climb (or descent) at air angle `gamma_air` > 0, of the
    /// chord of an air-mass arc whose horizontal air velocity averages `arc` times V cos(gamma)
    /// (1 on a straight leg; sinc(dpsi / 2) over a turn of dpsi, ChordArc::shortening).
    static double path_angle(double gamma_air, double v, double chi, const Vec3& w, double arc = 1.0) noexcept
    {
        const double vh = v * std::cos(gamma_air) * arc;
        const double w_n = -w.x() * std::sin(chi) + w.y() * std::cos(chi);
        const double w_t = w.x() * std::cos(chi) + w.y() * std::sin(chi);
        const double vg = w_t + std::sqrt(std::max(vh * vh - w_n * w_n, 0.0));
        return std::atan2(v * std::sin(gamma_air), std::max(vg, 0.0));
    }
    /// The air-mass heading on ground course chi at horizontal airspeed vh in the horizontal wind
    /// w: the crab, vh sin(psi - chi) = -w_n, on the branch flying forward (the model's, psi0).
    static double air_heading(double chi, double vh, const Vec3& w) noexcept
    {
        const double w_n = -w.x() * std::sin(chi) + w.y() * std::cos(chi);
        return chi - std::asin(std::clamp(w_n / vh, -1.0, 1.0));
    }
};

/// The air-mass arc a chord from `a` to `b` of vertical speed vz flies at airspeed v, read from
/// its ends' courses: their air headings (air_heading at the chord's horizontal airspeed
/// sqrt(v^2 - vz^2): at a node the outgoing step's, not the node's reported gamma, which is the
/// incoming step's), the turn between them and their mean, along which the air chord runs.
/// Exact for a constant-speed model (v its airspeed); the verifier takes v as the top of the
/// speed range, so for a slower aircraft the crab, and with it the turn, is approximate.
struct ChordArc {
    double mean_heading = 0.0; ///< rad, the air chord's direction
    double turn = 0.0;         ///< rad, the air-mass heading change over the chord (signed)
    double vh = 0.0;           ///< m/s, the horizontal airspeed

    static ChordArc of(const Waypoint& a, const Waypoint& b, double vz, double v, const WindField& wind) noexcept
    {
        ChordArc c;
        c.vh = std::sqrt(std::max(v * v - vz * vz, 0.0));
        if (!(c.vh > 0.0)) return c;
        const double psi_a = DriftedLimits::air_heading(a.chi, c.vh, wind.at(a.position));
        const double psi_b = DriftedLimits::air_heading(b.chi, c.vh, wind.at(b.position));
        c.turn = angle_diff(psi_b, psi_a);
        c.mean_heading = wrap_pi(psi_a + 0.5 * c.turn);
        return c;
    }
    /// sinc(turn / 2), the air chord's length over the arc's, with |turn| held to max_turn (the
    /// turn rate limit over the chord's dt), so a misreported course loosens the climb check no
    /// more than a full-rate turn.
    double shortening(double max_turn) const noexcept
    {
        const double half = 0.5 * std::min(std::abs(turn), max_turn);
        return half > 0.0 ? std::sin(half) / half : 1.0;
    }
    /// The ground course of the chord: its air velocity vh sinc(turn / 2) along the mean heading
    /// plus the wind (in still air the mean of the ends' courses).
    double ground_course(const Vec3& w) const noexcept
    {
        const double a = vh * shortening(std::numeric_limits<double>::infinity());
        return std::atan2(a * std::sin(mean_heading) + w.y(), a * std::cos(mean_heading) + w.x());
    }
};

/// In wind: each chord's ground turn rate and flight-path angle over the limits on its course.
inline void measure_drifted(const std::vector<Waypoint>& d, const FeasibilityLimits& lim, FeasibilityReport& r)
{
    const double v = lim.speed_high();
    double prev_course = 0.0, prev_vz = 0.0;
    Vec3 prev_w = Vec3::Zero();
    bool have_prev = false;
    for (std::size_t i = 1; i < d.size(); ++i) {
        const Vec3 a = d[i - 1].position, delta = d[i].position - a;
        const double dt = d[i].t_s - d[i - 1].t_s;
        const double horiz = std::hypot(delta.x(), delta.y());
        if (!(horiz > 1e-9)) {
            have_prev = false;
            continue;
        }
        const double course = std::atan2(delta.y(), delta.x());
        const Vec3 w = lim.wind.at(a + 0.5 * delta);
        const double slope = std::atan2(delta.z(), horiz);
        const double vz = delta.z() / dt;
        // The chord of an arc is shorter than the arc: over an air-mass turn dpsi at constant
        // gamma its ground velocity is V cos(gamma) sinc(dpsi / 2) along the mean heading plus
        // the wind, so tan(slope) = V sin(gamma) / Vg(course; V cos(gamma) sinc(dpsi / 2)), Vg the
        // wind triangle's ground speed at that horizontal airspeed. Against the steepest angle at
        // V cos(gamma_max), the limit's, a model chord at gamma_max measured
        // Vg(V cos(gamma_max)) / Vg(V cos(gamma_max) sinc) ~ 1 + Vh (dpsi)^2 / (24 Vg cos(crab)):
        // upwind 1 + Vh (omega dt)^2 / (24 (Vh - W)), 1.00076 at V 20, W 17.5 m/s, 0.25 s chords,
        // unbounded as W nears Vh. The limit is taken at the chord's own arc: exact (1 to
        // rounding) for a chord of the model at any wind it allows.
        const ChordArc chord = ChordArc::of(d[i - 1], d[i], vz, v, lim.wind);
        // The reported courses against the chord's: the mean of the ends' is the chord's course
        // on a circle only; near the cusp of a trochoid (W 19 m/s upwind) it was 0.07 rad off.
        r.max_heading_mismatch_rad =
            std::max(r.max_heading_mismatch_rad, std::abs(angle_diff(course, chord.ground_course(w))));
        if (slope != 0.0) {
            const double arc = chord.shortening(lim.max_turn_rate_radps * dt);
            if (slope > 0.0)
                r.max_climb_ratio = std::max(r.max_climb_ratio,
                                             slope / DriftedLimits::path_angle(lim.max_climb_rad, v, course, w, arc));
            else
                r.max_descent_ratio =
                    std::max(r.max_descent_ratio, -slope / DriftedLimits::path_angle(lim.descent(), v, course, w, arc));
        }
        if (have_prev) {
            const double dt_prev = d[i - 1].t_s - d[i - 2].t_s;
            const double rate = std::abs(angle_diff(course, prev_course)) / (0.5 * (dt + dt_prev));
            // The rate between two chords is measured across both, over the courses between
            // theirs: the larger of their limits over those courses. (At the chord courses only,
            // a full-rate turn through the course into the wind, where the limit peaks, measured
            // up to 1.0013 times its limit: V 20, W 12 m/s, 0.25 s samples.)
            const double limit = std::max(
                DriftedLimits::max_turn_rate_between(lim.max_turn_rate_radps, v, vz, prev_course, course, w),
                DriftedLimits::max_turn_rate_between(lim.max_turn_rate_radps, v, prev_vz, prev_course, course, prev_w));
            r.max_turn_rate_ratio = std::max(r.max_turn_rate_ratio, limit > 0.0  ? rate / limit
                                                                    : rate > 0.0 ? 1e300
                                                                                 : 0.0);
        }
        prev_course = course;
        prev_vz = vz;
        prev_w = w;
        have_prev = true;
    }
}

/// The report's violations against the limits (with the tolerances), one sentence each.
inline void list_violations(const FeasibilityLimits& lim, const FeasibilityTolerances& tol, FeasibilityReport& r)
{
    auto violate = [&](bool bad, auto&&... parts) {
        if (bad) r.violations.push_back(mms::detail::concat(parts...));
    };
    const double rel = 1.0 + tol.relative;
    if (lim.wind.calm()) {
        violate(r.max_turn_rate_radps > lim.max_turn_rate_radps * rel, "turn rate ", r.max_turn_rate_radps,
                " rad/s exceeds V/R = ", lim.max_turn_rate_radps, " rad/s");
        violate(r.max_gamma_rad > lim.max_climb_rad * rel, "climb angle ", r.max_gamma_rad,
                " rad exceeds gamma_max = ", lim.max_climb_rad, " rad");
        violate(-r.min_gamma_rad > lim.descent() * rel, "descent angle ", -r.min_gamma_rad,
                " rad exceeds the descent limit ", lim.descent(), " rad");
    } else {
        violate(r.max_turn_rate_ratio > rel, "ground turn rate is ", r.max_turn_rate_ratio,
                " times what a turn at V/R = ", lim.max_turn_rate_radps, " rad/s gives over the ground in the wind");
        violate(r.max_climb_ratio > rel, "climb angle is ", r.max_climb_ratio,
                " times the steepest that gamma_max = ", lim.max_climb_rad, " rad gives over the ground in the wind");
        violate(r.max_descent_ratio > rel, "descent angle is ", r.max_descent_ratio,
                " times the steepest that the descent limit ", lim.descent(), " rad gives over the ground in the wind");
    }
    violate(r.max_speed_error_mps > lim.speed_high() * tol.relative, "speed deviates by ", r.max_speed_error_mps,
            " m/s from the range [", lim.speed_low(), ", ", lim.speed_high(), "] m/s or from the path's own geometry");
    violate(!r.inside_map, "the path leaves the map");
    violate(r.min_clearance_m < lim.min_clearance_m - tol.clearance_m, "terrain clearance ", r.min_clearance_m,
            " m is below h_min = ", lim.min_clearance_m, " m");
    violate(lim.ceiling_m.has_value() && r.max_altitude_m > lim.ceiling_m.value_or(0.0), "altitude ", r.max_altitude_m,
            " m exceeds the ceiling");
    violate(r.max_heading_mismatch_rad > tol.heading_rad, "reported course differs from the path's by ",
            r.max_heading_mismatch_rad, " rad");
    violate(r.start_error_m > tol.start_m, "path starts ", r.start_error_m, " m from the start");
    violate(!r.goal_reached, "path ends outside the goal region (", r.goal_horizontal_error_m, " m horizontally, ",
            r.goal_altitude_error_m, " m vertically from the target)");
}

} // namespace detail

template <class Surface>
FeasibilityReport detail::verify_path_on(const Path& path, const Surface& grid, const FeasibilityLimits& lim,
                                         const Vec3& start, const GoalRegion& goal, const FeasibilityTolerances& tol)
{
    check_feasibility_limits(lim);
    MMS_CHECK(!path.empty(), "feasibility: the path is empty");
    FeasibilityReport r;
    r.max_turn_rate_limit = lim.max_turn_rate_radps;
    r.max_gamma_limit = lim.max_climb_rad;
    r.max_descent_limit = lim.descent();
    r.min_clearance_limit = lim.min_clearance_m;
    const auto& d = path.dense();
    measure_samples(d, grid, lim, r);
    measure_segments(d, grid, lim, r);
    if (!lim.wind.calm()) measure_drifted(d, lim, r);
    r.max_abs_gamma_rad = std::max(r.max_gamma_rad, -r.min_gamma_rad);
    if (d.size() == 1 && grid.contains(d[0].position.x(), d[0].position.y()))
        r.min_clearance_m = clearance_at(grid, d[0].position);
    r.start_error_m = (d.front().position - start).norm();
    r.goal_horizontal_error_m = goal.horizontal_distance(d.back().position);
    r.goal_altitude_error_m = std::abs(d.back().position.z() - goal.position.z());
    r.goal_reached = goal.contains(d.back().position, d.back().chi);
    list_violations(lim, tol, r);
    r.feasible = r.violations.empty();
    return r;
}

} // namespace mms::planning
