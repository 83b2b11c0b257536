// The 3-DOF point mass (the second Dynamics plug-in): a banked level turn at n = 1/cos(mu)
// follows the closed-form circle R = V^2 / (g tan mu); thrust = drag holds the speed.
#include <catch2/catch.hpp>

#include "dynamics/helpers.hpp"

using namespace mms::dynamics;

TEST_CASE("point mass: level coordinated turn is the closed-form circle", "[dynamics][point_mass]")
{
    PointMassParams p;
    p.max_thrust = 1e3; // enough to hold the speed; throttle set to balance drag below
    const PointMass m(p, Atmosphere::constant_density(1.225));
    const double v = 22.0, mu = 0.5, n = 1.0 / std::cos(mu);
    const double qs = 0.5 * 1.225 * v * v * p.wing_area;
    const double cl = n * p.mass * p.gravity / qs;
    const double drag = qs * (p.drag_zero + p.induced_drag * cl * cl);
    const PointMass::Control u(mu, n, drag / p.max_thrust);
    PointMass::State x;
    x << 0, 0, -300, v, 0, 0;
    const auto xd = m.derivative(x, u);
    CHECK(xd[3] == Approx(0.0).margin(1e-12));
    CHECK(xd[5] == Approx(0.0).margin(1e-12));
    const double radius = v * v / (p.gravity * std::tan(mu));
    const double t_end = 20.0;
    const auto xf = integrate(m, x, [&](double) { return u; }, 0.02, 1000);
    const double ang = v / radius * t_end;
    CHECK(xf[0] == Approx(radius * std::sin(ang)).margin(1e-6));
    CHECK(xf[1] == Approx(radius * (1 - std::cos(ang))).margin(1e-6));
    CHECK(xf[2] == Approx(-300.0).margin(1e-9));
    CHECK(xf[4] == Approx(ang).epsilon(1e-10));
}

TEST_CASE("point mass: climb, speed and bounds", "[dynamics][point_mass]")
{
    const PointMass m;
    PointMass::State x;
    x << 0, 0, -100, 20, 0, 0.1;
    const auto xd = m.derivative(x, PointMass::Control(0, 1, 0.5));
    CHECK(xd[2] == Approx(-20 * std::sin(0.1)));
    CHECK(xd[5] == Approx(9.81 / 20 * (1 - std::cos(0.1)))); // n = 1 > cos(gamma): the path curves up
    // Out-of-bounds commands are clamped to the bounds.
    CHECK(m.derivative(x, PointMass::Control(5, 9, 2)) == m.derivative(x, m.control_upper()));
    x[3] = 0.0;
    CHECK_THROWS_WITH(m.derivative(x, PointMass::Control(0, 1, 0.5)), Catch::Contains("V"));
    x[3] = 20.0;
    x[5] = 2.0;
    CHECK_THROWS_AS(m.derivative(x, PointMass::Control(0, 1, 0.5)), mms::Error);
}
