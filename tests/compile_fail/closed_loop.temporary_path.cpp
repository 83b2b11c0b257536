// Mistake: a temporary path handed to a ClosedLoop, which keeps a reference to it (it would dangle
// on the first run()).
// Expect: the static_assert saying the path must outlive the loop.
// expect-concept: outlive
#include "mms/control/l1_tecs.hpp"
#include "mms/mission/closed_loop.hpp"

inline mms::planning::Path make_path(const mms::planning::Path& p) { return p; }

void use_temporary(const mms::planning::Path& path)
{
    mms::control::L1Tecs<mms::dynamics::PistonPropeller> ctl{mms::dynamics::make_aerosonde()};
#ifdef MMS_CF_FIXED
    const mms::planning::Path& kept = path; // a path that outlives the loop
    mms::mission::ClosedLoop loop(mms::dynamics::make_aerosonde(), ctl, kept, mms::mission::ClosedLoopSettings{});
#else
    mms::mission::ClosedLoop loop(mms::dynamics::make_aerosonde(), ctl, make_path(path),
                                  mms::mission::ClosedLoopSettings{});
#endif
    (void)loop;
}
