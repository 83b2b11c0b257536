// bench_optimizers — mms's horizon optimizers (paper section 5: GA with 48 individuals) side by
// side with pagmo2 (sga, cmaes, pso) and NLopt (CRS2, ISRES, ESCH) when they were found:
//  - EvalsToTarget: evaluations to reach 1e-6 on 4-D Rosenbrock ([-5, 5]^4, no warm start),
//    10 seeds per run, budget 200 000 evaluations; counters: evals_median (successful runs),
//    success (of 10), cost_median.
//  - Generation: wall time per generation at population 48 on 4-D Rosenbrock (optimizer
//    overhead with a cheap objective), counter s_per_gen.
//  - GenerationPool: the same with a ~20 us objective (a stand-in for a rollout), scored on 1
//    or 2 pool threads (the speed-up needs idle cores: compare Time with CPU).
// Run: build-optim/bench/bench_optimizers --benchmark_counters_tabular=true
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include "mms/optim.hpp"

#ifdef MMS_BENCH_HAVE_PAGMO
#include <pagmo/algorithms/cmaes.hpp>
#include <pagmo/algorithms/pso.hpp>
#include <pagmo/algorithms/sga.hpp>

#include "mms/optim/adapters/pagmo.hpp"
#endif
#ifdef MMS_BENCH_HAVE_NLOPT
#include "mms/optim/adapters/nlopt.hpp"
#endif

using namespace mms::optim;

namespace {

double rosenbrock(const Eigen::VectorXd& x)
{
    double s = 0.0;
    for (Eigen::Index i = 0; i + 1 < x.size(); ++i)
        s += 100.0 * (x[i + 1] - x[i] * x[i]) * (x[i + 1] - x[i] * x[i]) + (1.0 - x[i]) * (1.0 - x[i]);
    return s;
}

// A stand-in for an NMPC rollout: Rosenbrock plus ~20 us of dependent arithmetic.
double costly_rosenbrock(const Eigen::VectorXd& x)
{
    double acc = 0.0;
    for (int k = 0; k < 600; ++k) acc = std::sin(acc + 1e-3 * static_cast<double>(k) * x[k % x.size()]);
    return rosenbrock(x) + 1e-300 * acc;
}

GeneticAlgorithmSettings ga_settings(std::uint64_t seed, Eigen::Index pop = 48)
{
    GeneticAlgorithmSettings s;
    s.seed = seed;
    s.population = pop;
    s.stop_on_convergence = false;
    return s;
}

struct GaSbx {
    static auto make(std::uint64_t seed) { return GeneticAlgorithm<SbxPolynomial>(ga_settings(seed)); }
};
struct G3Pcx48 {
    static auto make(std::uint64_t seed) { return GeneticAlgorithm<PcxG3>(ga_settings(seed)); }
};
struct G3Pcx100 {
    static auto make(std::uint64_t seed) { return GeneticAlgorithm<PcxG3>(ga_settings(seed, 100)); }
};
struct G3Pcx48Batched { // 12 G3 steps per batch: batches of 24 for the pool
    static auto make(std::uint64_t seed)
    {
        PcxG3 p;
        p.families = 12;
        return GeneticAlgorithm<PcxG3>(ga_settings(seed), p);
    }
};
struct Cem {
    static auto make(std::uint64_t seed)
    {
        CrossEntropySettings s;
        s.seed = seed;
        s.sigma_tolerance = 0.0;
        return CrossEntropy(s);
    }
};
struct CemSoftmax {
    static auto make(std::uint64_t seed)
    {
        CrossEntropySettings s;
        s.seed = seed;
        s.sigma_tolerance = 0.0;
        s.update = CemUpdate::softmax;
        s.elite_fraction = 0.25;
        return CrossEntropy(s);
    }
};
struct Shooting {
    static auto make(std::uint64_t seed)
    {
        RandomShootingSettings s;
        s.seed = seed;
        s.samples = 48;
        return RandomShooting(s);
    }
};
#ifdef MMS_BENCH_HAVE_PAGMO
struct PagmoSga {
    static auto make(std::uint64_t seed)
    {
        return PagmoOptimizer(pagmo::sga(1, .90, 1., .02, 1., 2u, "exponential", "polynomial", "tournament",
                                         static_cast<unsigned>(seed)),
                              PagmoSettings{48, seed});
    }
};
struct PagmoCmaes {
    static auto make(std::uint64_t seed)
    {
        return PagmoOptimizer(pagmo::cmaes(1, -1, -1, -1, -1, 0.5, 1e-15, 1e-15, true, true, static_cast<unsigned>(seed)),
                              PagmoSettings{48, seed});
    }
};
struct PagmoPso {
    static auto make(std::uint64_t seed)
    {
        return PagmoOptimizer(pagmo::pso(1, 0.7298, 2.05, 2.05, 0.5, 5u, 2u, 4u, true, static_cast<unsigned>(seed)),
                              PagmoSettings{48, seed});
    }
};
#endif
#ifdef MMS_BENCH_HAVE_NLOPT
template <nlopt::algorithm A>
struct Nlopt {
    static auto make(std::uint64_t seed)
    {
        NloptSettings s;
        s.algorithm = A;
        s.seed = seed;
        return NloptOptimizer(s);
    }
};
#endif

template <class Factory>
void EvalsToTarget(benchmark::State& state)
{
    constexpr int seeds = 10;
    const auto bounds = Bounds::uniform(4, -5.0, 5.0);
    auto f = make_batch_objective(rosenbrock);
    std::vector<double> evals, costs;
    int success = 0;
    for (auto _ : state) {
        evals.clear();
        costs.clear();
        success = 0;
        for (int s = 0; s < seeds; ++s) {
            Budget b = Budget::evaluations(200000);
            b.target_cost = 1e-6;
            const auto r = Factory::make(static_cast<std::uint64_t>(s)).minimize(f, bounds, Eigen::VectorXd(), b);
            costs.push_back(r.cost);
            if (r.cost <= 1e-6) {
                ++success;
                evals.push_back(static_cast<double>(r.evaluations));
            }
        }
    }
    auto median = [](std::vector<double> v) {
        if (v.empty()) return -1.0;
        std::sort(v.begin(), v.end());
        return v[v.size() / 2];
    };
    state.counters["evals_median"] = median(evals);
    state.counters["success"] = success;
    state.counters["cost_median"] = median(costs);
}

template <class Factory>
void Generation(benchmark::State& state)
{
    const auto bounds = Bounds::uniform(4, -5.0, 5.0);
    auto f = make_batch_objective(rosenbrock);
    std::int64_t generations = 0, evaluations = 0;
    for (auto _ : state) {
        const auto r = Factory::make(1).minimize(f, bounds, Eigen::VectorXd(), Budget::generations(50));
        generations += r.generations + 1; // + generation 0
        evaluations += r.evaluations;
        benchmark::DoNotOptimize(r.cost);
    }
    state.counters["s_per_gen"] = benchmark::Counter(static_cast<double>(generations), benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
    state.counters["evals_per_gen"] = static_cast<double>(evaluations) / static_cast<double>(generations);
}

template <class Factory>
void GenerationPool(benchmark::State& state)
{
    const auto bounds = Bounds::uniform(4, -5.0, 5.0);
    mms::ThreadPool pool(static_cast<std::size_t>(state.range(0)));
    auto f = make_batch_objective(costly_rosenbrock, pool);
    std::int64_t generations = 0;
    for (auto _ : state) {
        const auto r = Factory::make(1).minimize(f, bounds, Eigen::VectorXd(), Budget::generations(10));
        generations += r.generations + 1;
        benchmark::DoNotOptimize(r.cost);
    }
    state.counters["s_per_gen"] = benchmark::Counter(static_cast<double>(generations), benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}

} // namespace

#define MMS_BENCH_OPT(F)                                                                           \
    BENCHMARK_TEMPLATE(EvalsToTarget, F)->Iterations(1)->Unit(benchmark::kMillisecond);            \
    BENCHMARK_TEMPLATE(Generation, F)->Unit(benchmark::kMicrosecond);

MMS_BENCH_OPT(GaSbx)
MMS_BENCH_OPT(G3Pcx48)
MMS_BENCH_OPT(G3Pcx100)
MMS_BENCH_OPT(G3Pcx48Batched)
MMS_BENCH_OPT(Cem)
MMS_BENCH_OPT(CemSoftmax)
MMS_BENCH_OPT(Shooting)
#ifdef MMS_BENCH_HAVE_PAGMO
MMS_BENCH_OPT(PagmoSga)
MMS_BENCH_OPT(PagmoCmaes)
MMS_BENCH_OPT(PagmoPso)
#endif
#ifdef MMS_BENCH_HAVE_NLOPT
BENCHMARK_TEMPLATE(EvalsToTarget, Nlopt<nlopt::GN_CRS2_LM>)->Iterations(1)->Unit(benchmark::kMillisecond);
BENCHMARK_TEMPLATE(EvalsToTarget, Nlopt<nlopt::GN_ISRES>)->Iterations(1)->Unit(benchmark::kMillisecond);
BENCHMARK_TEMPLATE(EvalsToTarget, Nlopt<nlopt::GN_ESCH>)->Iterations(1)->Unit(benchmark::kMillisecond);
#endif
BENCHMARK_TEMPLATE(GenerationPool, GaSbx)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_TEMPLATE(GenerationPool, G3Pcx48)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_TEMPLATE(GenerationPool, G3Pcx48Batched)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_TEMPLATE(GenerationPool, Cem)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();
