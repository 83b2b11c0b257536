// Mistake: a model derived from the paper's kinematic model whose own steepest descent
// min_climb_angle() takes the state: it hides the base's, and the planner asks for the model's one
// limit. Before the optional capabilities were named, KA*, its A* heuristic and the verifier
// silently limited descent like climb. Expect: DescentLimit named.
// expect-concept: DescentLimit
#include "mms/planning/kinematic_astar.hpp"
#include "mms/planning/kinematic_model.hpp"

struct GentleDescent : mms::planning::KinematicModel {
#ifdef MMS_CF_FIXED
    double min_climb_angle() const { return -0.5 * max_climb_angle(); }
#else
    double min_climb_angle(const State&) const { return -0.5 * max_climb_angle(); }
#endif
};

void use(const mms::terrain::ElevationGrid& grid)
{
    const GentleDescent model;
    mms::planning::KinematicAStar planner(model, mms::planning::AStarCost{}, mms::planning::TerrainValidity(grid));
    (void)planner.plan(GentleDescent::State{}, mms::planning::GoalRegion{});
}
