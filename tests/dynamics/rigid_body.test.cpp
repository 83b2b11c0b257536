// Free-body sanity of the 6-DOF equations: zero forces keep the velocity,
// torque-free rotation about a principal axis keeps |omega|, a tumbling body conserves kinetic
// energy and |angular momentum|, and the Euler-angle and position kinematics match the DCM.
#include <catch2/catch.hpp>

#include "dynamics/helpers.hpp"

using namespace mms::dynamics;
using mms::test::free_body;

namespace {
Eigen::Matrix3d inertia(const MassProperties& m)
{
    Eigen::Matrix3d j;
    j << m.jx, 0, -m.jxz, 0, m.jy, 0, -m.jxz, 0, m.jz;
    return j;
}
Aerosonde::State rest_state()
{
    Aerosonde::State x = Aerosonde::State::Zero();
    x[idx::z] = -1000.0;
    x[idx::omega] = 500.0;
    return x;
}
} // namespace

TEST_CASE("zero forces: constant velocity, linear position", "[dynamics][rigid_body]")
{
    const auto m = free_body(0.8244, 1.135, 1.759, 0.1204);
    Aerosonde::State x = rest_state();
    x[idx::u] = 20.0;
    x[idx::v] = -3.0;
    x[idx::w] = 1.5;
    x[idx::phi] = 0.2;
    x[idx::theta] = -0.1;
    x[idx::psi] = 1.0;
    const Aerosonde::Control u(0.1, -0.2, 0.05, 0.5);
    const auto xd = m.derivative(x, u);
    CHECK(xd.head<9>().norm() == Approx(0.0).margin(1e-12));
    CHECK(xd[idx::omega] == Approx(0.0).margin(1e-12));
    const Eigen::Vector3d ned_vel = mms::ned_from_body(0.2, -0.1, 1.0) * Eigen::Vector3d(20.0, -3.0, 1.5);
    CHECK((xd.segment<3>(idx::x) - ned_vel).norm() < 1e-12);
    // 10 s of RK4: position moves by velocity * t exactly.
    const auto x10 = integrate(m, x, [&](double) { return u; }, 0.05, 200);
    CHECK((x10.segment<3>(idx::x) - (x.segment<3>(idx::x) + 10.0 * ned_vel)).norm() < 1e-9);
    CHECK((x10.head<3>() - x.head<3>()).norm() < 1e-12);
}

TEST_CASE("torque-free rotation about a principal axis keeps |omega| (Jxz = 0)", "[dynamics][rigid_body]")
{
    const Aerosonde::Control u(0, 0, 0, 0.5);
    for (int axis = 0; axis < 3; ++axis) {
        const auto m = free_body(0.8, 1.1, 1.7, 0.0);
        Aerosonde::State x = rest_state();
        x[idx::p + axis] = 0.7;
        const auto x1 = integrate(m, x, [&](double) { return u; }, 0.01, 500);
        CHECK(x1.segment<3>(idx::p).norm() == Approx(0.7).epsilon(1e-12));
        CHECK(x1[idx::p + axis] == Approx(0.7).epsilon(1e-12));
    }
    // With a product of inertia, x is no longer principal: q_dot = -Jxz p^2 / Jy.
    const auto mc = free_body(0.8, 1.1, 1.7, 0.12);
    Aerosonde::State x = rest_state();
    x[idx::p] = 0.7;
    const auto xd = mc.derivative(x, u);
    CHECK(xd[idx::q] == Approx(-0.12 * 0.49 / 1.1).epsilon(1e-12));
}

TEST_CASE("tumbling free body conserves kinetic energy and |H|", "[dynamics][rigid_body]")
{
    const auto m = free_body(0.8244, 1.135, 1.759, 0.1204);
    const Eigen::Matrix3d j = inertia(m.mass_properties());
    Aerosonde::State x = rest_state();
    x.segment<3>(idx::p) << 1.0, -0.6, 0.8;
    const Eigen::Vector3d w0 = x.segment<3>(idx::p);
    const double e0 = 0.5 * w0.dot(j * w0), h0 = (j * w0).norm();
    const Aerosonde::Control u(0, 0, 0, 0.5);
    const auto x1 = integrate(m, x, [&](double) { return u; }, 0.005, 2000);
    const Eigen::Vector3d w1 = x1.segment<3>(idx::p);
    CHECK((w1 - w0).norm() > 0.05); // it does tumble
    CHECK(0.5 * w1.dot(j * w1) == Approx(e0).epsilon(1e-9));
    CHECK((j * w1).norm() == Approx(h0).epsilon(1e-9));
}

TEST_CASE("Euler-angle rates reproduce dR/dt = R [omega]x, position rate = R v", "[dynamics][rigid_body]")
{
    const auto m = free_body(0.8244, 1.135, 1.759, 0.1204);
    mms::Rng rng(5);
    for (int trial = 0; trial < 50; ++trial) {
        Aerosonde::State x = rest_state();
        for (int i = 0; i < 3; ++i) x[i] = rng.uniform(-20, 20);
        for (int i = 3; i < 6; ++i) x[i] = rng.uniform(-1.5, 1.5);
        x[idx::phi] = rng.uniform(-3, 3);
        x[idx::theta] = rng.uniform(-1.4, 1.4);
        x[idx::psi] = rng.uniform(-3, 3);
        const auto xd = m.derivative(x, Aerosonde::Control(0, 0, 0, 0.5));
        const double h = 1e-6;
        const Eigen::Vector3d e = x.segment<3>(idx::phi), ed = xd.segment<3>(idx::phi);
        const Eigen::Vector3d ep = e + h * ed, em = e - h * ed;
        const Eigen::Matrix3d rdot =
            (mms::ned_from_body(ep[0], ep[1], ep[2]) - mms::ned_from_body(em[0], em[1], em[2])) / (2 * h);
        const Eigen::Matrix3d r = mms::ned_from_body(e[0], e[1], e[2]);
        Eigen::Matrix3d wx;
        wx << 0, -x[idx::r], x[idx::q], x[idx::r], 0, -x[idx::p], -x[idx::q], x[idx::p], 0;
        CHECK((rdot - r * wx).norm() < 1e-6 * (1.0 + ed.norm()));
        CHECK((xd.segment<3>(idx::x) - r * x.head<3>()).norm() < 1e-10);
    }
}

TEST_CASE("Euler-angle attitude integrated agrees with a quaternion integrated from the same rates",
          "[dynamics][rigid_body]")
{
    const auto m = free_body(0.8244, 1.135, 1.759, 0.1204);
    Aerosonde::State x = rest_state();
    x.segment<3>(idx::p) << 0.5, 0.3, -0.4;
    x[idx::theta] = 0.2;
    const Aerosonde::Control u(0, 0, 0, 0.5);
    Eigen::Quaterniond quat(mms::ned_from_body(0.0, 0.2, 0.0));
    const double dt = 0.001;
    for (int k = 0; k < 3000; ++k) {
        const Eigen::Vector3d w0 = x.segment<3>(idx::p);
        x = rk4_step(m, x, u, dt);
        const Eigen::Vector3d wm = 0.5 * (w0 + x.segment<3>(idx::p).eval());
        // Exact exponential of the midpoint body rate (2nd order in dt overall).
        quat = (quat * Eigen::Quaterniond(Eigen::AngleAxisd(wm.norm() * dt, wm.normalized()))).normalized();
    }
    const Eigen::Matrix3d re = mms::ned_from_body(x[idx::phi], x[idx::theta], x[idx::psi]);
    CHECK((re - quat.toRotationMatrix()).norm() < 1e-5);
}
