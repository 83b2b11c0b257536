// Mistake: a user integrator with only the zero-order-hold step(m, x, u, dt), used by
// integrate() (which steps under a time-varying profile). Expect: Integrator named.
// expect-concept: Integrator
#include "mms/dynamics/integrators.hpp"

struct Oscillator {
    using State = Eigen::Matrix<double, 2, 1>;
    using Control = Eigen::Matrix<double, 1, 1>;
    State derivative(const State& x, const Control& u) const { return {x[1], -x[0] + u[0]}; }
};

struct MyEuler {
    template <class M>
    typename M::State step(const M& m, const typename M::State& x, const typename M::Control& u, double dt) const
    {
        return x + dt * m.derivative(x, u);
    }
#ifdef MMS_CF_FIXED
    template <class M, class F>
    typename M::State step(const M& m, const typename M::State& x, double t, double dt, F&& u_of_t) const
    {
        return x + dt * m.derivative(x, u_of_t(t));
    }
#endif
};

void use()
{
    auto u = [](double) { return Oscillator::Control(0.0); };
    (void)mms::dynamics::integrate(Oscillator{}, Oscillator::State(1.0, 0.0), u, 0.01, 10, 0.0, MyEuler{});
}
