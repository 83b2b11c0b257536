// The Dynamics concept and its optional capabilities: positive and negative static checks.
#include <catch2/catch.hpp>

#include "dynamics/helpers.hpp"

using namespace mms::dynamics;

namespace {
struct NoDerivative {
    using State = Eigen::Matrix<double, 2, 1>;
    using Control = Eigen::Matrix<double, 1, 1>;
};
struct DynamicState {
    using State = Eigen::VectorXd;
    using Control = Eigen::VectorXd;
    State derivative(const State& x, const Control&) const { return x; }
};
struct WrongReturn {
    using State = Eigen::Matrix<double, 2, 1>;
    using Control = Eigen::Matrix<double, 1, 1>;
    double derivative(const State&, const Control&) const { return 0.0; }
};
struct Oscillator { // x'' = -x + u: a user model in ten lines
    using State = Eigen::Matrix<double, 2, 1>;
    using Control = Eigen::Matrix<double, 1, 1>;
    State derivative(const State& x, const Control& u) const { return {x[1], -x[0] + u[0]}; }
};
} // namespace

static_assert(Dynamics<Aerosonde> && BoundedControls<Aerosonde> && BatchDynamics<Aerosonde>);
static_assert(Dynamics<AerosondeBM2> && BoundedControls<AerosondeBM2>);
static_assert(Dynamics<PointMass> && BoundedControls<PointMass> && !BatchDynamics<PointMass>);
static_assert(Dynamics<Oscillator> && !BoundedControls<Oscillator>);
static_assert(!Dynamics<NoDerivative>);
static_assert(!Dynamics<DynamicState>);
static_assert(!Dynamics<WrongReturn>);
static_assert(state_dim_v<Aerosonde> == 13 && control_dim_v<Aerosonde> == 4);
static_assert(Integrator<Rk4, Aerosonde> && Integrator<Euler, PointMass>);

TEST_CASE("a user model plugs into the integrators", "[dynamics][concepts]")
{
    const Oscillator m;
    Oscillator::State x(1.0, 0.0);
    const auto xf = integrate(m, x, [](double) { return Oscillator::Control(0.0); }, 0.01, 314);
    CHECK(xf[0] == Approx(std::cos(3.14)).margin(1e-9));
    CHECK(xf[1] == Approx(-std::sin(3.14)).margin(1e-9));
}
