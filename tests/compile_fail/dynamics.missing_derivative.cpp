// Mistake: a dynamics model whose derivative is misnamed, rolled out. Expect: Dynamics named.
// expect-concept: Dynamics
#include <array>

#include "mms/dynamics/integrators.hpp"

struct Oscillator {
    using State = Eigen::Matrix<double, 2, 1>;
    using Control = Eigen::Matrix<double, 1, 1>;
#ifdef MMS_CF_FIXED
    State derivative(const State& x, const Control& u) const { return {x[1], -x[0] + u[0]}; }
#else
    State f(const State& x, const Control& u) const { return {x[1], -x[0] + u[0]}; }
#endif
};

void use()
{
    std::array<Oscillator::State, 11> out;
    auto u = [](double) { return Oscillator::Control(0.0); };
    (void)mms::dynamics::rollout(Oscillator{}, Oscillator::State(1.0, 0.0), u, 0.01, 10, std::span(out));
}
