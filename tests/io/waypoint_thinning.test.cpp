// Waypoint thinning for export (planning/waypoint_thinning.hpp): the stated bound (every dense
// sample within the tolerance of the thinned polyline) on random and planned paths, independent
// brute-force distance; the thinned points are a subset with the ends kept; straight -> 2 points.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "mms/core/random.hpp"
#include "mms/planning.hpp"
#include "mms/planning/waypoint_thinning.hpp"
#include "mms/terrain/synthetic_valley.hpp"

using namespace mms;
using namespace mms::planning;

namespace {

/// Largest distance of any dense sample to the whole thinned polyline (brute force, any segment).
double max_distance_to_polyline(const std::vector<Waypoint>& dense, const std::vector<Waypoint>& thin)
{
    double worst = 0.0;
    for (const auto& d : dense) {
        double best = std::numeric_limits<double>::infinity();
        if (thin.size() == 1) best = (d.position - thin[0].position).norm();
        for (std::size_t i = 1; i < thin.size(); ++i)
            best = std::min(best, distance_to_segment(d.position, thin[i - 1].position, thin[i].position));
        worst = std::max(worst, best);
    }
    return worst;
}

/// A flyable path from the paper's kinematic model (eq. 1) under random held commands, sampled
/// every 0.25 s as KA* densifies.
std::vector<Waypoint> random_flight(std::uint64_t seed, int steps)
{
    KinematicModelSettings ms;
    const KinematicModel m(ms);
    Rng rng(seed);
    KinematicModel::State s;
    std::vector<Waypoint> out{{0.0, s.position, s.chi, s.gamma, ms.speed_mps}};
    const auto cmds = m.commands();
    for (int k = 0; k < steps; ++k) {
        const auto c = cmds[static_cast<std::size_t>(rng.uniform() * static_cast<double>(cmds.size())) % cmds.size()];
        const double t0 = out.back().t_s;
        for (int j = 1; j <= 16; ++j) {
            const auto n = m.propagate(s, c, 0.25 * j);
            out.push_back({t0 + 0.25 * j, n.position, n.chi, n.gamma, ms.speed_mps});
        }
        s = m.step(s, c);
    }
    return out;
}

} // namespace

TEST_CASE("thinning: every dense sample of random flights stays within the tolerance", "[io][thinning]")
{
    for (const double tol : {0.5, 2.0, 10.0, 50.0}) {
        for (std::uint64_t seed = 1; seed <= 8; ++seed) {
            const auto dense = random_flight(seed, 40);
            const auto t = thin_waypoints(dense, tol);
            INFO("tol " << tol << " seed " << seed);
            REQUIRE(t.waypoints.size() >= 2);
            CHECK(t.waypoints.size() < dense.size());
            CHECK(t.indices.front() == 0);
            CHECK(t.indices.back() == dense.size() - 1);
            CHECK(std::is_sorted(t.indices.begin(), t.indices.end()));
            for (std::size_t i = 0; i < t.indices.size(); ++i)
                CHECK(t.waypoints[i].position == dense[t.indices[i]].position);
            const double brute = max_distance_to_polyline(dense, t.waypoints);
            CHECK(brute <= tol + 1e-9);
            CHECK(t.max_deviation_m <= tol + 1e-9);
            CHECK(brute <= t.max_deviation_m + 1e-9); // the reported figure is an upper bound
        }
    }
}

TEST_CASE("thinning: a larger tolerance keeps no more points, and the tolerance binds", "[io][thinning]")
{
    const auto dense = random_flight(42, 60);
    std::size_t prev = dense.size();
    for (const double tol : {0.1, 1.0, 5.0, 25.0, 100.0}) {
        const auto t = thin_waypoints(dense, tol);
        CHECK(t.waypoints.size() <= prev);
        prev = t.waypoints.size();
    }
    // Monotone because a span's split point does not depend on the tolerance (the larger
    // tolerance's splits are a subset). The tolerance binds: the two ends alone do not meet it.
    const auto t = thin_waypoints(dense, 1.0);
    CHECK(max_distance_to_polyline(dense, {dense.front(), dense.back()}) > 1.0);
    CHECK(t.waypoints.size() > 2);
}

TEST_CASE("thinning: a straight climb thins to its two ends, a single turn keeps its knee", "[io][thinning]")
{
    std::vector<Waypoint> line;
    for (int i = 0; i <= 400; ++i) line.push_back({0.25 * i, Vec3(3.0 * i, 4.0 * i, 500.0 + 0.5 * i), 0.9, 0.1, 25.0});
    const auto t = thin_waypoints(line, 0.01);
    REQUIRE(t.waypoints.size() == 2);
    CHECK(t.max_deviation_m < 1e-6);

    // An L: east 1 km, then north 1 km, climbing in the second leg: 3 points.
    std::vector<Waypoint> knee;
    for (int i = 0; i <= 100; ++i) knee.push_back({1.0 * i, Vec3(0.0, 10.0 * i, 100.0), 0.0, 0.0, 10.0});
    for (int i = 1; i <= 100; ++i) knee.push_back({100.0 + i, Vec3(10.0 * i, 1000.0, 100.0 + 2.0 * i), 0.0, 0.0, 10.0});
    const auto k = thin_waypoints(knee, 1.0);
    REQUIRE(k.waypoints.size() == 3);
    CHECK(k.indices[1] == 100);
}

TEST_CASE("thinning: the planned way out of the valley thins to tens of waypoints within 5 m", "[io][thinning]")
{
    auto v = terrain::make_synthetic_valley();
    TerrainValiditySettings vs;
    vs.min_clearance_m = 100.0;
    SearchSettings ss;
    ss.max_expansions = 400000;
    AStarCostSettings cs;
    cs.heuristic_weight = 1.3;
    const KinematicModel model;
    KinematicAStar p(model, AStarCost(cs), TerrainValidity(v.grid, vs), ss);
    const Vec3 d = v.centreline[1] - v.centreline[0];
    GoalRegion goal;
    goal.position = v.exit;
    goal.tolerance_m = 300.0;
    goal.altitude_tolerance_m = 150.0;
    const auto r = p.plan({v.start, std::atan2(d.y(), d.x()), 0.0}, goal);
    REQUIRE(r.status == PlanStatus::found);
    const auto& dense = r.path.dense();
    const auto t = thin_path(r.path, 5.0);
    INFO("dense " << dense.size() << " thinned " << t.waypoints.size());
    CHECK(dense.size() > 500);
    CHECK(t.waypoints.size() >= 5);
    CHECK(t.waypoints.size() <= 100);
    CHECK(max_distance_to_polyline(dense, t.waypoints) <= 5.0 + 1e-9);
    // Cutting corners by at most 5 m costs a few metres of the 100 m clearance (5 m times the slope).
    double min_clear = std::numeric_limits<double>::infinity();
    for (std::size_t i = 1; i < t.waypoints.size(); ++i)
        min_clear = std::min(
            min_clear, terrain::min_clearance_along(v.grid, t.waypoints[i - 1].position, t.waypoints[i].position));
    CHECK(min_clear >= 80.0);
}

TEST_CASE("thinning: bad tolerance and degenerate inputs", "[io][thinning]")
{
    const std::vector<Waypoint> one{{0.0, Vec3(1, 2, 3), 0, 0, 25}};
    CHECK_THROWS_AS(thin_waypoints(one, 0.0), Error);
    CHECK_THROWS_AS(thin_waypoints(one, -1.0), Error);
    CHECK_THROWS_AS(thin_waypoints(one, std::nan("")), Error);
    CHECK(thin_waypoints({}, 1.0).waypoints.empty());
    CHECK(thin_waypoints(one, 1.0).waypoints.size() == 1);
}
