// mms/optim/adapters/nlopt.hpp — NLopt's bound-constrained algorithms (GN_CRS2_LM, GN_ISRES,
// GN_ESCH, GN_DIRECT_L, LN_*) as an mms::optim::Optimizer for the NMPC's horizon search
// (paper section 5) and side-by-side benchmarks. Needs NLopt (Debian libnlopt-cxx-dev): link
// NLopt::nlopt. Not included by mms/optim.hpp.
#pragma once

#include <chrono>
#include <climits>
#include <cstdint>
#include <exception>
#include <limits>
#include <type_traits>
#include <vector>

#include <Eigen/Core>
#include <nlopt.hpp>

#include "mms/core/error.hpp"
#include "mms/optim/concepts.hpp"
#include "mms/optim/evaluator.hpp"
#include "mms/optim/problem.hpp"

namespace mms::optim {

struct NloptSettings {
    nlopt::algorithm algorithm = nlopt::GN_CRS2_LM;
    /// NLopt's stochastic algorithms draw from one global generator: it is reseeded with this
    /// (nlopt::srand) at the start of every minimize(). Do not run two NLopt optimizations at once.
    std::uint64_t seed = 0;
    unsigned population = 0; ///< 0: NLopt's default for the algorithm
    double ftol_rel = 0.0;   ///< NLopt's own convergence tests (0: off) -> status converged
    double xtol_rel = 0.0;
};

/// NLopt scores one point at a time: generations are not defined (result.generations = 0).
/// max_evaluations -> maxeval, deadline -> maxtime, target_cost -> stopval. The returned point
/// is the best the objective saw (bit-identical cost), not NLopt's report of it.
class NloptOptimizer {
public:
    explicit NloptOptimizer(NloptSettings settings = {}) : settings_(settings)
    {
        MMS_CHECK(settings_.ftol_rel >= 0.0 && settings_.xtol_rel >= 0.0,
                  "NloptOptimizer: ftol_rel and xtol_rel must be >= 0");
    }

    template <class F>
        requires BatchObjective<std::remove_reference_t<F>>
    OptimResult minimize(F&& objective, const Bounds& bounds, const Eigen::VectorXd& warm_start,
                         const Budget& budget) const
    {
        using Eval = Evaluator<std::remove_reference_t<F>>;
        const Eigen::Index n = bounds.dim();
        Eigen::VectorXd x0;
        prepare_warm_start(bounds, warm_start, x0);
        Eval ev(objective, budget, x0);
        if (budget.max_evaluations == 0) return ev.result(OptimStatus::not_evaluated, 0);

        struct State {
            Eval* ev;
            Eigen::MatrixXd x;
            Eigen::VectorXd cost;
            std::exception_ptr error;
        } state{&ev, Eigen::MatrixXd(n, 1), Eigen::VectorXd(1), nullptr};

        bool all_fixed = true;
        for (Eigen::Index i = 0; i < n; ++i) all_fixed = all_fixed && bounds.width(i) == 0.0;
        if (all_fixed) { // NLopt rejects a box with no free coordinate: its one point is the answer
            state.x.col(0) = x0;
            ev.evaluate(state.x, state.cost);
            return ev.result(ev.stop_reason().value_or(OptimStatus::converged), 0);
        }

        nlopt::opt opt(settings_.algorithm, static_cast<unsigned>(n));
        opt.set_lower_bounds(std::vector<double>(bounds.lower().data(), bounds.lower().data() + n));
        opt.set_upper_bounds(std::vector<double>(bounds.upper().data(), bounds.upper().data() + n));
        auto f = [](unsigned dim, const double* x, double*, void* data) -> double {
            auto& s = *static_cast<State*>(data);
            try {
                for (unsigned i = 0; i < dim; ++i) s.x(static_cast<Eigen::Index>(i), 0) = x[i];
                s.ev->evaluate(s.x, s.cost);
            } catch (...) {
                s.error = std::current_exception();
                throw nlopt::forced_stop();
            }
            if (s.ev->remaining() <= 0) throw nlopt::forced_stop(); // the budget, exactly
            const double c = s.cost[0];
            return std::isfinite(c) ? c : std::numeric_limits<double>::max();
        };
        opt.set_min_objective(f, &state);
        opt.set_maxeval(static_cast<int>(std::min<std::int64_t>(budget.max_evaluations, INT_MAX)));
        if (budget.deadline) {
            const double left = std::chrono::duration<double>(*budget.deadline - Budget::Clock::now()).count();
            opt.set_maxtime(std::max(left, 1e-9)); // 0 would mean "no limit"
        }
        if (std::isfinite(budget.target_cost)) opt.set_stopval(budget.target_cost);
        if (settings_.population > 0) opt.set_population(settings_.population);
        if (settings_.ftol_rel > 0.0) opt.set_ftol_rel(settings_.ftol_rel);
        if (settings_.xtol_rel > 0.0) opt.set_xtol_rel(settings_.xtol_rel);
        nlopt::srand(static_cast<unsigned long>(settings_.seed));

        std::vector<double> x(x0.data(), x0.data() + n);
        double fx = 0.0;
        nlopt::result res = nlopt::FAILURE;
        try {
            res = opt.optimize(x, fx);
        } catch (const nlopt::forced_stop&) {
            res = nlopt::FORCED_STOP;
        } catch (const nlopt::roundoff_limited&) {
            res = nlopt::ROUNDOFF_LIMITED;
        }
        if (state.error) std::rethrow_exception(state.error);
        if (auto why = ev.stop_reason()) return ev.result(*why, 0);
        switch (res) {
        case nlopt::STOPVAL_REACHED: return ev.result(OptimStatus::target_reached, 0);
        case nlopt::MAXEVAL_REACHED: return ev.result(OptimStatus::max_evaluations, 0);
        case nlopt::MAXTIME_REACHED: return ev.result(OptimStatus::deadline, 0);
        default: return ev.result(OptimStatus::converged, 0);
        }
    }

private:
    NloptSettings settings_;
};

static_assert(Optimizer<NloptOptimizer>);

} // namespace mms::optim
