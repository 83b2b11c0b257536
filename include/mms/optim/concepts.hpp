// mms/optim/concepts.hpp — the optimizer plug-in point: optim::BatchObjective and optim::Optimizer.
// The NMPC (paper section 5) hands its horizon cost to any Optimizer as a batch objective that
// scores a whole population at once, so rollouts can be vectorised or spread over threads.
#pragma once

#include <concepts>

#include <Eigen/Core>

#include "mms/optim/problem.hpp"

namespace mms::optim {

/// Scores a population: `f(population, costs)` with `population` n x m (one column per
/// individual) and `costs` of size m, written by f. Column j's cost must depend on column j
/// only (no hidden state across columns) so the result is independent of evaluation order and of
/// the number of threads. Prefer taking `Eigen::Ref<const Eigen::MatrixXd>`: a parameter of type
/// `const Eigen::MatrixXd&` still works but copies the population on every call.
template <class F>
concept BatchObjective =
    std::invocable<F&, Eigen::Ref<const Eigen::MatrixXd>, Eigen::Ref<Eigen::VectorXd>>;

/// Scores one point: `double f(x)` with x an n-vector (see make_batch_objective).
template <class F>
concept PointObjective = std::invocable<F&, const Eigen::VectorXd&> &&
                         std::convertible_to<std::invoke_result_t<F&, const Eigen::VectorXd&>, double>;

namespace detail {
/// The weakest batch objective: what Optimizer requires minimize() to accept.
struct BatchObjectiveArchetype {
    void operator()(Eigen::Ref<const Eigen::MatrixXd>, Eigen::Ref<Eigen::VectorXd>) {}
};
} // namespace detail

/// A box-bounded minimizer over a fixed-size decision vector:
/// `opt.minimize(batch_objective, bounds, warm_start, budget) -> OptimResult`.
/// Contract (checked by tests/optim's shared battery for every optimizer in mms):
///  - bad input (warm start of the wrong size or not finite, invalid budget) -> mms::Error;
///    an empty warm start means "none"; a warm start outside the box is clipped into it;
///  - result.x is inside the bounds and result.cost is the objective's value at result.x;
///  - NaN/inf costs are scored as worst and counted in result.nan_count;
///  - the run stays within budget.max_evaluations and says in result.status why it stopped;
///  - same inputs and seed -> bit-identical result.
template <class O>
concept Optimizer = requires(O& opt, detail::BatchObjectiveArchetype& f, const Bounds& bounds,
                             const Eigen::VectorXd& warm_start, const Budget& budget) {
    { opt.minimize(f, bounds, warm_start, budget) } -> std::same_as<OptimResult>;
};

} // namespace mms::optim
