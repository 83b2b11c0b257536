// FixedWing::derivative_batch (the structure-of-arrays lanes path) against the scalar derivative:
// 1e-12 relative on random states/controls across and beyond the envelope (clamped controls,
// saturated air data, the sigmoid stall model, stability/wind force axes, steady wind and gusts, lane
// tails), along a full 40-step RK4 rollout, the vectorised elementary functions against libm,
// and the scalar path's input checks (NaN, Euler singularity -> mms::Error) kept.
#include <catch2/catch.hpp>

#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "dynamics/helpers.hpp"
#include "mms/dynamics/batch_math.hpp"

using namespace mms::dynamics;
using mms::Vec3;

namespace {
// |a - b| <= tol * max(|b|, scale): relative, with an absolute floor where the scalar value is
// a cancellation residue of terms of size `scale` (e.g. a moment balance near zero).
bool close(double a, double b, double tol, double scale)
{
    return std::abs(a - b) <= tol * std::max(std::abs(b), scale);
}

template <class M>
void random_batch(std::mt19937_64& rng, const M& m, typename M::StateBatch& x, typename M::ControlBatch& u)
{
    std::uniform_real_distribution<double> U(-1.0, 1.0);
    for (Eigen::Index k = 0; k < x.cols(); ++k) {
        x(idx::u, k) = 23.0 + 15.0 * U(rng); // 8..38 m/s: below va_min and up the envelope
        x(idx::v, k) = 6.0 * U(rng);
        x(idx::w, k) = 8.0 * U(rng); // alpha up to ~45 deg: the stall region
        for (int i = idx::p; i <= idx::r; ++i) x(i, k) = 1.5 * U(rng);
        x(idx::phi, k) = 1.2 * U(rng);
        x(idx::theta, k) = 0.8 * U(rng);
        x(idx::psi, k) = 7.0 * U(rng); // several turns: the quadrant reduction
        x(idx::x, k) = 1e4 * U(rng);
        x(idx::y, k) = 1e4 * U(rng);
        x(idx::z, k) = -(1500.0 + 1200.0 * U(rng)); // the ISA table over 300..2700 m
        x(idx::omega, k) = 600.0 + 400.0 * U(rng);
        for (int i = 0; i < 4; ++i) // 30 % beyond the bounds on either side: clamping
            u(i, k) = m.control_lower()[i] + (m.control_upper()[i] - m.control_lower()[i]) * (0.5 + 0.8 * U(rng));
    }
}

template <class M>
void check_batch_equals_scalar(const M& m, Eigen::Index n, unsigned seed)
{
    std::mt19937_64 rng(seed);
    typename M::StateBatch x(13, n), xd(13, n);
    typename M::ControlBatch u(4, n);
    random_batch(rng, m, x, u);
    m.derivative_batch(x, u, xd);
    for (Eigen::Index k = 0; k < n; ++k) {
        const typename M::State ref = m.derivative(typename M::State(x.col(k)), typename M::Control(u.col(k)));
        const double scale = ref.cwiseAbs().maxCoeff() * 1e-3;
        for (int i = 0; i < 13; ++i) {
            INFO("column " << k << " of " << n << ", element " << i << ": batch " << xd(i, k) << " scalar " << ref[i]);
            CHECK(close(xd(i, k), ref[i], 1e-12, i >= idx::p && i <= idx::r ? scale * 1e-3 : 1e-300));
        }
    }
}
} // namespace

TEST_CASE("lanes: sincos and atan2 match libm to a few ulp", "[dynamics][batch]")
{
    std::mt19937_64 rng(7);
    std::uniform_real_distribution<double> U(-1.0, 1.0);
    lanes::Lane x, y, s, c, a;
    double worst = 0.0;
    for (int rep = 0; rep < 2000; ++rep) {
        const double range = rep < 1000 ? 4.0 : 2000.0;
        for (int k = 0; k < lanes::width; ++k) {
            x[k] = range * U(rng);
            y[k] = (rep % 3 == 0 ? 1e-3 : 50.0) * U(rng);
        }
        x[0] = rep == 0 ? 0.0 : x[0];
        lanes::sincos(x, s, c);
        lanes::atan2(y, x, a);
        for (int k = 0; k < lanes::width; ++k) {
            worst = std::max(worst, std::abs(s[k] - std::sin(x[k])) / std::max(std::abs(std::sin(x[k])), 1e-300));
            worst = std::max(worst, std::abs(c[k] - std::cos(x[k])) / std::max(std::abs(std::cos(x[k])), 1e-300));
            const double at = std::atan2(y[k], x[k]);
            if (at != 0.0) worst = std::max(worst, std::abs(a[k] - at) / std::abs(at));
        }
    }
    // Near a multiple of pi/2 the reduced argument loses ~|x| * 2^-53 absolute: relative 1e-12 holds
    // for |x| <= 2000 except within 1e-4 of the zeros; none of the samples comes that close.
    CHECK(worst < 1e-13);
    for (double v : {0.0, 1.0, -1.0, 1e-300}) { // atan2 axes and diagonals
        for (int k = 0; k < lanes::width; ++k) y[k] = v, x[k] = (k % 2 ? -1.0 : 1.0) * (k < 4 ? 1.0 : 1e-5);
        lanes::atan2(y, x, a);
        for (int k = 0; k < lanes::width; ++k) CHECK(close(a[k], std::atan2(y[k], x[k]), 1e-14, 1e-300));
    }
}

TEST_CASE("derivative_batch equals derivative to 1e-12 (AeroSim Aerosonde, ISA, still air and wind)",
          "[dynamics][batch]")
{
    Aerosonde m = make_aerosonde(2.0);
    for (Eigen::Index n : {1, 7, 8, 9, 48}) check_batch_equals_scalar(m, n, 11u + static_cast<unsigned>(n));
    m.set_wind(Wind{Vec3(6.0, -4.0, 1.0), Vec3(1.5, -0.7, 0.4)});
    check_batch_equals_scalar(m, 48, 5u);
}

TEST_CASE("derivative_batch equals derivative: sigmoid stall, alpha/beta saturation, stability axes, B&M motor",
          "[dynamics][batch]")
{
    AerosondeBM2 bm = make_aerosonde_bm2();
    check_batch_equals_scalar(bm, 48, 21u);
    AirframeParams a = aerosim_aerosonde_airframe(2.0);
    a.lift_model = LiftModel::sigmoid_stall;
    a.alpha_min = -0.2, a.alpha_max = 0.3, a.beta_min = -0.15, a.beta_max = 0.15;
    a.drag_polar = DragPolar::alpha_lift;
    a.signed_control_drag = true;
    a.force_axes = ForceAxes::stability;
    Aerosonde m(a, PistonPropeller(), Environment{Atmosphere::isa(), Wind{Vec3(-3.0, 5.0, 0.0), Vec3::Zero()}});
    check_batch_equals_scalar(m, 48, 22u);
}

TEST_CASE("derivative_batch equals derivative: airspeed saturated at both ends", "[dynamics][batch]")
{
    // The random states fly 8..38 m/s: va_min = 15 and va_max = 30 put lanes past both limits, where
    // the lanes take 0.5 / sat(V_a) as the clamp of 1 / V_a between 1 / va_max and 1 / va_min.
    AirframeParams a = aerosim_aerosonde_airframe(2.0);
    a.va_min = 15.0, a.va_max = 30.0;
    for (Eigen::Index n : {8, 48}) check_batch_equals_scalar(Aerosonde(a, PistonPropeller()), n, 41u);
}

TEST_CASE(
    "derivative_batch equals derivative: every eval_lanes instantiation, constant density, a user propulsion policy",
    "[dynamics][batch]")
{
    // The force axes and the alpha_dot loop select the instantiation; each with both drag forms.
    for (bool wind : {true, false})
        for (bool alphadot : {true, false})
            for (bool signed_drag : {false, true}) {
                AirframeParams a = aerosim_aerosonde_airframe(2.0);
                a.force_axes = wind ? ForceAxes::wind : ForceAxes::stability;
                if (!alphadot) a.aero.lift_alphadot = 0.0, a.aero.pitch_alphadot = 0.0;
                if (alphadot && a.aero.lift_alphadot == 0.0) a.aero.lift_alphadot = 1.5, a.aero.pitch_alphadot = -4.0;
                a.signed_control_drag = signed_drag;
                INFO("wind axes " << wind << ", alpha_dot " << alphadot << ", signed drag " << signed_drag);
                check_batch_equals_scalar(Aerosonde(a, PistonPropeller()), 17, 31u);
            }
    const Aerosonde rho_const(aerosim_aerosonde_airframe(2.0), PistonPropeller(),
                              Environment{Atmosphere::constant_density(1.1), Wind{}});
    check_batch_equals_scalar(rho_const, 24, 32u);
    // A propulsion policy without evaluate_lanes goes through its scalar evaluate() per lane.
    struct FixedThrust {
        PropulsionForces evaluate(double va, double omega, double throttle, const AirState& air) const noexcept
        {
            PropulsionForces f;
            f.thrust = 40.0 * throttle * air.density / 1.225 - 0.05 * va;
            f.omega_dot = -omega;
            return f;
        }
        void validate() const {}
    };
    const FixedWing<FixedThrust> user(aerosim_aerosonde_airframe(2.0), FixedThrust{});
    check_batch_equals_scalar(user, 16, 33u);
}

TEST_CASE("air_data_batch equals control::flight_sample's air data and NED velocity", "[dynamics][batch]")
{
    Aerosonde m = make_aerosonde(2.0);
    m.set_wind(Wind{Vec3(6.0, -4.0, 1.0), Vec3(1.5, -0.7, 0.4)});
    std::mt19937_64 rng(41);
    Aerosonde::StateBatch x(13, 21);
    Aerosonde::ControlBatch u(4, 21);
    random_batch(rng, m, x, u);
    Aerosonde::AirDataBatch air(Aerosonde::air_row::count, 21);
    m.air_data_batch(x, air);
    for (Eigen::Index k = 0; k < x.cols(); ++k) {
        const Aerosonde::State xs = x.col(k);
        const Eigen::Matrix3d r = mms::ned_from_body(xs[idx::phi], xs[idx::theta], xs[idx::psi]);
        const Vec3 vb(xs[idx::u], xs[idx::v], xs[idx::w]);
        const Vec3 vn = r * vb;
        const Vec3 va = vb - r.transpose() * m.environment().wind.steady_ned - m.environment().wind.gust_body;
        using row = Aerosonde::air_row;
        for (int i = 0; i < 3; ++i) CHECK(close(air(row::vn + i, k), vn[i], 1e-12, vn.norm() * 1e-3));
        CHECK(close(air(row::airspeed, k), va.norm(), 1e-12, 1e-300));
        CHECK(close(air(row::alpha, k), std::atan2(va.z(), va.x()), 1e-12, 1e-12));
        CHECK(close(air(row::beta, k), std::asin(va.y() / va.norm()), 1e-12, 1e-12));
        CHECK(close(air(row::course, k), std::atan2(vn.y(), vn.x()), 1e-12, 1e-12));
        CHECK(close(air(row::climb, k), std::atan2(-vn.z(), std::hypot(vn.x(), vn.y())), 1e-12, 1e-12));
        CHECK(close(air(row::sin_phi, k), std::sin(xs[idx::phi]), 1e-15, 1e-16));
        CHECK(close(air(row::cos_phi, k), std::cos(xs[idx::phi]), 1e-15, 1e-16));
        CHECK(close(air(row::cos_theta, k), std::cos(xs[idx::theta]), 1e-15, 1e-16));
    }
}

TEST_CASE("Rk4Batch over derivative_batch follows the scalar RK4 over a 40-step rollout to 1e-12", "[dynamics][batch]")
{
    const Aerosonde m = make_aerosonde(2.0);
    const auto tr = trim(m, TrimTarget{});
    REQUIRE(static_cast<bool>(tr));
    constexpr Eigen::Index n = 48;
    Aerosonde::StateBatch xb(13, n);
    Aerosonde::ControlBatch ub(4, n);
    std::mt19937_64 rng(3);
    std::uniform_real_distribution<double> U(-1.0, 1.0);
    std::vector<Aerosonde::State> xs(n);
    for (Eigen::Index k = 0; k < n; ++k) {
        xs[static_cast<std::size_t>(k)] = tr.state;
        xb.col(k) = tr.state;
    }
    Rk4Batch<Aerosonde> rk(n);
    const double dt = 0.025;
    double worst = 0.0;
    for (int step = 0; step < 40; ++step) {
        for (Eigen::Index k = 0; k < n; ++k) // a different ramp per candidate, some saturating
            for (int i = 0; i < 4; ++i) ub(i, k) = tr.control[i] + (i == 3 ? 0.6 : 0.25) * step / 40.0 * U(rng);
        rk.step(m, xb, ub, dt);
        for (Eigen::Index k = 0; k < n; ++k) {
            auto& x = xs[static_cast<std::size_t>(k)];
            x = Rk4{}.step(m, x, Aerosonde::Control(ub.col(k)), dt);
            for (int i = 0; i < 13; ++i)
                worst = std::max(worst, std::abs(xb(i, k) - x[i]) / std::max(std::abs(x[i]), 1.0));
        }
    }
    CHECK(worst < 1e-12);
}

TEST_CASE("derivative_batch keeps the scalar checks: NaN and the Euler singularity throw mms::Error",
          "[dynamics][batch]")
{
    const Aerosonde m = make_aerosonde(2.0);
    const auto tr = trim(m, TrimTarget{});
    Aerosonde::StateBatch x(13, 12), xd(13, 12);
    Aerosonde::ControlBatch u(4, 12);
    for (Eigen::Index k = 0; k < 12; ++k) x.col(k) = tr.state, u.col(k) = tr.control;
    REQUIRE_NOTHROW(m.derivative_batch(x, u, xd));
    x(idx::q, 10) = std::nan("");
    CHECK_THROWS_WITH(m.derivative_batch(x, u, xd), Catch::Contains("state[4] (q) must be finite"));
    x(idx::q, 10) = 0.0;
    u(idx::throttle, 3) = std::numeric_limits<double>::infinity();
    CHECK_THROWS_WITH(m.derivative_batch(x, u, xd), Catch::Contains("control[3] (throttle) must be finite"));
    u(idx::throttle, 3) = tr.control[idx::throttle];
    x(idx::theta, 9) = 0.5 * mms::pi;
    CHECK_THROWS_WITH(m.derivative_batch(x, u, xd), Catch::Contains("Euler-angle singularity"));
    x(idx::theta, 9) = 0.5 * mms::pi - 1e-5; // near but clear of it: both paths evaluate
    m.derivative_batch(x, u, xd);
    const Aerosonde::State ref = m.derivative(Aerosonde::State(x.col(9)), Aerosonde::Control(u.col(9)));
    // At trim omega_dot is the residue of the engine and propeller torques (5e-14 rad/s^2 where
    // either alone gives hundreds): its last bits follow each path's FMA contraction under
    // -march=native, so the floor is absolute: 1e-9 x 1e-3 of the largest rate (2.5e-11 here).
    const double floor = 1e-3 * ref.cwiseAbs().maxCoeff();
    for (int i = 0; i < 13; ++i) {
        INFO("element " << i << ": batch " << xd(i, 9) << " scalar " << ref[i]);
        CHECK(close(xd(i, 9), ref[i], 1e-9, floor));
    }
    Aerosonde::StateBatch wrong(13, 11);
    CHECK_THROWS_AS(m.derivative_batch(x, u, wrong), mms::Error);
}

TEST_CASE("Rk4Batch through rk4_step_batch throws where the scalar RK4 throws: NaN input, a stage that overflows",
          "[dynamics][batch]")
{
    const Aerosonde m = make_aerosonde(2.0);
    const auto tr = trim(m, TrimTarget{});
    Aerosonde::StateBatch x(13, 12);
    Aerosonde::ControlBatch u(4, 12);
    for (Eigen::Index k = 0; k < 12; ++k) x.col(k) = tr.state, u.col(k) = tr.control;
    Rk4Batch<Aerosonde> rk(12);
    x(idx::r, 5) = std::nan("");
    CHECK_THROWS_WITH(rk.step(m, x, u, 0.025), Catch::Contains("state[5] (r) must be finite"));
    x(idx::r, 5) = 0.0;
    // Infinities too (the batch test is a sum of x * 0, NaN for either), in the state and in the
    // controls, and through derivative_batch as well.
    x(idx::v, 7) = std::numeric_limits<double>::infinity();
    CHECK_THROWS_WITH(rk.step(m, x, u, 0.025), Catch::Contains("state[1] (v) must be finite"));
    Aerosonde::StateBatch xdot(13, 12);
    CHECK_THROWS_WITH(m.derivative_batch(x, u, xdot), Catch::Contains("state[1] (v) must be finite"));
    x(idx::v, 7) = tr.state[idx::v];
    u(2, 3) = -std::numeric_limits<double>::infinity();
    CHECK_THROWS_WITH(rk.step(m, x, u, 0.025), Catch::Contains("control[2]"));
    CHECK_THROWS_WITH(m.derivative_batch(x, u, xdot), Catch::Contains("control[2]"));
    u(2, 3) = tr.control[2];
    CHECK_NOTHROW(rk.step(m, x, u, 0.025));
    for (Eigen::Index k = 0; k < 12; ++k) x.col(k) = tr.state;
    // A finite state whose first stage overflows (V_a^2 = inf): the second stage's state is not
    // finite, which derivative() rejects, so both paths throw.
    x(idx::u, 11) = 1e160;
    CHECK_THROWS_AS(Rk4{}.step(m, Aerosonde::State(x.col(11)), Aerosonde::Control(u.col(11)), 0.025), mms::Error);
    CHECK_THROWS_WITH(rk.step(m, x, u, 0.025), Catch::Contains("must be finite"));
    x(idx::u, 11) = tr.state[idx::u];
    x(idx::theta, 2) = 0.5 * mms::pi; // the singularity, in a block's first lane
    CHECK_THROWS_WITH(rk.step(m, x, u, 0.025), Catch::Contains("Euler-angle singularity"));
}
