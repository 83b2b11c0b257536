// Wind-aware planning (docs/planning.md, wind-aware planning): the kinematic model drifted by a forecast wind, ground
// times, the heuristic's bound in wind, the verifier's drifted limits. Hand-derived expectations
// in the comments: V airspeed, W wind speed, R the air-mass turn radius, omega = V / R.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <vector>

#include "planning_test_support.hpp"

using namespace mms;
using namespace mms::planning;
using namespace mms::planning::test;

namespace {
constexpr double V = 20.0, R = 103.0, W = 8.0;

KinematicModelSettings wind_settings(const Vec3& wind)
{
    KinematicModelSettings s;
    s.speed_mps = V;
    s.turn_radius_m = R;
    s.max_climb_rad = deg_to_rad(2.46);
    s.max_descent_rad = deg_to_rad(1.53);
    s.wind = WindField::constant(wind);
    return s;
}

GoalRegion goal_at(const Vec3& p, double tolerance_m, double altitude_tolerance_m)
{
    GoalRegion g;
    g.position = p;
    g.tolerance_m = tolerance_m;
    g.altitude_tolerance_m = altitude_tolerance_m;
    return g;
}

/// The ground track's radius of curvature at time t of a level turn (u = 1) from s, by central
/// differences of the model's own propagate (exact positions), |v|^3 / |v x a|.
double ground_radius(const KinematicModel& m, const KinematicModel::State& s, double t)
{
    const double h = 1e-4;
    const Vec3 a = m.propagate(s, {1.0, 0.0}, t - h).position, b = m.propagate(s, {1.0, 0.0}, t).position,
               c = m.propagate(s, {1.0, 0.0}, t + h).position;
    const Vec3 v = (c - a) / (2 * h), acc = (c - 2 * b + a) / (h * h);
    const double cross = std::abs(v.x() * acc.y() - v.y() * acc.x());
    return std::pow(v.head<2>().norm(), 3) / cross;
}

/// The model's motion under the commands, 4 s steps sampled every 0.25 s as KA* densifies a path.
Path wind_dense_flight(const KinematicModel& model, KinematicModel::State s,
                       const std::vector<KinematicModel::Command>& cs)
{
    std::vector<Waypoint> dense;
    double t = 0.0;
    auto push = [&](const KinematicModel::State& x, double tt) {
        Waypoint w;
        w.t_s = tt;
        w.position = x.position;
        w.chi = x.chi;
        w.gamma = x.gamma;
        w.speed = model.speed(x);
        w.wind = model.wind(x);
        dense.push_back(w);
    };
    push(s, 0.0);
    for (const auto& c : cs) {
        for (int k = 1; k <= 16; ++k) push(model.propagate(s, c, 0.25 * k), t + 0.25 * k);
        s = model.step(s, c);
        t += model.step_time();
    }
    return Path(dense, dense);
}
} // namespace

TEST_CASE("wind: a turn in a crosswind is the trochoid of the air-mass circle", "[planning][wind]")
{
    // Wind from the west (blowing east, +y); the aircraft flies north over the ground: a pure
    // crosswind from its left, so it crabs by asin(W / V) into it.
    const KinematicModel m(wind_settings(Vec3(0.0, W, 0.0)));
    const KinematicModel::State s{Vec3(0.0, 0.0, 500.0), 0.0, 0.0};
    const double crab = std::asin(W / V);
    // The analytic trochoid: the air circle of radius R from heading psi0 = -crab, plus W t east.
    const double psi0 = -crab, omega = V / R;
    for (double t : {1.0, 4.0, 10.0, 17.0, 2 * pi / omega}) {
        const Vec3 p = m.propagate(s, {1.0, 0.0}, t).position;
        const double x = R * (std::sin(psi0 + omega * t) - std::sin(psi0));
        const double y = -R * (std::cos(psi0 + omega * t) - std::cos(psi0)) + W * t;
        CHECK(p.x() == Approx(x).margin(1e-9));
        CHECK(p.y() == Approx(y).margin(1e-9));
    }
    // The successor's ground track at its start (course north): radius R cos(crab) =
    // R sqrt(1 - (W/V)^2) = 94.4 m, tighter than R (curvature V omega cos(crab) / Vg^2 with the
    // ground speed Vg = V cos(crab)).
    CHECK(ground_radius(m, s, 2e-3) == Approx(R * std::cos(crab)).epsilon(1e-3));
    // Where the air heading runs downwind (psi = pi/2, t = (pi/2 + crab) / omega) the ground
    // radius is R (V + W)^2 / V^2 = 201.9 m; upwind (psi = 3 pi / 2) R (V - W)^2 / V^2 = 37.1 m.
    CHECK(ground_radius(m, s, (pi / 2 + crab) / omega) == Approx(R * (V + W) * (V + W) / (V * V)).epsilon(1e-4));
    CHECK(ground_radius(m, s, (3 * pi / 2 + crab) / omega) == Approx(R * (V - W) * (V - W) / (V * V)).epsilon(1e-4));
    // The ground course starts north (continuous with the state) and the speed is over the ground.
    const auto n0 = m.propagate(s, {1.0, 0.0}, 0.0);
    CHECK(n0.chi == Approx(0.0).margin(1e-12));
    CHECK(m.speed(s) == Approx(std::sqrt(V * V - W * W)).epsilon(1e-12));
    CHECK(m.airspeed(s) == V);
}

TEST_CASE("wind: a field of one value on a grid flies as the constant wind (RK4 path)", "[planning][wind]")
{
    const Vec3 w(-3.0, 5.0, 0.0);
    KinematicModelSettings grid_s = wind_settings(w);
    grid_s.wind = WindField::on_grid(flat_grid(5, 5, 2000.0, w.x()), flat_grid(5, 5, 2000.0, w.y()));
    const KinematicModel constant(wind_settings(w)), field(grid_s);
    REQUIRE_FALSE(field.wind_field().uniform());
    const KinematicModel::State s{Vec3(1000.0, 1000.0, 500.0), 0.7, 0.0};
    for (const KinematicModel::Command c : {KinematicModel::Command{1.0, 0.5}, KinematicModel::Command{-0.5, -1.0}}) {
        const auto a = constant.step(s, c), b = field.step(s, c);
        CHECK((a.position - b.position).norm() < 1e-9);
        CHECK(a.chi == Approx(b.chi).margin(1e-12));
        CHECK(a.gamma == Approx(b.gamma).margin(1e-12));
    }
    // A sheared field: its acceleration bound grows by |grad W| (V + max |W|).
    auto east = make_grid(5, 5, 1000.0, [](double n, double) { return 2.0 + n * 1e-3; }); // 1e-3 1/s
    KinematicModelSettings sheared = wind_settings(w);
    sheared.wind = WindField::on_grid(flat_grid(5, 5, 1000.0, 0.0), east);
    const KinematicModel ms(sheared);
    CHECK(ms.wind_field().max_gradient() == Approx(1e-3).epsilon(1e-6));
    CHECK(ms.max_acceleration({0.0, 0.0}) == Approx(1e-3 * (V + 6.0)).epsilon(1e-6));
}

TEST_CASE("wind: the path's times are ground times, a downwind leg faster by V / (V + W)", "[planning][wind]")
{
    const auto grid = flat_grid(81, 81, 100.0, 0.0);
    const GoalRegion goal = goal_at(Vec3(7000.0, 4000.0, 500.0), 150.0, 50.0);
    const KinematicModel::State start{Vec3(1000.0, 4000.0, 500.0), 0.0, 0.0};
    auto plan = [&](const Vec3& wind) {
        KinematicAStar planner(KinematicModel(wind_settings(wind)), AStarCost(acs(0.05, 0.05)),
                               TerrainValidity(grid, vs(100.0)));
        auto r = planner.plan(start, goal);
        REQUIRE(r);
        return r;
    };
    const auto still = plan(Vec3::Zero());
    const auto down = plan(Vec3(W, 0.0, 0.0)); // blowing north, along the leg
    // Both fly the 6 km straight north; over the ground 20 and 28 m/s, so the downwind leg takes
    // V / (V + W) = 0.714 of the time (to within one 4 s step, the goal region's quantisation).
    CHECK(still.path.length() == Approx(down.path.length()).margin(130.0));
    CHECK(down.path.duration() / still.path.duration() == Approx(V / (V + W)).margin(4.0 / still.path.duration()));
    for (const auto& w : down.path.dense()) {
        CHECK(w.speed == Approx(V + W).epsilon(1e-12));
        CHECK(airspeed(w) == Approx(V).epsilon(1e-12));
        CHECK(w.wind.x() == W);
    }
    // Each waypoint's time is its ground distance over the ground speed.
    const auto& d = down.path.dense();
    CHECK((d.back().position - d.front().position).norm() / (d.back().t_s - d.front().t_s) ==
          Approx(V + W).epsilon(1e-9));
}

TEST_CASE("wind: zero wind gives exactly the still-air plan", "[planning][wind]")
{
    // A small valley with a ridge to turn round: turns, climbs and the terrain table.
    const auto grid = make_grid(61, 61, 100.0, [](double n, double e) {
        return 200.0 + 300.0 * std::exp(-((n - 3000) * (n - 3000) + (e - 3000) * (e - 3000)) / (600.0 * 600.0));
    });
    GoalRegion goal;
    goal.position = Vec3(5200.0, 4600.0, 420.0);
    const KinematicModel::State start{Vec3(800.0, 1500.0, 400.0), 0.3, 0.0};
    auto plan = [&](const KinematicModelSettings& ms) {
        KinematicAStar planner(KinematicModel(ms), AStarCost(terrain_astar_cost(1.5)),
                               TerrainValidity(grid, vs(100.0)));
        return planner.plan(start, goal);
    };
    KinematicModelSettings today; // no wind member set: the still-air model
    today.speed_mps = V;
    today.turn_radius_m = R;
    KinematicModelSettings zero = today;
    zero.wind = WindField::constant(Vec3(0.0, -0.0, 0.0));
    KinematicModelSettings zero_grid = today;
    zero_grid.wind = WindField::on_grid(flat_grid(3, 3, 5000.0), flat_grid(3, 3, 5000.0));
    const auto a = plan(today), b = plan(zero), c = plan(zero_grid);
    REQUIRE(a);
    for (const auto* r : {&b, &c}) {
        REQUIRE(r->path.dense().size() == a.path.dense().size());
        CHECK(r->stats.expansions == a.stats.expansions);
        CHECK(r->cost == a.cost);
        for (std::size_t i = 0; i < a.path.dense().size(); ++i) {
            const auto &p = a.path.dense()[i], &q = r->path.dense()[i];
            CHECK(p.position == q.position);
            CHECK(p.chi == q.chi);
            CHECK(p.gamma == q.gamma);
            CHECK(p.speed == q.speed);
            CHECK(p.t_s == q.t_s);
        }
    }
    // Today's plan, measured at main f1e0a2e (before wind-aware planning) with the same code:
    // its expansions and cost, so a still-air change of the model or the cost shows.
    CHECK(a.stats.expansions == 106);
    CHECK(a.cost == 5584.0);
    CHECK(a.path.dense().size() == 1105);
    CHECK(a.path.length() == Approx(5519.9570129764934).epsilon(1e-14));
}

TEST_CASE("wind: the A* heuristic stays a consistent lower bound on the air-mass distance", "[planning][wind]")
{
    const auto grid = flat_grid(81, 81, 100.0, 0.0);
    const GoalRegion goal = goal_at(Vec3(1300.0, 2300.0, 520.0), 150.0, 20.0);
    const KinematicModel m(wind_settings(Vec3(-5.6, -5.6, 0.0))); // 7.9 m/s from the north-east
    CHECK(m.ground_speed_factor() == Approx((V + std::hypot(5.6, 5.6)) / V).epsilon(1e-12));
    const AStarCost cost(acs(0.05, 0.05));
    KinematicAStar planner(m, cost, TerrainValidity(grid, vs(100.0)));
    const auto r = planner.plan({Vec3(1000.0, 1000.0, 500.0), 2.0, 0.0}, goal);
    INFO("status " << to_string(r.status) << " after " << r.stats.expansions << " expansions");
    REQUIRE(r);
    // Weight 1: the path's cost is the optimum on the lattice, so h(start) <= cost; along the
    // path h never drops by more than the edge's cost (consistency).
    double g = 0.0;
    for (std::size_t i = 0; i + 1 < r.states.size(); ++i) {
        const double edge = cost.edge_cost(m, r.states[i], r.commands[i], r.states[i + 1], goal);
        const double hi = cost.heuristic(m, r.states[i].position, goal);
        const double hj = cost.heuristic(m, r.states[i + 1].position, goal);
        CHECK(hi - hj <= edge * (1 + 1e-12));
        CHECK(hi <= r.cost - g + 1e-6);
        // Each edge's cost is the air-mass distance V T (1 + effort), whatever the ground speed.
        CHECK(edge >= V * m.step_time());
        g += edge;
    }
    CHECK(g == Approx(r.cost));
}

TEST_CASE("wind: the verifier checks the drifted limits", "[planning][wind]")
{
    const auto grid = flat_grid(81, 81, 100.0, 0.0);
    const Vec3 wind(0.0, W, 0.0); // blowing east
    const KinematicModel m(wind_settings(wind));
    const FeasibilityLimits lim = feasibility_limits(m, 100.0);
    REQUIRE_FALSE(lim.wind.calm());
    GoalRegion anywhere;
    anywhere.tolerance_m = 1e5;
    anywhere.altitude_tolerance_m = 1e4;
    const Vec3 p0(2000.0, 2000.0, 500.0);
    anywhere.position = p0;
    // Full-rate turns through every course, climbing then descending: flyable in the wind.
    const auto ok = wind_dense_flight(m, {p0, 0.0, 0.0}, std::vector<KinematicModel::Command>(8, {1.0, 1.0}));
    auto rep = verify_path(ok, grid, lim, p0, anywhere);
    for (const auto& v : rep.violations) UNSCOPED_INFO(v);
    CHECK(rep.feasible);
    CHECK(rep.max_turn_rate_ratio == Approx(1.0).epsilon(2e-3));
    CHECK(rep.max_climb_ratio == Approx(1.0).epsilon(2e-3));
    const auto down = wind_dense_flight(m, {p0, 0.0, 0.0}, std::vector<KinematicModel::Command>(8, {1.0, -1.0}));
    rep = verify_path(down, grid, lim, p0, anywhere);
    CHECK(rep.feasible);
    CHECK(rep.max_descent_ratio == Approx(1.0).epsilon(2e-3));
    // The same trochoid checked as if in still air breaks V/R upwind: the wind's limits matter.
    FeasibilityLimits calm = lim;
    calm.wind = WindField();
    CHECK_FALSE(verify_path(ok, grid, calm, p0, anywhere).feasible);
    // A ground circle of radius R flown downwind at V + W (a still-air model at 28 m/s): the
    // aircraft can turn its ground track downwind at only (V/R) V / (V + W) = 0.139 rad/s, the
    // circle needs (V + W) / R = 0.272 rad/s.
    KinematicModelSettings tight = wind_settings(Vec3::Zero());
    tight.speed_mps = V + W;
    const KinematicModel circle(tight);
    const auto bad = wind_dense_flight(circle, {p0, pi / 2, 0.0}, {{1.0, 0.0}, {1.0, 0.0}});
    std::vector<Waypoint> with_wind = bad.dense();
    for (auto& w : with_wind) w.wind = wind;
    rep = verify_path(Path(with_wind, with_wind), grid, lim, p0, anywhere);
    CHECK_FALSE(rep.feasible);
    CHECK(rep.max_turn_rate_ratio == Approx((V + W) / R / (V / R * V / (V + W))).epsilon(0.05));
    bool named = false;
    for (const auto& v : rep.violations) named = named || v.find("ground turn rate is") != std::string::npos;
    CHECK(named);
}

TEST_CASE("wind: the default planner's paths in wind, Dubins shot included, pass the drifted verifier",
          "[planning][wind]")
{
    const auto grid = make_grid(81, 81, 100.0, [](double n, double e) {
        return 200.0 + 250.0 * std::exp(-((n - 4000) * (n - 4000) + (e - 4000) * (e - 4000)) / (700.0 * 700.0));
    });
    const GoalRegion goal = goal_at(Vec3(6500.0, 6800.0, 380.0), 300.0, 150.0);
    const KinematicModel::State start{Vec3(1200.0, 1500.0, 420.0), 0.6, 0.0};
    bool shot_seen = false;
    for (double from_deg : {0.0, 90.0, 180.0, 270.0}) {
        const KinematicModel m(wind_settings(wind_from(W, from_deg)));
        const auto r = plan_anytime(m, TerrainValidity(grid, vs(100.0)), start, goal, terrain_anytime_settings());
        REQUIRE(r);
        INFO("wind from " << from_deg << " deg, shot " << r.best.shot_length_m << " m");
        shot_seen = shot_seen || r.best.shot_length_m > 0.0;
        const auto rep = verify_path(r.best.path, grid, m, 100.0, start.position, goal);
        for (const auto& v : rep.violations) UNSCOPED_INFO(v);
        CHECK(rep.feasible);
        // Every sample flies at the airspeed in its wind.
        for (const auto& w : r.best.path.dense()) CHECK(airspeed(w) == Approx(V).epsilon(1e-9));
    }
    CHECK(shot_seen);
}

TEST_CASE("wind: in 12 m/s from 8 directions the model's full-rate turns and the planner's paths pass its verifier",
          "[planning][wind]")
{
    // The mission's aircraft (V 20 m/s, R 103 m) in 12 m/s: into the wind the ground course turns
    // at (V/R) V / (V - W) = 0.49 rad/s, 0.12 rad between two 0.25 s chords. The verifier took the
    // limit at the two chord courses only, which straddle the course into the wind where it peaks:
    // an exact full-rate turn measured up to 1.0013 times it (the 1e-3 tolerance). And a chord's
    // speed against the mean of its ends' was off by up to 0.024 m/s (0.02 allowed) on these
    // turns: the ground speed swings by 2 W, and jumps at a node where the climb changes. The
    // chord's airspeed is checked instead; it showed the Dubins shot's times off by up to 0.011 m/s
    // of airspeed where its pieces meet (the trapezoid in 1 / Vg across a kink), now split there.
    constexpr double W12 = 12.0;
    const auto flat = flat_grid(81, 81, 100.0, 0.0);
    GoalRegion anywhere = goal_at(Vec3(4000.0, 4000.0, 2000.0), 1e5, 1e4);
    // Every course twice (48 s, the air-mass circle takes 2 pi R / V = 32 s), right and left, the
    // climb command changing at every node.
    std::vector<KinematicModel::Command> right, left;
    for (int k = 0; k < 12; ++k) {
        const double w = k % 3 == 0 ? 1.0 : k % 3 == 1 ? -1.0 : 0.0;
        right.push_back({1.0, w});
        left.push_back({-1.0, w});
    }
    for (int i = 0; i < 8; ++i) {
        const double from_deg = 45.0 * i;
        INFO("wind from " << from_deg << " deg");
        KinematicModelSettings ms = wind_settings(wind_from(W12, from_deg));
        const KinematicModel m(ms);
        const FeasibilityLimits lim = feasibility_limits(m, 100.0);
        ms.turn_radius_m = R / 1.003; // turns 0.3 % faster than the aircraft can
        const KinematicModel tight(ms);
        for (const auto* cs : {&right, &left}) {
            const KinematicModel::State s{anywhere.position, 0.3, 0.0};
            const auto rep = verify_path(wind_dense_flight(m, s, *cs), flat, lim, s.position, anywhere);
            for (const auto& v : rep.violations) UNSCOPED_INFO(v);
            CHECK(rep.feasible);
            CHECK(rep.max_turn_rate_ratio <= 1.0);
            CHECK(rep.max_turn_rate_ratio > 0.9995); // at the limit: the check is not loose
            CHECK(rep.max_speed_error_mps < 1e-9);
            // The tighter turn is caught on every course: measured 1.003 times the limit.
            const auto over = verify_path(wind_dense_flight(tight, s, *cs), flat, lim, s.position, anywhere);
            CHECK_FALSE(over.feasible);
            CHECK(over.max_turn_rate_ratio == Approx(1.003).epsilon(2e-4));
            // Times 0.2 % slow are caught too (the chord's airspeed).
            std::vector<Waypoint> slow = wind_dense_flight(m, s, *cs).dense();
            for (auto& w : slow) w.t_s *= 1.002;
            CHECK_FALSE(verify_path(Path(slow, slow), flat, lim, s.position, anywhere).feasible);
        }
    }

    // The steepest climb and descent on full-rate turns in 12, 16 and 19 m/s (the model allows
    // up to V cos(gamma_max) = 19.98): a chord is shorter than its arc, and on the upwind arcs,
    // where the ground speed is V - W, the chord's slope over the limit on its course measured
    // about 1 + V (omega dt)^2 / (24 (V - W)): 1.00024, 1.00049 and 1.0018 (rejected at 19). And
    // the chord's course against the mean of its ends' was 0.070 rad off at 19 m/s (0.02 allowed),
    // near the trochoid's cusp. Both are taken at the chord's air-mass arc now: the model's flights
    // measure 1 and 0 to rounding, and a climb or descent 0.2 % steeper is caught on every course.
    for (double wind_mps : {12.0, 16.0, 19.0}) {
        for (int i = 0; i < 8; ++i) {
            const double from_deg = 45.0 * i;
            INFO("wind " << wind_mps << " m/s from " << from_deg << " deg");
            KinematicModelSettings ms = wind_settings(wind_from(wind_mps, from_deg));
            const KinematicModel m(ms);
            const FeasibilityLimits lim = feasibility_limits(m, 100.0);
            ms.max_climb_rad *= 1.002;
            ms.max_descent_rad = *ms.max_descent_rad * 1.002;
            const KinematicModel steep(ms);
            for (const double u : {1.0, -1.0}) {
                // Climbing, descending, and the climb changing at every node.
                std::vector<KinematicModel::Command> up(12, {u, 1.0}), down(12, {u, -1.0});
                std::vector<KinematicModel::Command> mixed;
                for (int k = 0; k < 12; ++k) mixed.push_back({u, k % 3 == 0 ? 1.0 : k % 3 == 1 ? -1.0 : 0.0});
                for (const auto* cs : {&up, &down, &mixed}) {
                    const KinematicModel::State s{anywhere.position, 0.3, 0.0};
                    const auto rep = verify_path(wind_dense_flight(m, s, *cs), flat, lim, s.position, anywhere);
                    for (const auto& v : rep.violations) UNSCOPED_INFO(v);
                    CHECK(rep.feasible);
                    CHECK(rep.max_heading_mismatch_rad < 1e-9);
                    if (cs != &down) CHECK(rep.max_climb_ratio == Approx(1.0).epsilon(1e-9));
                    if (cs != &up) CHECK(rep.max_descent_ratio == Approx(1.0).epsilon(1e-9));
                    // A course misreported by 0.05 rad shows as such (the check is not blind
                    // upwind, where the air heading hardly follows the course).
                    std::vector<Waypoint> turned = wind_dense_flight(m, s, *cs).dense();
                    for (auto& w : turned) w.chi = wrap_pi(w.chi + 0.05);
                    const auto skew = verify_path(Path(turned, turned), flat, lim, s.position, anywhere);
                    CHECK_FALSE(skew.feasible);
                    CHECK(skew.max_heading_mismatch_rad > 0.045); // 0.050-0.061 measured
                    const auto over = verify_path(wind_dense_flight(steep, s, *cs), flat, lim, s.position, anywhere);
                    CHECK_FALSE(over.feasible);
                    if (cs != &down) CHECK(over.max_climb_ratio > 1.0019);
                    if (cs != &up) CHECK(over.max_descent_ratio > 1.0019);
                }
            }
        }
    }

    // The default planner on a small hill from 8 start courses (most facing away from the goal:
    // the path starts with a turn through the wind) in the 8 winds: each path passes.
    const auto hill = make_grid(41, 41, 100.0, [](double n, double e) {
        return 200.0 + 150.0 * std::exp(-((n - 2000) * (n - 2000) + (e - 2000) * (e - 2000)) / (400.0 * 400.0));
    });
    const GoalRegion goal = goal_at(Vec3(3000.0, 3000.0, 420.0), 200.0, 100.0);
    double max_ratio = 0.0;
    int shots = 0;
    for (int i = 0; i < 8; ++i) {
        const KinematicModel m(wind_settings(wind_from(W12, 45.0 * i)));
        for (int k = 0; k < 8; ++k) {
            const KinematicModel::State start{Vec3(1000.0, 1000.0, 420.0), deg_to_rad(45.0 * k), 0.0};
            INFO("wind from " << 45 * i << " deg, start course " << 45 * k << " deg");
            const auto r = plan_anytime(m, TerrainValidity(hill, vs(100.0)), start, goal, terrain_anytime_settings());
            REQUIRE(r);
            const auto rep = verify_path(r.best.path, hill, m, 100.0, start.position, goal);
            for (const auto& v : rep.violations) UNSCOPED_INFO(v);
            CHECK(rep.feasible);
            CHECK(rep.max_speed_error_mps < 1e-3); // the chords' airspeeds, the shot's included
            max_ratio = std::max(max_ratio, rep.max_turn_rate_ratio);
            shots += r.best.shot_length_m > 0.0;
        }
    }
    CHECK(max_ratio > 0.999); // some paths turn at the limit
    CHECK(shots >= 32);       // and most end on the Dubins shot (54 of 64)
}
