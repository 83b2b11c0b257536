// mms/optim/adapters/pagmo.hpp — any pagmo2 algorithm (sga, cmaes, pso, de, ...) as an
// mms::optim::Optimizer, so the NMPC (paper section 5) can search its horizon with it and the
// benchmarks can compare it with mms's own GA. Needs pagmo2 (Debian libpagmo-dev): link
// Pagmo::pagmo. Not included by mms/optim.hpp. Under AddressSanitizer define
// EIGEN_MALLOC_ALREADY_ALIGNED=1 in the program too: libpagmo carries its own copies of Eigen's
// allocation functions, and mixed copies give a bad-free (see cmake/mms_helpers.cmake).
#pragma once

#include <cstdint>
#include <limits>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include <Eigen/Core>
#include <pagmo/algorithm.hpp>
#include <pagmo/population.hpp>
#include <pagmo/problem.hpp>
#include <pagmo/types.hpp>

#include "mms/core/error.hpp"
#include "mms/optim/concepts.hpp"
#include "mms/optim/evaluator.hpp"
#include "mms/optim/problem.hpp"

namespace mms::optim {

struct PagmoSettings {
    std::size_t population = 48;
    std::uint64_t seed = 0; ///< seeds pagmo's initial population (the algorithm has its own seed)
};

namespace detail {
// pagmo's user-defined problem: scores one decision vector through the mms Evaluator (budget,
// NaN screening, best point). pagmo copies the UDP, so the state is shared by pointer.
template <class Eval>
struct PagmoProblem {
    Eval* eval = nullptr;
    Eigen::MatrixXd* scratch = nullptr;
    Eigen::VectorXd* cost = nullptr;
    pagmo::vector_double lower, upper;

    pagmo::vector_double fitness(const pagmo::vector_double& dv) const
    {
        for (std::size_t i = 0; i < dv.size(); ++i) (*scratch)(static_cast<Eigen::Index>(i), 0) = dv[i];
        eval->evaluate(*scratch, *cost);
        const double c = (*cost)[0];
        // pagmo's algorithms mishandle inf: the worst finite value stands for "worst".
        return {std::isfinite(c) ? c : std::numeric_limits<double>::max()};
    }
    std::pair<pagmo::vector_double, pagmo::vector_double> get_bounds() const { return {lower, upper}; }
    std::string get_name() const { return "mms batch objective"; }
};
} // namespace detail

/// Runs a pagmo algorithm one `evolve` call per generation (construct the algorithm with gen = 1
/// and, for cmaes / pso, memory = true, so successive calls continue the same run). Generation 0
/// is a pagmo population of `population` individuals, the warm start being one of them. The
/// budget is checked between generations; evaluations beyond max_evaluations are not passed to
/// the objective (pagmo sees the worst value instead). A generation that evaluates nothing (the
/// algorithm's own stopping test) ends the run with status converged. The algorithm is copied per call, so each
/// minimize() starts from the same state: same seeds, same result.
class PagmoOptimizer {
public:
    /// `algorithm`: a pagmo::algorithm or any pagmo user-defined algorithm (pagmo::sga{...}).
    template <class Algorithm>
    explicit PagmoOptimizer(Algorithm algorithm, PagmoSettings settings = {})
        : algorithm_(std::move(algorithm)), settings_(settings)
    {
        MMS_CHECK(settings_.population >= 1, "PagmoOptimizer: population must be >= 1");
    }

    [[nodiscard]] const pagmo::algorithm& algorithm() const noexcept { return algorithm_; }

    template <class F>
        requires BatchObjective<std::remove_reference_t<F>>
    OptimResult minimize(F&& objective, const Bounds& bounds, const Eigen::VectorXd& warm_start,
                         const Budget& budget) const
    {
        using Eval = Evaluator<std::remove_reference_t<F>>;
        const Eigen::Index n = bounds.dim();
        Eigen::VectorXd x0;
        const bool warm = prepare_warm_start(bounds, warm_start, x0);
        Eval ev(objective, budget, x0);
        if (budget.max_evaluations == 0) return ev.result(OptimStatus::not_evaluated, 0);

        Eigen::MatrixXd scratch(n, 1);
        Eigen::VectorXd cost(1);
        detail::PagmoProblem<Eval> udp{&ev, &scratch, &cost,
                                       pagmo::vector_double(bounds.lower().data(), bounds.lower().data() + n),
                                       pagmo::vector_double(bounds.upper().data(), bounds.upper().data() + n)};
        pagmo::problem prob(std::move(udp));
        const auto pop_size = settings_.population;
        pagmo::population pop(prob, warm ? pop_size - 1 : pop_size, static_cast<unsigned>(settings_.seed));
        if (warm) pop.push_back(pagmo::vector_double(x0.data(), x0.data() + n));
        if (auto why = ev.stop_reason()) return ev.result(*why, 0);

        pagmo::algorithm algo = algorithm_;
        for (std::int64_t g = 1; g <= budget.max_generations; ++g) {
            const std::int64_t before = ev.evaluations();
            pop = algo.evolve(pop);
            if (auto why = ev.stop_reason()) return ev.result(*why, g);
            // A generation without a single evaluation: the algorithm's own stopping test fired
            // (e.g. cmaes' ftol / xtol) and every further call would do the same.
            if (ev.evaluations() == before) return ev.result(OptimStatus::converged, g);
        }
        return ev.result(OptimStatus::max_generations, budget.max_generations);
    }

private:
    pagmo::algorithm algorithm_;
    PagmoSettings settings_;
};

static_assert(Optimizer<PagmoOptimizer>);

} // namespace mms::optim
