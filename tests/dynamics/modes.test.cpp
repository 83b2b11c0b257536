// Linearisation and modes: central-difference A, B recover a known linear
// model; the AeroSim and B&M modes at 25 m/s match the independent calculation of docs/aerosonde.md
// §5.2 (every figure within 5 %; no difference above 5 % to explain).
#include <catch2/catch.hpp>

#include "dynamics/helpers.hpp"

using namespace mms::dynamics;
using mms::test::rel_diff;

namespace {
struct LinearModel {
    using State = Eigen::Matrix<double, 3, 1>;
    using Control = Eigen::Matrix<double, 2, 1>;
    Eigen::Matrix3d a;
    Eigen::Matrix<double, 3, 2> b;
    State derivative(const State& x, const Control& u) const { return a * x + b * u; }
};
static_assert(Dynamics<LinearModel> && !BoundedControls<LinearModel>);
} // namespace

TEST_CASE("linearize recovers A and B of a linear model", "[dynamics][linearize]")
{
    LinearModel m;
    m.a << -1, 2, 0.5, 0, -3, 1, 4, 0, -0.2;
    m.b << 1, 0, 0, 2, -1, 0.5;
    const auto lin = linearize(m, LinearModel::State(100, -3, 7), LinearModel::Control(0.2, -5));
    CHECK((lin.a - m.a).norm() < 1e-7);
    CHECK((lin.b - m.b).norm() < 1e-7);
}

TEST_CASE("linearize of the Aerosonde: A x predicts small perturbations", "[dynamics][linearize]")
{
    const auto m = make_aerosonde(2.0);
    const auto r = trim(m, TrimTarget{});
    REQUIRE(r);
    const auto lin = linearize(m, r.state, r.control);
    Aerosonde::State dx = Aerosonde::State::Zero();
    dx << 0.01, -0.02, 0.01, 0.001, -0.002, 0.001, 0.001, -0.001, 0.002, 0, 0, 0.5, 0.3;
    dx *= 0.1;
    // (Rudder perturbed away from zero: |CD_dr dr| has a kink there.)
    const Aerosonde::Control du = 0.1 * Aerosonde::Control(0.001, -0.001, -0.002, 0.003);
    const Aerosonde::State f0 = m.derivative(r.state, r.control);
    const Aerosonde::State f1 = m.derivative(r.state + dx, r.control + du);
    const Aerosonde::State pred = f0 + lin.a * dx + lin.b * du;
    CHECK((f1 - pred).norm() < 1e-3 * (f1 - f0).norm());
    // Elevator pitches the nose down (positive elevator = trailing edge down, Cm_de < 0).
    CHECK(lin.b(idx::q, idx::elevator) < 0.0);
    // AeroSim: positive aileron rolls left; positive rudder yaws left.
    CHECK(lin.b(idx::p, idx::aileron) < 0.0);
    CHECK(lin.b(idx::r, idx::rudder) < 0.0);
    CHECK(lin.b(idx::omega, idx::throttle) > 0.0);
}

TEST_CASE("AeroSim Aerosonde modes at 25 m/s, 1000 m, 2 kg fuel", "[dynamics][linearize]")
{
    const auto m = make_aerosonde(2.0);
    const auto r = trim(m, TrimTarget{});
    REQUIRE(r);
    const auto modes = aircraft_modes(linearize(m, r.state, r.control));
    REQUIRE(modes.short_period.found);
    REQUIRE(modes.phugoid.found);
    REQUIRE(modes.propeller.found);
    REQUIRE(modes.dutch_roll.found);
    REQUIRE(modes.roll.found);
    REQUIRE(modes.spiral.found);
    // docs/aerosonde.md §5.2: SP 11.4 rad/s, 0.45 (calc 11.38, 0.445); phugoid (with the
    // omega_p state) 0.53, 0.11 (calc 0.531 imag, 0.113); propeller -3.2 1/s (calc -3.22);
    // dutch roll 6.0, 0.21 (calc 5.96, 0.214); roll -19.9; spiral +0.053.
    CHECK(rel_diff(modes.short_period.natural_frequency, 11.38) < 0.05);
    CHECK(rel_diff(modes.short_period.damping, 0.445) < 0.05);
    CHECK(rel_diff(modes.phugoid.natural_frequency, 0.534) < 0.05);
    CHECK(rel_diff(modes.phugoid.damping, 0.113) < 0.05);
    CHECK(rel_diff(modes.propeller.eigenvalue.real(), -3.22) < 0.05);
    CHECK(rel_diff(modes.dutch_roll.natural_frequency, 5.96) < 0.05);
    CHECK(rel_diff(modes.dutch_roll.damping, 0.214) < 0.05);
    CHECK(rel_diff(modes.roll.eigenvalue.real(), -19.9) < 0.05);
    CHECK(modes.spiral.eigenvalue.real() > 0.0); // mildly unstable
    CHECK(rel_diff(modes.spiral.eigenvalue.real(), 0.053) < 0.05);
}

TEST_CASE("Beard & McLain 2nd-ed. modes at 25 m/s", "[dynamics][linearize]")
{
    const auto m = make_aerosonde_bm2();
    TrimTarget t;
    t.altitude = 0.0;
    const auto r = trim(m, t);
    REQUIRE(r);
    const auto modes = aircraft_modes(linearize(m, r.state, r.control));
    // calc (docs/aerosonde.md §5.2): SP 11.01 / 0.443; phugoid 0.500 / 0.210; DR 4.79 / 0.238;
    // roll -22.44; spiral +0.0894. The omega_p state relaxes at -1/tau = -20 1/s (decoupled).
    CHECK(rel_diff(modes.short_period.natural_frequency, 11.01) < 0.05);
    CHECK(rel_diff(modes.short_period.damping, 0.443) < 0.05);
    CHECK(rel_diff(modes.phugoid.natural_frequency, 0.500) < 0.05);
    CHECK(rel_diff(modes.phugoid.damping, 0.210) < 0.05);
    CHECK(rel_diff(modes.dutch_roll.natural_frequency, 4.79) < 0.05);
    CHECK(rel_diff(modes.dutch_roll.damping, 0.238) < 0.05);
    CHECK(rel_diff(modes.roll.eigenvalue.real(), -22.44) < 0.05);
    CHECK(rel_diff(modes.spiral.eigenvalue.real(), 0.0894) < 0.05);
    CHECK(modes.propeller.eigenvalue.real() == Approx(-20.0).epsilon(1e-6));
}
