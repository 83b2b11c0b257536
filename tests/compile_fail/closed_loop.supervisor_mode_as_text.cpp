// Mistake: a supervisor whose mode column is a name (std::string mode() const), not an int or an
// enum. Before the optional capabilities were named, the loop silently logged mode 0. Expect:
// SupervisorMode named.
// expect-concept: SupervisorMode
#include "mms/control/l1_tecs.hpp"
#include "mms/mission/closed_loop.hpp"

struct PhaseSupervisor {
    template <class Context>
    void before_solve(Context& ctx)
    {
        climbing = ctx.flight.position_ned.z() > -900.0;
    }
#ifdef MMS_CF_FIXED
    int mode() const { return climbing ? 1 : 0; }
#else
    std::string mode() const { return climbing ? "climb" : "cruise"; }
#endif
    bool climbing = false;
};

void use(const mms::planning::Path& path)
{
    mms::control::L1Tecs<mms::dynamics::PistonPropeller> ctl{mms::dynamics::make_aerosonde()};
    mms::mission::ClosedLoop loop(mms::dynamics::make_aerosonde(), ctl, path, mms::mission::ClosedLoopSettings{},
                                  PhaseSupervisor{});
    (void)loop;
}
