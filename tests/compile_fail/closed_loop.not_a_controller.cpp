// Mistake: a controller without command_for_step (it only solves), flown in a ClosedLoop.
// Expect: ClosedLoopController named (with the member the loop needs).
// expect-concept: ClosedLoopController
#include "mms/control/l1_tecs.hpp"
#include "mms/mission/closed_loop.hpp"

struct SolveOnly {
    using Model = mms::dynamics::Aerosonde;
    using State = Model::State;
    using Control = Model::Control;
    mms::control::L1Tecs<mms::dynamics::PistonPropeller> inner{mms::dynamics::make_aerosonde()};
    Model& model() { return inner.model(); }
    const Model& model() const { return inner.model(); }
    const mms::control::Horizon& horizon() const { return inner.horizon(); }
    double dt() const { return inner.dt(); }
    int steps() const { return inner.steps(); }
    void reset(double t, const Control& u) { inner.reset(t, u); }
    const mms::control::L1TecsSolution& solve(double t, const State& x, const mms::guidance::ReferenceWindow& w)
    {
        return inner.solve(t, x, w);
    }
#ifdef MMS_CF_FIXED
    Control command_for_step(double t) const { return inner.command_for_step(t); }
#endif
};

void use(const mms::planning::Path& path)
{
    SolveOnly ctl;
    mms::mission::ClosedLoop loop(mms::dynamics::make_aerosonde(), ctl, path, mms::mission::ClosedLoopSettings{});
    (void)loop;
}
