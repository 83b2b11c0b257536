// Anytime KA* (greedy first, then A* at falling weights within a budget) and the terrain- and
// climb-aware cost-to-go table of AStarCost.
#include <catch2/catch.hpp>

#include <cmath>
#include <vector>

#include "planning_test_support.hpp"

using namespace mms;
using namespace mms::planning;
using namespace mms::planning::test;

namespace {

/// 4 km x 4 km at 50 m: flat ground at 0 with a 300 m ridge across the middle (east >= 1000 m).
terrain::ElevationGrid ridge_map()
{
    return make_grid(81, 81, 50.0,
                     [](double n, double e) { return (n >= 1900 && n <= 2100 && e >= 1000) ? 300.0 : 0.0; });
}

GoalRegion goal_150m(const Vec3& p)
{
    GoalRegion g;
    g.position = p;
    g.tolerance_m = 150.0;
    g.altitude_tolerance_m = 60.0;
    return g;
}

} // namespace

TEST_CASE("anytime KA*: greedy first, never longer than any stage, bounded by its budget", "[planning][anytime]")
{
    const auto grid = ridge_map();
    const KinematicModel model;
    const TerrainValidity valid(grid, vs(100.0, 1200.0));
    const KinematicModel::State s0{Vec3(500, 2500, 300), 0.0, 0.0};
    const GoalRegion goal = goal_150m(Vec3(3500, 2500, 300));
    AnytimeSettings as;
    as.total_expansions = 15000;
    const auto r = plan_anytime(model, valid, s0, goal, as);
    REQUIRE(r);
    REQUIRE(r.stages.size() >= 2);
    CHECK(r.stages.front().name == "greedy");
    CHECK(r.expansions <= r.stages.front().expansions + as.total_expansions);
    std::size_t sum = 0;
    for (const auto& st : r.stages) {
        sum += st.expansions;
        if (st.status == PlanStatus::found) CHECK(r.best.path.length() <= st.length_m + 1e-6); // the shortest kept
    }
    CHECK(sum == r.expansions);
    CHECK(r.astar_cost == Approx(astar_cost_of(model, AStarCost(as.cost), r.best, goal)));
    const auto rep = require_feasible(r.best.path, grid, limits_of(model, 100.0), s0.position, goal);
    CHECK(rep.min_clearance_m >= 100.0);

    SECTION("an improvement budget too small for any A* stage still returns the greedy path")
    {
        KinematicAStar greedy(model, GreedyPaperCost{}, valid);
        const auto g = greedy.plan(s0, goal);
        REQUIRE(g);
        AnytimeSettings tight = as;
        tight.total_expansions = 5;
        const auto t = plan_anytime(model, valid, s0, goal, tight);
        REQUIRE(t);
        CHECK(t.expansions <= g.stats.expansions + 5);
        CHECK(t.best.path.length() == Approx(g.path.length()));
    }
    SECTION("greedy last: the A* stages first, greedy only when none of them found a path")
    {
        AnytimeSettings last = as;
        last.greedy_first = false;
        const auto a = plan_anytime(model, valid, s0, goal, last);
        REQUIRE(a);
        for (const auto& st : a.stages) CHECK(st.name != "greedy");
        last.total_expansions = 5; // too few for any A* stage
        const auto g = plan_anytime(model, valid, s0, goal, last);
        REQUIRE(g);
        CHECK(g.stages.back().name == "greedy");
        CHECK(g.stages.back().improved);
        // A greedy probe first, bounded by its own expansions; too few here, so the full greedy
        // stage still runs last and finds the path.
        last.greedy_probe_expansions = 3;
        const auto p = plan_anytime(model, valid, s0, goal, last);
        REQUIRE(p);
        CHECK(p.stages.front().name == "greedy probe");
        CHECK(p.stages.front().expansions <= 3);
        CHECK(p.stages.back().name == "greedy");
    }
    SECTION("bad settings are errors")
    {
        AnytimeSettings bad = as;
        bad.weights = {1.5, 2.0};
        CHECK_THROWS_AS(plan_anytime(model, valid, s0, goal, bad), Error);
        bad = as;
        bad.total_expansions = 0;
        CHECK_THROWS_AS(plan_anytime(model, valid, s0, goal, bad), Error);
    }
}

TEST_CASE("terrain heuristic: knows the mesa and the climb, stays below every path's cost", "[planning][heuristic]")
{
    // A 1.2 km deep mesa 600 m high across the straight line, open at its west end.
    const auto grid =
        make_grid(81, 81, 50.0, [](double n, double e) { return (n >= 1500 && n <= 2700 && e >= 1200) ? 600.0 : 0.0; });
    const KinematicModel model;
    const TerrainValidity valid(grid, vs(100.0, 1200.0));
    const GoalRegion goal = goal_150m(Vec3(3500, 2500, 300));
    AStarCostSettings cs;
    cs.terrain_heuristic = true;
    cs.terrain.cell_m = 200.0;
    cs.terrain.level_m = 20.0;
    AStarCost with_table(cs);
    const AStarCost flat{};
    // To go north the aircraft climbs over the mesa (600 + 100 m) or flies round its west end:
    // the table knows, the straight-line bound does not.
    const Vec3 p(500, 2500, 300);
    with_table.prepare(model, valid, goal, p);
    REQUIRE(with_table.terrain_table() != nullptr);
    REQUIRE(with_table.terrain_table()->built_for(goal));
    const double h_flat = flat.heuristic(model, p, goal), h_table = with_table.heuristic(model, p, goal);
    CHECK(h_table > 1.1 * h_flat);
    // A lower bound: never above the A* cost of a path actually found, from several starts.
    AnytimeSettings as;
    as.total_expansions = 3000;
    for (const Vec3& s : {Vec3(3000, 3800, 900), Vec3(600, 500, 300), Vec3(1000, 800, 400), Vec3(2900, 1500, 400)}) {
        INFO("start " << s.transpose());
        const auto r = plan_anytime(model, valid, KinematicModel::State{s, 0.0, 0.0}, goal, as);
        REQUIRE(r);
        CHECK(with_table.terrain_table()->bound(s) <= r.astar_cost);
        CHECK(with_table.heuristic(model, s, goal) >= flat.heuristic(model, s, goal));
    }
    // A goal it was not built for is not served from the cache.
    CHECK_FALSE(with_table.terrain_table()->built_for(goal_150m(Vec3(3500, 2000, 300))));
}

TEST_CASE("terrain heuristic: a window and a sky slab keep it a lower bound", "[planning][heuristic]")
{
    // The mesa of the test above; the window (800 m round the start and the goal) leaves out its
    // open west end, so the way round it leaves the window: the detour bound must cover it. The
    // sky slab (200 m above the goal band) lies below the mesa's top and is free over it.
    const auto grid =
        make_grid(81, 81, 50.0, [](double n, double e) { return (n >= 1500 && n <= 2700 && e >= 1200) ? 600.0 : 0.0; });
    const KinematicModel model;
    const TerrainValidity valid(grid, vs(100.0, 1200.0));
    const GoalRegion goal = goal_150m(Vec3(3500, 2500, 300));
    const AStarCost flat{};
    AnytimeSettings as;
    as.total_expansions = 3000;
    // The A* cost of a path actually found from each start. The searches use the default cost,
    // not the tables below, so their costs are the same for every window and slab: found once,
    // each table's bound is checked against all of them.
    const Vec3 p(500, 2500, 300);
    const std::vector<Vec3> starts{p, Vec3(600, 2000, 300), Vec3(1000, 3200, 400), Vec3(3000, 1500, 400),
                                   Vec3(600, 500, 300)};
    std::vector<double> found_cost;
    for (const Vec3& s : starts) {
        INFO("start " << s.transpose());
        const auto r = plan_anytime(model, valid, KinematicModel::State{s, 0.0, 0.0}, goal, as);
        REQUIRE(r);
        found_cost.push_back(r.astar_cost);
    }
    for (const double window : {800.0, 0.0}) {
        for (const double sky : {200.0, 0.0}) {
            INFO("window " << window << " sky " << sky);
            AStarCostSettings cs;
            cs.terrain_heuristic = true;
            cs.terrain.cell_m = 200.0;
            cs.terrain.level_m = 20.0;
            cs.terrain.window_margin_m = window;
            cs.terrain.sky_margin_m = sky;
            AStarCost with_table(cs);
            with_table.prepare(model, valid, goal, p);
            REQUIRE(with_table.terrain_table() != nullptr);
            // Still informed: the mesa or the detour round it is more than the straight line.
            CHECK(with_table.heuristic(model, p, goal) > 1.05 * flat.heuristic(model, p, goal));
            for (std::size_t i = 0; i < starts.size(); ++i) {
                INFO("start " << starts[i].transpose());
                CHECK(with_table.terrain_table()->bound(starts[i]) <= found_cost[i]);
            }
        }
    }
}

TEST_CASE("terrain heuristic: the lazy backward search answers in any order, a lower bound past its cap",
          "[planning][heuristic]")
{
    // The mesa again. The table is settled on demand (reverse resumable A*): the bound of a point
    // must not depend on which points were asked for before it, and with stop_factor 1 most of
    // the map lies past the cap, where the bound is top f less the distance to the start.
    const auto grid =
        make_grid(81, 81, 50.0, [](double n, double e) { return (n >= 1500 && n <= 2700 && e >= 1200) ? 600.0 : 0.0; });
    const KinematicModel model;
    const TerrainValidity valid(grid, vs(100.0, 1200.0));
    const GoalRegion goal = goal_150m(Vec3(3500, 2500, 300));
    const Vec3 p(500, 2500, 300);
    std::vector<Vec3> queries;
    for (double n = 100; n < 4000; n += 300)
        for (double e = 100; e < 4000; e += 300)
            for (double z = 150; z < 1200; z += 250) queries.emplace_back(n, e, z);
    AnytimeSettings as;
    as.total_expansions = 3000;
    for (const double stop : {1.0, 2.5}) {
        INFO("stop_factor " << stop);
        AStarCostSettings cs;
        cs.terrain_heuristic = true;
        cs.terrain.cell_m = 200.0;
        cs.terrain.level_m = 20.0;
        cs.terrain.stop_factor = stop;
        AStarCost forward(cs), backward(cs);
        forward.prepare(model, valid, goal, p);
        backward.prepare(model, valid, goal, p);
        const TerrainHeuristic& a = *forward.terrain_table();
        const TerrainHeuristic& b = *backward.terrain_table();
        CHECK(a.settled() < a.nodes()); // the build settles the corridor only
        std::vector<double> fa, fb(queries.size());
        for (const Vec3& q : queries) fa.push_back(a.bound(q));
        for (std::size_t i = queries.size(); i-- > 0;) fb[i] = b.bound(queries[i]);
        CHECK(fa == fb);
        for (const Vec3& s : {Vec3(3000, 3800, 900), Vec3(600, 500, 300), Vec3(1000, 3200, 400)}) {
            INFO("start " << s.transpose());
            const auto r = plan_anytime(model, valid, KinematicModel::State{s, 0.0, 0.0}, goal, as);
            REQUIRE(r);
            CHECK(a.bound(s) <= r.astar_cost);
        }
    }
}
