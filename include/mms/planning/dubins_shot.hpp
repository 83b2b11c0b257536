// mms/planning/dubins_shot.hpp — the analytic expansion of KA* (Hybrid A*'s Reeds-Shepp shot,
// here a Dubins-airplane shot): from a search state, the planar Dubins path (dubins.hpp) to the
// goal's centre at radius R, flown at one constant climb angle into the goal's altitude band;
// when that angle would exceed the climb or descent limit, full circles at the end lengthen the
// path (the Dubins-airplane "high altitude" case) up to a bound. The shot is accepted when every
// chord of it passes the validity's chord test (TerrainValidity::chord_valid: the one the arcs
// of the search use), with the chord-to-arc bound c^2 / (8 R).
//
// Flyable under paper eq. 1: the turns have horizontal radius R, i.e. a turn rate V cos(gamma)/R
// <= V/R (|u| <= 1), and gamma stays within [gamma_min, gamma_max].
#pragma once

#include <algorithm>
#include <cmath>
#include <optional>
#include <vector>

#include "mms/core/angles.hpp"
#include "mms/core/frames.hpp"
#include "mms/planning/dubins.hpp"
#include "mms/planning/goal_region.hpp"

namespace mms::planning {

struct DubinsShotSettings {
    std::size_t every = 0;      ///< try a shot every `every` expansions (0: never, the default)
    double range_m = 6000.0;    ///< only from states this close (horizontally) to the goal
    double chord_m = 25.0;      ///< the clearance test's chord length along the shot
    int max_loops = 8;          ///< full circles allowed to lose or gain height
    /// The shot ends this fraction of the goal's tolerances inside its edges (our choice: a
    /// margin for sampling round-off; the lattice search stops at the edge, so a shot aimed
    /// deeper is up to that much longer: halfway in cost ~100 m against OMPL's BIT* on the tile).
    double goal_inset = 0.1;
};

/// A shot: the planar path, the constant climb angle, the loops appended at the end.
struct DubinsShot {
    DubinsPath planar;
    double z0 = 0.0;       ///< altitude at the start
    double gamma = 0.0;    ///< climb angle, rad
    int loops = 0;         ///< full right-hand circles at the end (radius R)
    double horizontal_length() const noexcept { return planar.length() + loops * two_pi * planar.radius_m; }
    double length() const noexcept { return horizontal_length() / std::cos(gamma); }
    /// Position and course at horizontal arc length s in [0, horizontal_length()].
    Vec3 position_at(double s, double* chi = nullptr) const noexcept
    {
        const double lp = planar.length();
        Vec3 q = planar.pose_at(std::min(s, lp));
        if (s > lp) { // on the loops: a right turn from the end pose
            const double a = (s - lp) / planar.radius_m;
            const double chord = 2.0 * planar.radius_m * std::sin(0.5 * a), mid = q.z() + 0.5 * a;
            q = Vec3(q.x() + chord * std::cos(mid), q.y() + chord * std::sin(mid), wrap_pi(q.z() + a));
        }
        if (chi != nullptr) *chi = q.z();
        return {q.x(), q.y(), z0 + std::tan(gamma) * std::clamp(s, 0.0, horizontal_length())};
    }
};

/// The shot from (p, chi) into `goal` with turn radius r and climb limits (rad, gamma_up > 0,
/// gamma_down > 0 the steepest descent), or nothing when the geometry or the climb cannot be
/// met. Needs no terrain: the caller checks it (dubins_shot_clear).
inline std::optional<DubinsShot> dubins_shot(const Vec3& p, double chi, const GoalRegion& goal, double r,
                                             double gamma_up, double gamma_down, const DubinsShotSettings& s)
{
    const Vec3& g = goal.position;
    // End point: with a required course, the region's centre; else the point just inside the
    // region's edge towards p (goal_inset), reached on the bearing to it.
    double ex = g.x(), ey = g.y();
    const double dist = goal.horizontal_distance(p);
    const double keep = 1.0 - std::clamp(s.goal_inset, 0.0, 1.0);
    if (!goal.heading && dist > 0.0) {
        const double in = std::min(dist, keep * goal.tolerance_m) / dist;
        ex += (p.x() - g.x()) * in;
        ey += (p.y() - g.y()) * in;
    }
    const double end_chi = goal.heading ? *goal.heading : std::atan2(ey - p.y(), ex - p.x());
    DubinsShot shot;
    shot.planar = dubins_shortest(p.x(), p.y(), chi, ex, ey, end_chi, r);
    shot.z0 = p.z();
    // Into the altitude band less its inset, the least change of height.
    const double half = keep * goal.altitude_tolerance_m;
    const double z1 = std::clamp(p.z(), g.z() - half, g.z() + half);
    const double dz = z1 - p.z(), up = std::tan(gamma_up), down = std::tan(gamma_down);
    const double need = dz >= 0.0 ? dz / up : -dz / down; // horizontal length the climb needs
    const double lp = shot.planar.length();
    if (need > lp) {
        shot.loops = static_cast<int>(std::ceil((need - lp) / (two_pi * r)));
        if (shot.loops > s.max_loops) return std::nullopt;
    }
    const double lh = shot.horizontal_length();
    if (lh <= 0.0) return std::nullopt;
    shot.gamma = std::atan(dz / lh);
    return shot;
}

/// True when the shot's chords (at most s.chord_m, widened by the arc bound) pass `chord_valid`.
template <class ChordValid>
bool dubins_shot_clear(const DubinsShot& shot, const DubinsShotSettings& s, ChordValid&& chord_valid)
{
    const double lh = shot.horizontal_length();
    const int n = std::max(1, static_cast<int>(std::ceil(lh / s.chord_m)));
    const double c = lh / n;
    const double dev = c * c / (8.0 * shot.planar.radius_m);
    Vec3 prev = shot.position_at(0.0);
    for (int k = 1; k <= n; ++k) {
        const Vec3 q = shot.position_at(k * c);
        if (!chord_valid(prev, q, dev)) return false;
        prev = q;
    }
    return true;
}

} // namespace mms::planning
