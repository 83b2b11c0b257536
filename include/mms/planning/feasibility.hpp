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
#include "mms/planning/path.hpp"
#include "mms/terrain/elevation_grid.hpp"
#include "mms/terrain/segment_query.hpp"

namespace mms::planning {

struct FeasibilityLimits {
    double speed_mps = 25.0;
    double max_turn_rate_radps = 25.0 / 150.0; ///< V/R
    double max_climb_rad = deg_to_rad(6.0);
    double min_clearance_m = 100.0;
    std::optional<double> ceiling_m;
};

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
    double max_speed_error_mps = 0.0; ///< |segment length / dt - V| (chord, so slightly short)
    double min_clearance_m = std::numeric_limits<double>::infinity(); ///< along every segment
    double min_clearance_limit = 0.0;
    double max_altitude_m = -std::numeric_limits<double>::infinity();
    double max_heading_mismatch_rad = 0.0; ///< chord heading vs the reported chi
    double start_error_m = 0.0;
    double goal_horizontal_error_m = 0.0;
    double goal_altitude_error_m = 0.0;
    bool inside_map = true;
    bool goal_reached = false;
    std::vector<std::string> violations; ///< one line per failed check
};

/// Checks `path` (its dense samples) against the limits. Never throws for an infeasible path:
/// the report says what fails. Throws mms::Error only for NaN limits or an empty path.
inline FeasibilityReport verify_path(const Path& path, const terrain::ElevationGrid& grid,
                                     const FeasibilityLimits& lim, const Vec3& start,
                                     const GoalRegion& goal, const FeasibilityTolerances& tol = {})
{
    require_positive(lim.speed_mps, "feasibility speed_mps");
    require_positive(lim.max_turn_rate_radps, "feasibility max_turn_rate_radps");
    require_positive(lim.max_climb_rad, "feasibility max_climb_rad");
    require_finite(lim.min_clearance_m, "feasibility min_clearance_m");
    MMS_CHECK(!path.empty(), "feasibility: the path is empty");
    FeasibilityReport r;
    r.max_turn_rate_limit = lim.max_turn_rate_radps;
    r.max_gamma_limit = lim.max_climb_rad;
    r.min_clearance_limit = lim.min_clearance_m;
    const auto& d = path.dense();

    for (const Waypoint& w : d) {
        r.max_abs_gamma_rad = std::max(r.max_abs_gamma_rad, std::abs(w.gamma));
        r.max_altitude_m = std::max(r.max_altitude_m, w.position.z());
        r.max_speed_error_mps = std::max(r.max_speed_error_mps, std::abs(w.speed - lim.speed_mps));
        if (!grid.contains(w.position.x(), w.position.y())) r.inside_map = false;
    }
    double prev_course = 0.0;
    for (std::size_t i = 1; i < d.size(); ++i) {
        const Vec3 a = d[i - 1].position, b = d[i].position;
        const double dt = d[i].t_s - d[i - 1].t_s;
        const Vec3 delta = b - a;
        const double horiz = std::hypot(delta.x(), delta.y());
        r.max_speed_error_mps = std::max(r.max_speed_error_mps, std::abs(delta.norm() / dt - lim.speed_mps));
        r.max_abs_gamma_rad = std::max(r.max_abs_gamma_rad, std::abs(std::atan2(delta.z(), horiz)));
        const double course = std::atan2(delta.y(), delta.x());
        if (horiz > 1e-9) {
            // The chord of an arc runs along the mean of its end courses.
            const double mean_chi = wrap_pi(d[i - 1].chi + 0.5 * angle_diff(d[i].chi, d[i - 1].chi));
            r.max_heading_mismatch_rad =
                std::max(r.max_heading_mismatch_rad, std::abs(angle_diff(course, mean_chi)));
            if (i >= 2) {
                const double dt_prev = d[i - 1].t_s - d[i - 2].t_s;
                const double rate = std::abs(angle_diff(course, prev_course)) / (0.5 * (dt + dt_prev));
                r.max_turn_rate_radps = std::max(r.max_turn_rate_radps, rate);
            }
            prev_course = course;
        }
        if (grid.contains(a.x(), a.y()) && grid.contains(b.x(), b.y()))
            r.min_clearance_m = std::min(r.min_clearance_m, terrain::min_clearance_along(grid, a, b));
    }
    if (d.size() == 1 && grid.contains(d[0].position.x(), d[0].position.y()))
        r.min_clearance_m = grid.clearance(d[0].position);
    r.start_error_m = (d.front().position - start).norm();
    r.goal_horizontal_error_m = goal.horizontal_distance(d.back().position);
    r.goal_altitude_error_m = std::abs(d.back().position.z() - goal.position.z());
    r.goal_reached = goal.contains(d.back().position, d.back().chi);

    auto violate = [&](bool bad, auto&&... parts) {
        if (bad) r.violations.push_back(mms::detail::concat(parts...));
    };
    const double rel = 1.0 + tol.relative;
    violate(r.max_turn_rate_radps > lim.max_turn_rate_radps * rel, "turn rate ",
            r.max_turn_rate_radps, " rad/s exceeds V/R = ", lim.max_turn_rate_radps, " rad/s");
    violate(r.max_abs_gamma_rad > lim.max_climb_rad * rel, "climb angle ", r.max_abs_gamma_rad,
            " rad exceeds gamma_max = ", lim.max_climb_rad, " rad");
    violate(r.max_speed_error_mps > lim.speed_mps * tol.relative, "speed deviates by ",
            r.max_speed_error_mps, " m/s from V = ", lim.speed_mps, " m/s");
    violate(!r.inside_map, "the path leaves the map");
    violate(r.min_clearance_m < lim.min_clearance_m - tol.clearance_m, "terrain clearance ",
            r.min_clearance_m, " m is below h_min = ", lim.min_clearance_m, " m");
    violate(lim.ceiling_m.has_value() && r.max_altitude_m > lim.ceiling_m.value_or(0.0),
            "altitude ", r.max_altitude_m, " m exceeds the ceiling");
    violate(r.max_heading_mismatch_rad > tol.heading_rad, "reported course differs from the path's by ",
            r.max_heading_mismatch_rad, " rad");
    violate(r.start_error_m > tol.start_m, "path starts ", r.start_error_m, " m from the start");
    violate(!r.goal_reached, "path ends outside the goal region (", r.goal_horizontal_error_m,
            " m horizontally, ", r.goal_altitude_error_m, " m vertically from the target)");
    r.feasible = r.violations.empty();
    return r;
}

} // namespace mms::planning
