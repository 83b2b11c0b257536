// mms/planning/waypoint_thinning.hpp — thins a planned path's dense samples (thousands, one per
// 0.25 s) to the few waypoints a ground station wants (tens): the points where course or climb
// changes, with a guaranteed bound on the deviation from the dense path (export of section 2's path).
//
// Bound (what the tests check): every dense sample lies within `tolerance_m` (3-D Euclidean) of
// the thinned polyline; more precisely, of the thinned segment whose time span contains it.
// Method: Douglas-Peucker in 3-D. A span between two kept samples is accepted when no sample
// inside it is farther than the tolerance from the span's chord, else it is split at the farthest
// sample. On an arc the farthest sample is the middle of the turn, and on a climb change the knee,
// so the kept points are exactly where course or climb changes; a straight segment keeps only its
// ends. Between dense samples the dense path itself is within V*omega*dt^2/8 of the flown arc
// (path.hpp), so the thinned polyline is within tolerance_m + that of the planner's arcs.
// Cost: O(n log n) typical, O(n^2) worst (n dense samples), iterative (no recursion depth).
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <utility>
#include <vector>

#include "mms/core/error.hpp"
#include "mms/core/frames.hpp"
#include "mms/planning/path.hpp"

namespace mms::planning {

/// Distance from p to the segment [a, b] (a point when a == b).
inline double distance_to_segment(const Vec3& p, const Vec3& a, const Vec3& b) noexcept
{
    const Vec3 ab = b - a;
    const double len2 = ab.squaredNorm();
    const double s = len2 > 0.0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
    return (p - (a + s * ab)).norm();
}

/// The result of thin_waypoints: the kept samples (first and last always), their indices in the
/// dense sequence, and the largest distance of any dense sample to its thinned segment.
struct ThinnedWaypoints {
    std::vector<Waypoint> waypoints;
    std::vector<std::size_t> indices;
    double max_deviation_m = 0.0;
};

/// Keeps the fewest-ish samples of `dense` such that every sample is within `tolerance_m` of the
/// thinned polyline (see the header comment). Throws mms::Error for a tolerance that is not
/// positive and finite. An empty input gives an empty result; one sample gives itself.
inline ThinnedWaypoints thin_waypoints(const std::vector<Waypoint>& dense, double tolerance_m)
{
    require_positive(tolerance_m, "waypoint thinning tolerance_m");
    ThinnedWaypoints out;
    const std::size_t n = dense.size();
    if (n == 0) return out;
    std::vector<char> keep(n, 0);
    keep.front() = keep.back() = 1;
    // Spans still to check, as (first, last) index pairs.
    std::vector<std::pair<std::size_t, std::size_t>> todo;
    if (n > 2) todo.emplace_back(0, n - 1);
    while (!todo.empty()) {
        const auto [i, j] = todo.back();
        todo.pop_back();
        double worst = -1.0;
        std::size_t at = i;
        for (std::size_t k = i + 1; k < j; ++k) {
            const double d = distance_to_segment(dense[k].position, dense[i].position, dense[j].position);
            if (d > worst) {
                worst = d;
                at = k;
            }
        }
        if (worst > tolerance_m) {
            keep[at] = 1;
            if (at - i > 1) todo.emplace_back(i, at);
            if (j - at > 1) todo.emplace_back(at, j);
        } else {
            out.max_deviation_m = std::max(out.max_deviation_m, std::max(worst, 0.0));
        }
    }
    for (std::size_t k = 0; k < n; ++k)
        if (keep[k]) {
            out.indices.push_back(k);
            out.waypoints.push_back(dense[k]);
        }
    return out;
}

/// The path's dense samples thinned to `tolerance_m` (see thin_waypoints).
inline ThinnedWaypoints thin_path(const Path& path, double tolerance_m)
{
    return thin_waypoints(path.dense(), tolerance_m);
}

} // namespace mms::planning
