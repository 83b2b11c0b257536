// Bad input: NaN/inf state or control elements, invalid parameters and trim
// targets throw mms::Error naming the element; out-of-bound controls are clamped (documented).
#include <catch2/catch.hpp>

#include <limits>
#include <string>

#include "dynamics/helpers.hpp"

using namespace mms::dynamics;

TEST_CASE("non-finite state or control elements are named", "[dynamics][bad_input]")
{
    const auto m = make_aerosonde(2.0);
    const auto r = trim(m, TrimTarget{});
    const char* names[13] = {"u", "v", "w", "p", "q", "r", "phi", "theta", "psi", "x", "y", "z", "omega_p"};
    for (int i = 0; i < 13; ++i) {
        for (double bad : {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity()}) {
            Aerosonde::State x = r.state;
            x[i] = bad;
            const std::string expect = "state[" + std::to_string(i) + "] (" + names[i] + ")";
            CHECK_THROWS_WITH(m.derivative(x, r.control), Catch::Contains(expect));
        }
    }
    for (int i = 0; i < 4; ++i) {
        Aerosonde::Control u = r.control;
        u[i] = -std::numeric_limits<double>::infinity();
        CHECK_THROWS_WITH(m.derivative(r.state, u), Catch::Contains("control[" + std::to_string(i) + "]"));
    }
    Aerosonde::State x = r.state;
    x[idx::theta] = mms::pi / 2;
    CHECK_THROWS_WITH(m.derivative(x, r.control), Catch::Contains("singularity"));
    // A NaN inside a rollout stops it with the same error (no silent NaN propagation).
    std::array<Aerosonde::State, 11> buf;
    auto nan_profile = [&](double t) {
        Aerosonde::Control u = r.control;
        if (t > 0.1) u[idx::throttle] = std::nan("");
        return u;
    };
    CHECK_THROWS_WITH(rollout(m, r.state, nan_profile, 0.025, 10, std::span(buf)), Catch::Contains("throttle"));
}

TEST_CASE("controls outside the bounds are clamped", "[dynamics][bad_input]")
{
    const auto m = make_aerosonde(2.0);
    const auto r = trim(m, TrimTarget{});
    Aerosonde::Control over = r.control, at = r.control;
    over[idx::elevator] = 0.9;
    at[idx::elevator] = 0.5;
    over[idx::throttle] = 1.7;
    at[idx::throttle] = 1.0;
    CHECK(m.derivative(r.state, over) == m.derivative(r.state, at));
    CHECK(m.derivative(r.state, over) != m.derivative_unclamped(r.state, over));
    CHECK(m.control_lower() == Aerosonde::Control(-0.5, -0.5, -0.5, 0.0));
    CHECK(m.control_upper() == Aerosonde::Control(0.5, 0.5, 0.5, 1.0));
}

TEST_CASE("invalid airframe and propulsion parameters throw", "[dynamics][bad_input]")
{
    auto expect_error = [](AirframeParams a, const char* what) {
        CHECK_THROWS_WITH(Aerosonde(a, PistonPropeller()), Catch::Contains(what));
    };
    AirframeParams a = aerosim_aerosonde_airframe();
    a.empty.mass = -8.5;
    expect_error(a, "empty.mass");
    a = aerosim_aerosonde_airframe();
    a.gross.jy = -1.0;
    expect_error(a, "jy");
    a = aerosim_aerosonde_airframe();
    a.gross.jxz = 2.0;
    expect_error(a, "positive definite");
    a = aerosim_aerosonde_airframe();
    a.aero.pitch_q = std::nan("");
    expect_error(a, "aero coefficient");
    a = aerosim_aerosonde_airframe();
    a.wing_area = 0.0;
    expect_error(a, "wing_area");
    CHECK_THROWS_WITH(aerosim_aerosonde_airframe(6.0), Catch::Contains("fuel"));
    CHECK_THROWS_WITH(aerosim_aerosonde_airframe(-0.1), Catch::Contains("fuel"));
    PistonPropellerParams p;
    p.rpm[3] = p.rpm[2];
    CHECK_THROWS_WITH(PistonPropeller(p), Catch::Contains("increase"));
    p = PistonPropellerParams{};
    p.prop_inertia = -0.002;
    CHECK_THROWS_WITH(PistonPropeller(p), Catch::Contains("prop_inertia"));
    QuasiSteadyMotorParams q;
    q.resistance = 0.0;
    CHECK_THROWS_WITH(QuasiSteadyMotor(q), Catch::Contains("resistance"));
    PointMassParams pm;
    pm.mass = -1;
    CHECK_THROWS_AS(PointMass(pm), mms::Error);
}

TEST_CASE("invalid trim targets and settings throw", "[dynamics][bad_input]")
{
    const auto m = make_aerosonde(2.0);
    TrimTarget t;
    t.airspeed = -25.0;
    CHECK_THROWS_WITH(trim(m, t), Catch::Contains("airspeed"));
    t = TrimTarget{};
    t.turn_radius = 0.0;
    CHECK_THROWS_WITH(trim(m, t), Catch::Contains("turn_radius"));
    t = TrimTarget{};
    t.turn_radius = 100.0;
    t.lateral = LateralTrim::wings_level;
    CHECK_THROWS_AS(trim(m, t), mms::Error);
    t = TrimTarget{};
    t.altitude = std::nan("");
    CHECK_THROWS_WITH(trim(m, t), Catch::Contains("altitude"));
    TrimSettings s;
    s.max_iterations = 0;
    CHECK_THROWS_AS(trim(m, TrimTarget{}, s), mms::Error);
    // A bounded but unsuccessful trim is a result, not an exception.
    s = TrimSettings{};
    s.max_iterations = 1;
    const auto r = trim(m, TrimTarget{}, s);
    CHECK_FALSE(r);
    CHECK(r.status == TrimStatus::max_iterations);
    CHECK(to_string(r.status) == "max_iterations");
}
