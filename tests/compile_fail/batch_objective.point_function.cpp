// Mistake: a per-point cost double(x) handed straight to an optimizer, which scores whole
// populations. Expect: BatchObjective named (make_batch_objective is the fix).
// expect-concept: BatchObjective
#include "mms/optim/batch_objective.hpp"
#include "mms/optim/genetic_algorithm.hpp"

double cost(const Eigen::VectorXd& x) { return x.squaredNorm(); }

void use()
{
    const mms::optim::GeneticAlgorithm<> ga;
    const auto bounds = mms::optim::Bounds::uniform(2, -1.0, 1.0);
#ifdef MMS_CF_FIXED
    auto f = mms::optim::make_batch_objective(cost);
#else
    auto f = cost;
#endif
    (void)ga.minimize(f, bounds, Eigen::VectorXd(), mms::optim::Budget::evaluations(100));
}
