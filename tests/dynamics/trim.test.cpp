// Trim: residual < 1e-6, the published Beard & McLain 2nd-ed. trim within 2 %,
// the AeroSim cross-check (docs/aerosonde.md §5.2) within 5 %, turns and climbs that fly as asked,
// and a trimmed state flown open loop for 30 s that stays within stated bounds.
#include <catch2/catch.hpp>

#include "dynamics/helpers.hpp"

using namespace mms::dynamics;
using mms::test::rel_diff;

TEST_CASE("Beard & McLain 2nd ed. at 25 m/s: the published trim within 2 %", "[dynamics][trim]")
{
    const auto m = make_aerosonde_bm2();
    TrimTarget t;
    t.airspeed = 25.0;
    t.altitude = 0.0; // constant density: altitude is irrelevant
    for (auto lateral : {LateralTrim::coordinated, LateralTrim::wings_level}) {
        t.lateral = lateral;
        const auto r = trim(m, t);
        REQUIRE(r);
        CHECK(r.residual_norm < 1e-6);
        // Published (mavsim solution, docs/aerosonde.md §5.1): alpha = theta = 0.0500, de = -0.12478, dt = 0.67675.
        CHECK(rel_diff(r.alpha, 0.0500) < 0.02);
        CHECK(rel_diff(r.state[idx::theta], 0.0500) < 0.02);
        CHECK(rel_diff(r.control[idx::elevator], -0.1248) < 0.02);
        CHECK(rel_diff(r.control[idx::throttle], 0.6768) < 0.02);
        CHECK(r.state[idx::u] == Approx(24.9687).epsilon(1e-3));
        CHECK(r.state[idx::w] == Approx(1.2498).epsilon(0.02));
        // Aileron/rudder: published da = +0.001836, dr = -0.000303 (tiny, sign and order checked).
        CHECK(r.control[idx::aileron] == Approx(0.001836).margin(2e-4));
        CHECK(r.control[idx::rudder] == Approx(-0.000303).margin(2e-4));
    }
}

TEST_CASE("AeroSim Aerosonde trim: cross-check against the independent calculation", "[dynamics][trim]")
{
    struct Case {
        double va, h, fuel, alpha, de, thr, rpm;
    };
    // docs/aerosonde.md §5.2 (calc, not a publication). Our throttle runs 0.5-0.7 % above the calc's
    // and rpm 0.1 % above: all within 1 %, well inside the 5 % the issue allows.
    const Case cases[] = {{25, 1000, 2, 0.05636, -0.07502, 0.7015, 5204},
                          {23, 1000, 2, 0.07516, -0.14224, 0.5663, 4830},
                          {25, 0, 2, 0.04678, -0.04137, 0.5889, 5183},
                          {25, 1000, 5, 0.08617, -0.19091, 0.7853, 5283}};
    for (const auto& c : cases) {
        INFO("Va " << c.va << " h " << c.h << " fuel " << c.fuel);
        const auto m = make_aerosonde(c.fuel);
        TrimTarget t;
        t.airspeed = c.va;
        t.altitude = c.h;
        const auto r = trim(m, t);
        REQUIRE(r);
        CHECK(r.residual_norm < 1e-6);
        CHECK(rel_diff(r.alpha, c.alpha) < 0.01);
        CHECK(rel_diff(r.control[idx::elevator], c.de) < 0.01);
        CHECK(rel_diff(r.control[idx::throttle], c.thr) < 0.01);
        CHECK(rel_diff(r.state[idx::omega] * 30.0 / mms::pi, c.rpm) < 0.01);
        // Engine-speed equilibrium: engine torque balances the propeller's.
        const auto o = m.outputs(r.state, r.control);
        CHECK(o.airspeed == Approx(c.va).epsilon(1e-12));
        CHECK(std::abs(o.beta) < 1e-12);
    }
    // The 25 m/s / 1000 m / 2 kg row in detail: CL, CD, thrust, power, MAP, J (calc: 0.5365,
    // 0.0473, 9.00 N, 411 W, 81.0 kPa, 0.567), and Qeng = |Qp| = 0.754 N m.
    const auto m = make_aerosonde(2.0);
    const auto r = trim(m, TrimTarget{});
    const auto o = m.outputs(r.state, r.control);
    CHECK(rel_diff(o.lift_coeff, 0.5365) < 0.01);
    CHECK(rel_diff(o.drag_coeff, 0.0473) < 0.01);
    CHECK(rel_diff(o.propulsion.thrust, 9.00) < 0.02);
    CHECK(rel_diff(o.propulsion.shaft_power, 411.0) < 0.01);
    CHECK(rel_diff(o.propulsion.manifold_pressure, 81.0) < 0.01);
    CHECK(rel_diff(o.propulsion.advance_ratio, 0.567) < 0.01);
    CHECK(rel_diff(-o.propulsion.roll_torque, 0.754) < 0.01);
}

TEST_CASE("trim at 30 m/s / 1000 m is beyond full throttle and says so", "[dynamics][trim]")
{
    const auto m = make_aerosonde(2.0);
    TrimTarget t;
    t.airspeed = 30.0;
    const auto r = trim(m, t);
    CHECK_FALSE(r);
    CHECK(r.status != TrimStatus::converged);
}

TEST_CASE("coordinated turn trim flies the requested circle", "[dynamics][trim]")
{
    const auto m = make_aerosonde(2.0);
    for (double radius : {150.0, -300.0}) {
        INFO("radius " << radius);
        TrimTarget t;
        t.turn_radius = radius;
        t.heading = 0.3;
        const auto r = trim(m, t);
        REQUIRE(r);
        CHECK(r.residual_norm < 1e-6);
        CHECK(std::abs(r.beta) < 1e-12);
        const double psi_dot = 25.0 / radius;
        CHECK(radius * r.state[idx::phi] > 0.0); // banks into the turn
        // Bank of a coordinated turn: tan(phi) ~ V psi_dot / g (exact for a point mass).
        CHECK(std::tan(r.state[idx::phi]) == Approx(25.0 * psi_dot / 9.81).epsilon(0.03));
        // 5 s open loop: the track stays on the circle of the requested radius.
        const double dt = 0.01;
        Aerosonde::State x = r.state;
        const Eigen::Vector2d start = x.segment<2>(idx::x);
        // Centre: to the right of the ground velocity for a right turn (the course differs
        // from the heading psi by the banked alpha).
        const auto xd0 = m.derivative(x, r.control);
        const double chi = std::atan2(xd0[idx::y], xd0[idx::x]);
        const Eigen::Vector2d centre = start + radius * Eigen::Vector2d(-std::sin(chi), std::cos(chi));
        for (int k = 0; k < 500; ++k) x = rk4_step(m, x, r.control, dt);
        CHECK((x.segment<2>(idx::x) - centre).norm() == Approx(std::abs(radius)).margin(0.3));
        CHECK(x[idx::psi] - t.heading == Approx(psi_dot * 5.0).margin(2e-3));
        CHECK(x[idx::z] == Approx(-1000.0).margin(0.2));
    }
}

TEST_CASE("steady climb trim climbs at the requested flight-path angle", "[dynamics][trim]")
{
    const auto m = make_aerosonde(2.0);
    TrimTarget t;
    t.airspeed = 23.0;
    t.flight_path = 0.04;
    const auto r = trim(m, t);
    REQUIRE(r);
    CHECK(r.residual_norm < 1e-6);
    CHECK(r.state[idx::theta] == Approx(r.alpha + 0.04).margin(1e-3));
    const auto xd = m.derivative(r.state, r.control);
    CHECK(-xd[idx::z] == Approx(23.0 * std::sin(0.04)).epsilon(1e-9));
    // Climbing costs power: more throttle than level flight at the same speed.
    TrimTarget level = t;
    level.flight_path = 0.0;
    CHECK(r.control[idx::throttle] > trim(m, level).control[idx::throttle] + 0.05);
    // A climb beyond the engine's power is reported as out of bounds, not clipped.
    t.airspeed = 25.0;
    t.flight_path = 0.05;
    const auto steep = trim(m, t);
    CHECK(steep.status == TrimStatus::control_out_of_bounds);
    CHECK(steep.control[idx::throttle] > 1.0);
    CHECK(steep.residual_norm < 1e-6);
}

TEST_CASE("trimmed state flown open loop for 30 s stays near trim", "[dynamics][trim]")
{
    // Both models have a mildly unstable spiral (+0.053 and +0.089 1/s), so any residual grows
    // by e^(30 lambda) = 5x (AeroSim) / 15x (B&M); the bounds below allow for that and still
    // fail on a trim off by 1e-3 in any control.
    const auto m = make_aerosonde(2.0);
    const auto r = trim(m, TrimTarget{});
    REQUIRE(r);
    Aerosonde::State x = r.state;
    const double dt = 0.025;
    for (int k = 0; k < 1200; ++k) x = rk4_step(m, x, r.control, dt);
    const auto o = m.outputs(x, r.control);
    CHECK(o.airspeed == Approx(25.0).margin(0.01));
    CHECK(x[idx::z] == Approx(-1000.0).margin(0.1));
    CHECK(std::abs(x[idx::phi]) < 1e-3);
    CHECK(std::abs(x[idx::psi]) < 1e-3);
    CHECK(std::abs(x[idx::y]) < 0.1);
    CHECK(x[idx::x] == Approx(750.0).margin(0.5));
    CHECK(x[idx::omega] == Approx(r.state[idx::omega]).margin(0.1));

    // The same with the elevator off by 1e-3 rad drifts past the bounds: the test can fail.
    Aerosonde::Control bad = r.control;
    bad[idx::elevator] += 1e-3;
    Aerosonde::State xb = r.state;
    for (int k = 0; k < 1200; ++k) xb = rk4_step(m, xb, bad, dt);
    CHECK(std::abs(xb[idx::z] + 1000.0) > 0.1);
}
