// Mistake: a dynamics model with heap-sized (dynamic) State/Control. Expect: Dynamics named.
// expect-concept: Dynamics
#include "mms/dynamics/integrators.hpp"

struct Oscillator {
#ifdef MMS_CF_FIXED
    using State = Eigen::Matrix<double, 2, 1>;
    using Control = Eigen::Matrix<double, 1, 1>;
#else
    using State = Eigen::VectorXd;
    using Control = Eigen::VectorXd;
#endif
    State derivative(const State& x, const Control& u) const { return State(Eigen::Vector2d(x[1], -x[0] + u[0])); }
};

void use()
{
    auto u = [](double) { return Oscillator::Control(Eigen::Matrix<double, 1, 1>(0.0)); };
    (void)mms::dynamics::integrate(Oscillator{}, Oscillator::State(Eigen::Vector2d(1.0, 0.0)), u, 0.01, 10);
}
