// Mistake: a model whose steepest descent min_climb_angle() takes the state (the planner asks the
// model's one limit). Before the optional capabilities were named, KA*, its A* heuristic and the
// verifier silently limited descent like climb. Expect: DescentLimit named.
// expect-concept: DescentLimit
#include "mms/planning/kinematic_astar.hpp"
#include "mms/planning/kinematic_model.hpp"

struct Model {
    mms::planning::KinematicModel inner{mms::planning::KinematicModelSettings{}};
    using State = mms::planning::KinematicModel::State;
    using Command = mms::planning::KinematicModel::Command;
    auto commands() const { return inner.commands(); }
    double step_time() const { return inner.step_time(); }
    State step(const State& s, const Command& c) const { return inner.step(s, c); }
    State propagate(const State& s, const Command& c, double t) const { return inner.propagate(s, c, t); }
    mms::Vec3 position(const State& s) const { return inner.position(s); }
    double heading(const State& s) const { return inner.heading(s); }
    double climb_angle(const State& s) const { return inner.climb_angle(s); }
    double speed(const State& s) const { return inner.speed(s); }
    double max_acceleration(const Command& c) const { return inner.max_acceleration(c); }
    double max_climb_angle() const { return inner.max_climb_angle(); }
#ifdef MMS_CF_FIXED
    double min_climb_angle() const { return -0.5 * inner.max_climb_angle(); }
#else
    double min_climb_angle(const State&) const { return -0.5 * inner.max_climb_angle(); }
#endif
};

void use(const mms::terrain::ElevationGrid& grid)
{
    mms::planning::KinematicAStar planner(Model{}, mms::planning::AStarCost{}, mms::planning::TerrainValidity(grid));
    (void)planner.plan(Model::State{}, mms::planning::GoalRegion{});
}
