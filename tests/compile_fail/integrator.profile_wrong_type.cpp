// Mistake: a control profile that returns a string-like value, not the model's Control.
// Expect: ControlProfile named.
// expect-concept: ControlProfile
#include "mms/dynamics/integrators.hpp"

struct Oscillator {
    using State = Eigen::Matrix<double, 2, 1>;
    using Control = Eigen::Matrix<double, 1, 1>;
    State derivative(const State& x, const Control& u) const { return {x[1], -x[0] + u[0]}; }
};

void use()
{
#ifdef MMS_CF_FIXED
    auto u = [](double) { return Oscillator::Control(0.0); };
#else
    auto u = [](double) { return "full throttle"; };
#endif
    (void)mms::dynamics::integrate(Oscillator{}, Oscillator::State(1.0, 0.0), u, 0.01, 10);
}
