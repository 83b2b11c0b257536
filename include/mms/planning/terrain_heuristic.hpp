// mms/planning/terrain_heuristic.hpp — a cost-to-go table for the A*-cost KA* that knows the
// terrain and the climb limit (paper section 2: KA* on a DEM): a backward Dijkstra from the goal
// region on a coarse (north, east, altitude) grid, built once per goal and reused (re-planning).
//
// Coarse nodes are cell x altitude-slab boxes; a node is free when some point of it may be valid
// (its slab reaches above the cell's lowest terrain + h_min and below the ceiling), so a valid
// path only visits free nodes. The cost of a move between neighbouring nodes (26-connected) is a
// lower bound on the arc length between their centres: max(distance, |dz| / sin(gamma)), with
// gamma the climb or the descent limit. A state's bound is (D - slack) / metric_factor: slack
// covers the state and the goal lying anywhere in their boxes, metric_factor the grid metric's
// excess over the continuous one (a 26-connected chain is up to ~13% longer than a straight
// line). This makes the table a lower bound up to that grid-metric argument, which is our
// reasoning, not a proof; AStarCost takes the max with its exact straight-line bound.
// The Dijkstra stops once it passes `stop_factor` x the start's distance: every node not reached
// is at least that far, so it keeps that value as its (still valid) bound.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <limits>
#include <queue>
#include <utility>
#include <vector>

#include "mms/core/error.hpp"
#include "mms/core/frames.hpp"
#include "mms/planning/goal_region.hpp"
#include "mms/terrain/elevation_grid.hpp"

namespace mms::planning {

struct TerrainHeuristicSettings {
    double cell_m = 600.0;        ///< horizontal size of a coarse cell
    double level_m = 60.0;        ///< height of an altitude slab
    double metric_factor = 1.15;  ///< excess of the 26-connected metric (our bound, see the header)
    double stop_factor = 2.5;     ///< Dijkstra stops past this x the start's distance
};

class TerrainHeuristic {
public:
    /// Builds the table for `goal` on `grid` (the planner's grid) with clearance h_min, a
    /// ceiling and the climb / descent limits (rad, positive). `start` bounds the work.
    void build(const terrain::ElevationGrid& grid, double h_min, double ceiling,
               double climb_rad, double descent_rad, const GoalRegion& goal, const Vec3& start,
               const TerrainHeuristicSettings& s = {})
    {
        require_positive(s.cell_m, "terrain heuristic cell_m");
        require_positive(s.level_m, "terrain heuristic level_m");
        MMS_CHECK(s.metric_factor >= 1.0, "terrain heuristic metric_factor must be >= 1");
        MMS_CHECK(s.stop_factor >= 1.0, "terrain heuristic stop_factor must be >= 1");
        s_ = s;
        goal_ = goal;
        n0_ = grid.north_min();
        e0_ = grid.east_min();
        ni_ = std::max(1, static_cast<int>(std::ceil((grid.north_max() - n0_) / s.cell_m)));
        nj_ = std::max(1, static_cast<int>(std::ceil((grid.east_max() - e0_) / s.cell_m)));
        z0_ = grid.min_elevation() + h_min - s.level_m;
        const double top = std::min(ceiling, std::max({grid.max_elevation() + h_min, start.z(),
                                                       goal.position.z() + goal.altitude_tolerance_m}));
        nk_ = std::max(1, static_cast<int>(std::ceil((top - z0_) / s.level_m)) + 1);
        const std::size_t n = static_cast<std::size_t>(ni_) * nj_ * nk_;
        MMS_CHECK(n <= (std::size_t{1} << 26), "terrain heuristic: ", ni_, "x", nj_, "x", nk_,
                  " nodes is too many; use a larger cell_m or level_m");
        floor_.assign(static_cast<std::size_t>(ni_) * nj_, 0.0);
        for (int i = 0; i < ni_; ++i)
            for (int j = 0; j < nj_; ++j) floor_[i * nj_ + j] = cell_min(grid, i, j) + h_min;
        ceiling_ = ceiling;
        dist_.assign(n, inf);
        const double sin_up = std::sin(climb_rad), sin_down = std::sin(descent_rad);
        r_slack_ = 2.0 * std::sqrt(0.5 * s.cell_m * s.cell_m + 0.25 * s.level_m * s.level_m) +
                   s.level_m / std::min(sin_up, sin_down);
        dijkstra(sin_up, sin_down, start);
        built_ = true;
    }

    bool built() const noexcept { return built_; }
    /// True when the table was built for this goal region (the cache key).
    bool built_for(const GoalRegion& g) const noexcept
    {
        return built_ && g.position == goal_.position && g.tolerance_m == goal_.tolerance_m &&
               g.altitude_tolerance_m == goal_.altitude_tolerance_m;
    }

    /// Lower bound on the arc length from p into the goal region (+inf: no free coarse chain).
    double bound(const Vec3& p) const noexcept
    {
        const double d = dist_[index(p)];
        if (d == inf) return inf;
        return std::max(0.0, (d - r_slack_) / s_.metric_factor);
    }

private:
    static constexpr double inf = std::numeric_limits<double>::infinity();

    std::size_t index(const Vec3& p) const noexcept
    {
        const int i = std::clamp(static_cast<int>((p.x() - n0_) / s_.cell_m), 0, ni_ - 1);
        const int j = std::clamp(static_cast<int>((p.y() - e0_) / s_.cell_m), 0, nj_ - 1);
        const int k = std::clamp(static_cast<int>(std::floor((p.z() - z0_) / s_.level_m)), 0, nk_ - 1);
        return (static_cast<std::size_t>(k) * ni_ + i) * nj_ + j;
    }
    /// Lowest sample of the grid cells touching coarse cell (i, j): <= the bilinear surface there.
    double cell_min(const terrain::ElevationGrid& g, int i, int j) const
    {
        const auto& geo = g.geometry();
        const int r0 = std::max(0, static_cast<int>(std::floor(i * s_.cell_m / geo.spacing_north_m)));
        const int r1 = std::min(g.rows() - 1, static_cast<int>(std::ceil((i + 1) * s_.cell_m / geo.spacing_north_m)));
        const int c0 = std::max(0, static_cast<int>(std::floor(j * s_.cell_m / geo.spacing_east_m)));
        const int c1 = std::min(g.cols() - 1, static_cast<int>(std::ceil((j + 1) * s_.cell_m / geo.spacing_east_m)));
        double m = inf;
        for (int r = r0; r <= r1; ++r)
            for (int c = c0; c <= c1; ++c) m = std::min(m, g.at(r, c));
        return m;
    }
    bool free(int i, int j, int k) const noexcept
    {
        const double bottom = z0_ + k * s_.level_m, top = bottom + s_.level_m;
        return top >= floor_[i * nj_ + j] && bottom <= ceiling_;
    }
    bool in_goal(int i, int j, int k) const noexcept
    {
        const double n_lo = n0_ + i * s_.cell_m, e_lo = e0_ + j * s_.cell_m;
        const double dn = std::max({0.0, n_lo - goal_.position.x(), goal_.position.x() - n_lo - s_.cell_m});
        const double de = std::max({0.0, e_lo - goal_.position.y(), goal_.position.y() - e_lo - s_.cell_m});
        const double bottom = z0_ + k * s_.level_m, top = bottom + s_.level_m;
        return std::hypot(dn, de) <= goal_.tolerance_m &&
               top >= goal_.position.z() - goal_.altitude_tolerance_m &&
               bottom <= goal_.position.z() + goal_.altitude_tolerance_m;
    }

    void dijkstra(double sin_up, double sin_down, const Vec3& start)
    {
        using Item = std::pair<double, std::uint32_t>;
        std::priority_queue<Item, std::vector<Item>, std::greater<>> pq;
        for (int k = 0; k < nk_; ++k)
            for (int i = 0; i < ni_; ++i)
                for (int j = 0; j < nj_; ++j)
                    if (free(i, j, k) && in_goal(i, j, k)) {
                        const std::size_t id = (static_cast<std::size_t>(k) * ni_ + i) * nj_ + j;
                        dist_[id] = 0.0;
                        pq.push({0.0, static_cast<std::uint32_t>(id)});
                    }
        const std::size_t start_id = index(start);
        double stop = inf;
        std::vector<char> done(dist_.size(), 0);
        const double c = s_.cell_m, h = s_.level_m;
        while (!pq.empty()) {
            const auto [d, id] = pq.top();
            pq.pop();
            if (done[id]) continue;
            if (d > stop) {
                // Every node not settled is at least d away: keep d as its bound.
                for (std::size_t q = 0; q < dist_.size(); ++q)
                    if (!done[q] && free_id(q)) dist_[q] = d;
                return;
            }
            done[id] = 1;
            if (id == start_id) stop = s_.stop_factor * d + 4.0 * c;
            const int k = static_cast<int>(id / (static_cast<std::size_t>(ni_) * nj_));
            const int i = static_cast<int>((id / nj_) % ni_), j = static_cast<int>(id % nj_);
            for (int dk = -1; dk <= 1; ++dk)
                for (int di = -1; di <= 1; ++di)
                    for (int dj = -1; dj <= 1; ++dj) {
                        if (!dk && !di && !dj) continue;
                        const int a = i + di, b = j + dj, l = k + dk;
                        if (a < 0 || a >= ni_ || b < 0 || b >= nj_ || l < 0 || l >= nk_) continue;
                        if (!free(a, b, l)) continue;
                        // Backward: the move runs from (a, b, l) to (i, j, k); it climbs when dk < 0.
                        const double horiz = c * std::sqrt(double(di * di + dj * dj));
                        const double vert = h * std::abs(dk);
                        const double step = std::max(std::hypot(horiz, vert),
                                                     dk == 0 ? 0.0 : vert / (dk < 0 ? sin_up : sin_down));
                        const std::size_t nid = (static_cast<std::size_t>(l) * ni_ + a) * nj_ + b;
                        if (d + step < dist_[nid]) {
                            dist_[nid] = d + step;
                            pq.push({d + step, static_cast<std::uint32_t>(nid)});
                        }
                    }
        }
    }
    bool free_id(std::size_t id) const noexcept
    {
        const int k = static_cast<int>(id / (static_cast<std::size_t>(ni_) * nj_));
        return free(static_cast<int>((id / nj_) % ni_), static_cast<int>(id % nj_), k);
    }

    TerrainHeuristicSettings s_;
    GoalRegion goal_;
    double n0_ = 0.0, e0_ = 0.0, z0_ = 0.0, ceiling_ = 0.0, r_slack_ = 0.0;
    int ni_ = 1, nj_ = 1, nk_ = 1;
    std::vector<double> floor_, dist_;
    bool built_ = false;
};

} // namespace mms::planning
