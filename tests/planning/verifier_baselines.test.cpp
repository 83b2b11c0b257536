#include <catch2/catch.hpp>

#include <cmath>
#include <vector>

#include "../../examples/common/bank_angle_model.hpp"
#include "planning_test_support.hpp"

using namespace mms;
using namespace mms::planning;
using namespace mms::planning::test;

namespace {
Path polyline(const std::vector<Vec3>& pts, double v)
{
    std::vector<Waypoint> w(pts.size());
    double t = 0;
    for (std::size_t i = 0; i < pts.size(); ++i) {
        if (i) t += (pts[i] - pts[i - 1]).norm() / v;
        const Vec3 d = i + 1 < pts.size() ? Vec3(pts[i + 1] - pts[i]) : Vec3(pts[i] - pts[i - 1]);
        w[i] = {t, pts[i], std::atan2(d.y(), d.x()), std::atan2(d.z(), std::hypot(d.x(), d.y())), v};
    }
    return Path(w, w);
}
GoalRegion goal_at(const Vec3& p, double tol = 10.0)
{
    GoalRegion g;
    g.position = p;
    g.tolerance_m = tol;
    g.altitude_tolerance_m = tol;
    return g;
}
} // namespace

TEST_CASE("verifier: catches each kind of violation", "[planning][verifier]")
{
    // A 300 m hill at (1000, 1000) on flat ground.
    const auto grid = make_grid(
        41, 41, 50.0, [](double n, double e) { return std::max(0.0, 300.0 - 0.5 * std::hypot(n - 1000, e - 1000)); });
    FeasibilityLimits lim;
    lim.speed_mps = 25;
    lim.max_turn_rate_radps = 25.0 / 150.0;
    lim.max_climb_rad = deg_to_rad(6);
    lim.min_clearance_m = 100;
    auto has = [](const FeasibilityReport& r, const char* what) {
        for (const auto& v : r.violations)
            if (v.find(what) != std::string::npos) return true;
        return false;
    };
    SECTION("a straight level line far above the hill is feasible")
    {
        const auto p = polyline({Vec3(100, 100, 500), Vec3(1900, 100, 500)}, 25);
        const auto r = verify_path(p, grid, lim, Vec3(100, 100, 500), goal_at(Vec3(1900, 100, 500)));
        CHECK(r.feasible);
        CHECK(r.min_clearance_m == Approx(500.0));
    }
    SECTION("a line over the hill top: clearance found between the waypoints")
    {
        const auto p = polyline({Vec3(100, 100, 350), Vec3(1900, 1900, 350)}, 25);
        const auto r = verify_path(p, grid, lim, Vec3(100, 100, 350), goal_at(Vec3(1900, 1900, 350)));
        CHECK_FALSE(r.feasible);
        CHECK(r.min_clearance_m == Approx(50.0).margin(1e-6));
        CHECK(has(r, "clearance"));
    }
    SECTION("a sharp corner between short legs is too fast a turn")
    {
        const auto p = polyline({Vec3(100, 100, 500), Vec3(150, 100, 500), Vec3(150, 150, 500)}, 25);
        const auto r = verify_path(p, grid, lim, Vec3(100, 100, 500), goal_at(Vec3(150, 150, 500)));
        CHECK(has(r, "turn rate"));
        CHECK(r.max_turn_rate_radps == Approx(0.5 * pi / 2.0));
    }
    SECTION("a corner between long legs: the reported course disagrees with the chords")
    {
        const auto p = polyline({Vec3(100, 100, 500), Vec3(600, 100, 500), Vec3(600, 600, 500)}, 25);
        const auto r = verify_path(p, grid, lim, Vec3(100, 100, 500), goal_at(Vec3(600, 600, 500)));
        CHECK(has(r, "course"));
        CHECK(r.max_heading_mismatch_rad == Approx(pi / 4));
    }
    SECTION("a steep climb, a wrong start, a missed goal, leaving the map")
    {
        const auto p = polyline({Vec3(100, 100, 500), Vec3(600, 100, 700), Vec3(600, -200, 700)}, 25);
        const auto r = verify_path(p, grid, lim, Vec3(90, 100, 500), goal_at(Vec3(1500, 1500, 500)));
        CHECK(has(r, "climb angle"));
        CHECK(has(r, "starts"));
        CHECK(has(r, "goal region"));
        CHECK(has(r, "leaves the map"));
        CHECK_FALSE(r.inside_map);
    }
    SECTION("wrong speed and inconsistent reported course")
    {
        auto w = polyline({Vec3(100, 100, 500), Vec3(600, 100, 500)}, 25).dense();
        w[1].t_s = 10.0; // 50 m/s
        w[0].chi = w[1].chi = 1.0;
        const Path p(w, w);
        const auto r = verify_path(p, grid, lim, Vec3(100, 100, 500), goal_at(Vec3(600, 100, 500)));
        CHECK(has(r, "speed"));
        CHECK(has(r, "course"));
    }
    CHECK_THROWS_AS(verify_path(Path{}, grid, lim, Vec3::Zero(), goal_at(Vec3::Zero())), Error);
}

TEST_CASE("path: sample() interpolates and clamps, bad paths are errors", "[planning][path]")
{
    const auto p = polyline({Vec3(0, 0, 0), Vec3(100, 0, 0), Vec3(100, 100, 0)}, 10);
    CHECK(p.duration() == Approx(20.0));
    CHECK(p.length() == Approx(200.0));
    CHECK(p.sample(5.0).position.isApprox(Vec3(50, 0, 0)));
    CHECK(p.sample(15.0).position.isApprox(Vec3(100, 50, 0)));
    CHECK(p.sample(-3.0).position == Vec3(0, 0, 0));
    CHECK(p.sample(99.0).position == Vec3(100, 100, 0));
    std::vector<Waypoint> bad(2);
    bad[1].t_s = 0.0; // not increasing
    CHECK_THROWS_AS(Path(bad, bad), Error);
    CHECK_THROWS_AS(Path{}.sample(0.0), Error);
}

TEST_CASE("grid A* and Theta*: closed forms on a plane, terrain-safe around a wall", "[planning][baselines]")
{
    GridSearchSettings gs;
    gs.min_clearance_m = 100.0;
    gs.altitude_step_m = 50.0;
    SECTION("plane, goal along a grid line: both return the straight segment")
    {
        const auto grid = flat_grid(21, 21, 100.0);
        const Vec3 s(0, 500, 200), g(2000, 500, 200);
        GridAStar a(grid, gs);
        ThetaStar t(grid, gs);
        const auto ra = a.plan(s, goal_at(g, 1.0));
        const auto rt = t.plan(s, goal_at(g, 1.0));
        REQUIRE(ra);
        REQUIRE(rt);
        CHECK(ra.cost == Approx(2000.0));
        CHECK(rt.cost == Approx(2000.0));
        CHECK(rt.path.waypoints().size() == 2); // any-angle: a single segment
    }
    SECTION("plane, off-axis goal: Theta* is the straight line, grid A* the octile distance")
    {
        const auto grid = flat_grid(21, 21, 100.0);
        const Vec3 s(0, 0, 200), g(1500, 500, 200);
        const auto ra = GridAStar(grid, gs).plan(s, goal_at(g, 1.0));
        const auto rt = ThetaStar(grid, gs).plan(s, goal_at(g, 1.0));
        REQUIRE(ra);
        REQUIRE(rt);
        CHECK(ra.cost == Approx(1000.0 + 500.0 * std::sqrt(2.0)));
        CHECK(rt.cost == Approx((g - s).norm()));
    }
    SECTION("a wall: both go around or over it, clear of the terrain along every segment")
    {
        const auto grid = make_grid(41, 41, 50.0, [](double n, double e) {
            return (n >= 900 && n <= 1100 && e >= 400 && e <= 1600) ? 600.0 : 0.0;
        });
        const Vec3 s(200, 1000, 200), g(1800, 1000, 200);
        const auto ra = GridAStar(grid, gs).plan(s, goal_at(g, 10.0));
        const auto rt = ThetaStar(grid, gs).plan(s, goal_at(g, 10.0));
        REQUIRE(ra);
        REQUIRE(rt);
        FeasibilityLimits lim;
        lim.min_clearance_m = 100.0;
        for (const auto* r : {&ra, &rt}) {
            const auto rep = verify_path(r->path, grid, lim, s, goal_at(g, 10.0));
            CHECK(rep.min_clearance_m >= 100.0 - 1e-9);
            CHECK(rep.goal_reached);
            CHECK(rep.inside_map);
        }
        CHECK(rt.cost <= ra.cost + 1e-9);
        CHECK(ra.cost > (g - s).norm());
    }
    SECTION("unreachable goal and bad input")
    {
        const auto grid = make_grid(21, 21, 50.0, [](double n, double) { return n >= 500 && n <= 600 ? 2000.0 : 0.0; });
        GridSearchSettings capped = gs;
        capped.ceiling_m = 600.0;
        const auto r = GridAStar(grid, capped).plan(Vec3(100, 500, 200), goal_at(Vec3(900, 500, 200)));
        CHECK(r.status == PlanStatus::exhausted);
        CHECK_FALSE(r);
        CHECK_THROWS_AS(GridAStar(grid, gs).plan(Vec3(-10, 500, 200), goal_at(Vec3(900, 500, 200))), Error);
        CHECK_THROWS_AS(GridAStar(grid, gs).plan(Vec3(100, 500, 50), goal_at(Vec3(900, 500, 200))), Error);
        GridSearchSettings bad = gs;
        bad.stride = 0;
        CHECK_THROWS_AS(GridAStar(grid, bad), Error);
        bad = gs;
        bad.max_climb_rad = 2.0;
        CHECK_THROWS_AS(ThetaStar(grid, bad), Error);
    }
}

TEST_CASE("custom model (examples/common/bank_angle_model.hpp) plans with the same KA*", "[planning][custom]")
{
    const auto grid = make_grid(
        61, 61, 60.0, [](double n, double e) { return 200.0 + 200.0 * std::sin(n / 600.0) * std::sin(e / 700.0); });
    const examples::BankAngleModel model;
    const examples::BankAngleModel::State start{Vec3(300, 300, 600), 0.3, 0.0, 0.0};
    GoalRegion goal;
    goal.position = Vec3(3200, 3200, 650);
    goal.tolerance_m = 150.0;
    goal.altitude_tolerance_m = 80.0;
    for (int policy = 0; policy < 2; ++policy) {
        PlanResult<examples::BankAngleModel> r;
        if (policy == 0)
            r = KinematicAStar(model, GreedyPaperCost{}, TerrainValidity(grid, vs(100.0))).plan(start, goal);
        else
            r = KinematicAStar(model, AStarCost(acs(0.05, 0.05, 1.3)), TerrainValidity(grid, vs(100.0)))
                    .plan(start, goal);
        INFO("policy " << policy);
        REQUIRE(r);
        FeasibilityLimits lim;
        lim.speed_mps = model.settings().speed_mps;
        lim.max_turn_rate_radps = model.max_turn_rate();
        lim.max_climb_rad = model.max_climb_angle();
        lim.min_clearance_m = 100.0;
        require_feasible(r.path, grid, lim, start.position, goal);
        // The bank never jumps: at most roll_rate * step per step, and within the limit.
        for (std::size_t i = 1; i < r.states.size(); ++i) {
            CHECK(std::abs(r.states[i].phi - r.states[i - 1].phi) <=
                  model.settings().roll_rate_radps * model.step_time() + 1e-12);
            CHECK(std::abs(r.states[i].phi) <= model.settings().max_bank_rad + 1e-12);
        }
    }
}
