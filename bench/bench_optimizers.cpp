// bench_optimizers — mms's horizon optimizers (paper section 5: GA with 48 individuals) side by
// side with pagmo2 (sga, cmaes, pso) and NLopt (CRS2, ISRES, ESCH) when they were found.
//
// On the real NMPC horizon cost (the point of the program):
//  - NmpcOptim/<optimizer>/<tracking|avoiding>/<budget>: every optimizer at the same evaluation
//    budget (480, 2400, 9600) on the recorded solve situations of bench/data (tracking_task and
//    collision_avoidance runs, control/solve_situation.hpp), 2 seeds each. Each situation's
//    objective is rebuilt through the same control::Nmpc and cost terms the mission flies
//    (control::make_nmpc): the optimizer is handed the recorded warm start and the budget, and the
//    whole Nmpc::solve is timed. Counters: cost_median (final cost, median over situations and
//    seeds), excess_median_pct / excess_p90_pct (final cost above the situation's best known,
//    percent), within_1pct (fraction of runs that got within 1 % of the best known),
//    evals_to_1pct_median and ms_to_1pct_median (over the runs that got there), ms_per_solve_median
//    (wall time of one solve), evals_used_mean, runs, beat_best_known (runs below the stored best:
//    the stored figure is stale, rerun --refine_best_known). The best known cost of a situation is
//    the best over every optimizer, seed and budget of this program (and the live decision),
//    stored in the situation file by `bench_optimizers --refine_best_known`.
//    One thread; pointwise optimizers (pagmo, NLopt: one candidate per call) get NMPC blocks of 1
//    candidate, the batch ones blocks of 16.
//    Fast mode (CI smoke): --benchmark_min_time below 0.1 (or --mms_quick) runs budget 480 only, on
//    one situation per set and one seed.
// On synthetic functions (the optimizers' own overhead):
//  - EvalsToTarget: evaluations to reach 1e-6 on 4-D Rosenbrock ([-5, 5]^4, no warm start),
//    10 seeds per run, budget 200 000 evaluations; counters: evals_median (successful runs),
//    success (of 10), cost_median.
//  - Generation: wall time per generation at population 48 on 4-D Rosenbrock (optimizer
//    overhead with a cheap objective), counter s_per_gen.
//  - GenerationPool: the same with a ~20 us objective (a stand-in for a rollout), scored on 1
//    or 2 pool threads (the speed-up needs idle cores: compare Time with CPU).
// Run (table and plot: scripts/bench_table.py, commands in bench/data/README.md):
//   bench_optimizers --benchmark_filter=NmpcOptim --benchmark_out=opt.json --benchmark_out_format=json
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <limits>
#include <map>
#include <string>
#include <string_view>
#include <vector>

#include "mms/control/solve_situation.hpp"
#include "mms/optim.hpp"
#include "mms_build_paths.hpp"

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

// ---------------------------------------------------------------------------------------------
// The real NMPC horizon cost: recorded solve situations (bench/data), every optimizer at equal
// evaluation budgets.

namespace nmpc_bench {

using mms::control::SolveSituation;
using Clock = std::chrono::steady_clock;

struct Entry {
    std::string name;
    std::function<AnyOptimizer(std::uint64_t)> make;
    bool pointwise = false; ///< scores one candidate per objective call (pagmo, NLopt)
};

std::vector<Entry> optimizers()
{
    std::vector<Entry> v{
        {"GaSbx", [](std::uint64_t s) { return AnyOptimizer(GaSbx::make(s)); }, false},
        {"GaPcxG3", [](std::uint64_t s) { return AnyOptimizer(G3Pcx48Batched::make(s)); }, false},
        {"RandomShootingUniform", [](std::uint64_t s) { return AnyOptimizer(Shooting::make(s)); }, false},
        {"RandomShootingGaussian",
         [](std::uint64_t s) {
             RandomShootingSettings r; // tracking_task's rs: about the warm start
             r.seed = s;
             r.samples = 48;
             r.sampling = Sampling::gaussian;
             return AnyOptimizer(RandomShooting(r));
         },
         false},
        {"Cem", [](std::uint64_t s) { return AnyOptimizer(Cem::make(s)); }, false},
        {"Mppi", [](std::uint64_t s) { return AnyOptimizer(CemSoftmax::make(s)); }, false},
    };
#ifdef MMS_BENCH_HAVE_PAGMO
    v.push_back({"PagmoSga", [](std::uint64_t s) { return AnyOptimizer(PagmoSga::make(s)); }, true});
    v.push_back({"PagmoCmaes", [](std::uint64_t s) { return AnyOptimizer(PagmoCmaes::make(s)); }, true});
    v.push_back({"PagmoPso", [](std::uint64_t s) { return AnyOptimizer(PagmoPso::make(s)); }, true});
#endif
#ifdef MMS_BENCH_HAVE_NLOPT
    v.push_back({"NloptCrs2", [](std::uint64_t s) { return AnyOptimizer(Nlopt<nlopt::GN_CRS2_LM>::make(s)); }, true});
    v.push_back({"NloptIsres", [](std::uint64_t s) { return AnyOptimizer(Nlopt<nlopt::GN_ISRES>::make(s)); }, true});
    v.push_back({"NloptEsch", [](std::uint64_t s) { return AnyOptimizer(Nlopt<nlopt::GN_ESCH>::make(s)); }, true});
#endif
    return v;
}

/// Best-so-far cost by evaluation count and wall time since the solve started.
struct Trace {
    Clock::time_point t0{};
    std::int64_t evals = 0;
    double best = std::numeric_limits<double>::infinity();
    std::vector<std::int64_t> at_evals;
    std::vector<double> at_best, at_ms;
};

/// The Nmpc's objective, watched: every column's cost goes to the trace after the batch.
template <class F>
struct TracingObjective {
    F& f;
    Trace* trace;
    void operator()(Eigen::Ref<const Eigen::MatrixXd> pop, Eigen::Ref<Eigen::VectorXd> costs)
    {
        f(pop, costs);
        const double ms = std::chrono::duration<double, std::milli>(Clock::now() - trace->t0).count();
        for (Eigen::Index j = 0; j < costs.size(); ++j) {
            ++trace->evals;
            if (costs[j] < trace->best) { // NaN never improves
                trace->best = costs[j];
                trace->at_evals.push_back(trace->evals);
                trace->at_best.push_back(costs[j]);
                trace->at_ms.push_back(ms);
            }
        }
    }
};

/// The optimizer under test, handed the recorded warm start and the benchmark's budget instead
/// of the controller's (a fresh controller has no previous solution to shift).
struct ReplayOptimizer {
    AnyOptimizer inner;
    Eigen::VectorXd warm;
    Budget budget;
    Trace* trace;
    template <class F>
        requires BatchObjective<std::remove_reference_t<F>>
    OptimResult minimize(F&& objective, const Bounds& bounds, const Eigen::VectorXd&, const Budget&)
    {
        TracingObjective<std::remove_reference_t<F>> t{objective, trace};
        return inner.minimize(t, bounds, warm, budget);
    }
};
static_assert(Optimizer<ReplayOptimizer>);

struct Run {
    double cost = 0.0, ms = 0.0, ms_to_target = -1.0;
    std::int64_t evals = 0, evals_to_target = -1;
    Eigen::VectorXd x;
};

/// The reference of a situation's excess: its best known cost (the live one when none is stored).
double reference_cost(const SolveSituation& s)
{
    return std::isnan(s.best_known_cost) ? s.recorded_cost : s.best_known_cost;
}

Run run_one(const SolveSituation& s, const Entry& e, std::uint64_t seed, std::int64_t budget)
{
    Trace tr;
    const Budget b = Budget::evaluations(budget);
    auto ctl = mms::control::make_nmpc(s, ReplayOptimizer{e.make(seed), s.warm_start, b, &tr}, b, nullptr,
                                       e.pointwise ? 1 : 16);
    tr.t0 = Clock::now();
    const auto& sol = ctl.solve(s.t_s, s.state, s.reference);
    Run r;
    r.ms = std::chrono::duration<double, std::milli>(Clock::now() - tr.t0).count();
    r.cost = sol.result.cost;
    r.evals = sol.result.evaluations;
    r.x = sol.result.x;
    const double ref = reference_cost(s), target = ref + 0.01 * std::abs(ref);
    for (std::size_t k = 0; k < tr.at_best.size(); ++k)
        if (tr.at_best[k] <= target) {
            r.evals_to_target = tr.at_evals[k];
            r.ms_to_target = tr.at_ms[k];
            break;
        }
    return r;
}

double quantile(std::vector<double> v, double q)
{
    if (v.empty()) return std::numeric_limits<double>::quiet_NaN();
    std::sort(v.begin(), v.end());
    const double pos = q * static_cast<double>(v.size() - 1);
    const auto lo = static_cast<std::size_t>(std::floor(pos));
    const auto hi = std::min(lo + 1, v.size() - 1);
    return v[lo] + (pos - static_cast<double>(lo)) * (v[hi] - v[lo]);
}

struct Config {
    std::vector<std::int64_t> budgets{480, 2400, 9600};
    int seeds = 2;
    bool quick = false;
};

void NmpcOptim(benchmark::State& state, const Entry* e, std::vector<const SolveSituation*> set, std::int64_t budget,
               int seeds)
{
    std::vector<double> cost, excess, evals_to, ms_to, ms;
    double evals = 0.0;
    int within = 0, beat = 0;
    for (auto _ : state) {
        cost.clear(), excess.clear(), evals_to.clear(), ms_to.clear(), ms.clear();
        evals = 0.0;
        within = beat = 0;
        for (const SolveSituation* s : set)
            for (int seed = 0; seed < seeds; ++seed) {
                const Run r = run_one(*s, *e, static_cast<std::uint64_t>(seed), budget);
                const double ref = reference_cost(*s);
                cost.push_back(r.cost);
                excess.push_back(100.0 * (r.cost - ref) / std::abs(ref));
                ms.push_back(r.ms);
                evals += static_cast<double>(r.evals);
                if (r.evals_to_target >= 0) {
                    ++within;
                    evals_to.push_back(static_cast<double>(r.evals_to_target));
                    ms_to.push_back(r.ms_to_target);
                }
                if (r.cost < ref * (1.0 - 1e-12)) ++beat;
            }
    }
    const double runs = static_cast<double>(cost.size());
    state.counters["cost_median"] = quantile(cost, 0.5);
    state.counters["excess_median_pct"] = quantile(excess, 0.5);
    state.counters["excess_p90_pct"] = quantile(excess, 0.9);
    state.counters["within_1pct"] = within / runs;
    state.counters["evals_to_1pct_median"] = quantile(evals_to, 0.5);
    state.counters["ms_to_1pct_median"] = quantile(ms_to, 0.5);
    state.counters["ms_per_solve_median"] = quantile(ms, 0.5);
    state.counters["evals_used_mean"] = evals / runs;
    state.counters["runs"] = runs;
    state.counters["beat_best_known"] = beat;
}

void register_all(const std::vector<SolveSituation>& all, const Config& c)
{
    static const std::vector<Entry> entries = optimizers(); // outlives the benchmarks
    std::map<std::string, std::vector<const SolveSituation*>> sets;
    for (const auto& s : all) {
        auto& set = sets[s.mode == "tracking" ? "tracking" : "avoiding"];
        if (!c.quick || set.empty()) set.push_back(&s);
    }
    for (const Entry& e : entries)
        for (const auto& [name, set] : sets)
            for (const std::int64_t b : c.budgets)
                benchmark::RegisterBenchmark(("NmpcOptim/" + e.name + "/" + name + "/" + std::to_string(b)).c_str(),
                                             NmpcOptim, &e, set, b, c.seeds)
                    ->Iterations(1)
                    ->Unit(benchmark::kMillisecond);
}

/// Writes each situation's best known cost: the best over every optimizer and seed of the
/// benchmark, and the live decision. Only the largest budget is run: for every optimizer here a
/// smaller budget is a prefix of the same run (same seed; the budget only stops it), so its best
/// cannot be lower (the benchmark's beat_best_known counter would show it if it were).
int refine_best_known(std::vector<SolveSituation>& all, const std::vector<std::filesystem::path>& files,
                      const Config& c)
{
    const std::vector<Entry> entries = optimizers();
    for (std::size_t i = 0; i < all.size(); ++i) {
        SolveSituation& s = all[i];
        double best = s.recorded_cost;
        Eigen::VectorXd x = s.decision;
        std::string who = "live controller";
        const auto t0 = Clock::now();
        for (const Entry& e : entries)
            for (int seed = 0; seed < c.seeds; ++seed)
                for (const std::int64_t b : {c.budgets.back()}) {
                    const Run r = run_one(s, e, static_cast<std::uint64_t>(seed), b);
                    if (r.cost < best) {
                        best = r.cost;
                        x = r.x;
                        who = e.name + " seed " + std::to_string(seed) + " budget " + std::to_string(b);
                    }
                }
        // The stored decision must reproduce the stored cost through the replay (the test checks it).
        const double check = mms::control::replay_cost(s, x);
        if (!(std::abs(check - best) <= 1e-12 * std::abs(best))) {
            std::fprintf(stderr, "bench_optimizers: %s: best decision replays to %.17g, not %.17g\n",
                         files[i].string().c_str(), check, best);
            return 1;
        }
        s.best_known_cost = best;
        s.best_known_decision = x;
        mms::control::write_situation(files[i], s);
        std::printf("%s: best known %.10g (live %.10g, %+.3f %%) by %s [%.1f s]\n", files[i].filename().string().c_str(),
                    best, s.recorded_cost, 100.0 * (best - s.recorded_cost) / std::abs(s.recorded_cost), who.c_str(),
                    std::chrono::duration<double>(Clock::now() - t0).count());
        std::fflush(stdout);
    }
    return 0;
}

} // namespace nmpc_bench

/// Google Benchmark's main plus this program's own flags (removed before it parses the rest):
///   --situations=DIR       the recorded situations (default: the checkout's bench/data)
///   --mms_quick            the CI smoke mode (also when --benchmark_min_time is below 0.1 s)
///   --refine_best_known    compute and store each situation's best known cost, then exit
///   --situation_filter=S   only the situation files whose name contains S
int main(int argc, char** argv)
{
    std::filesystem::path dir = std::filesystem::path(MMS_SOURCE_DIR) / "bench" / "data";
    nmpc_bench::Config config;
    bool refine = false;
    std::string filter;
    std::vector<char*> rest{argv[0]};
    for (int i = 1; i < argc; ++i) {
        const std::string_view a = argv[i];
        if (a.rfind("--situations=", 0) == 0) {
            dir = std::string(a.substr(13));
        } else if (a == "--mms_quick") {
            config.quick = true;
        } else if (a.rfind("--situation_filter=", 0) == 0) {
            filter = std::string(a.substr(19));
        } else if (a == "--refine_best_known") {
            refine = true;
        } else {
            if (a.rfind("--benchmark_min_time=", 0) == 0 && std::strtod(argv[i] + 21, nullptr) < 0.1) config.quick = true;
            rest.push_back(argv[i]);
        }
    }
    if (config.quick) {
        config.budgets = {480};
        config.seeds = 1;
    }
    std::vector<mms::control::SolveSituation> situations;
    std::vector<std::filesystem::path> files;
    try {
        files = mms::control::situation_files(dir);
        std::erase_if(files, [&](const auto& f) { return f.filename().string().find(filter) == std::string::npos; });
        for (const auto& f : files) situations.push_back(mms::control::read_situation(f));
    } catch (const mms::Error& e) {
        std::fprintf(stderr, "bench_optimizers: %s\n", e.what());
        return 2;
    }
    if (refine) return nmpc_bench::refine_best_known(situations, files, config);
    nmpc_bench::register_all(situations, config);
    int n = static_cast<int>(rest.size());
    benchmark::Initialize(&n, rest.data());
    if (benchmark::ReportUnrecognizedArguments(n, rest.data())) return 1;
    benchmark::AddCustomContext("nmpc_situations", dir.string() + " (" + std::to_string(situations.size()) + " files)");
    benchmark::AddCustomContext("nmpc_mode", config.quick ? "quick (budget 480, 1 situation per set, 1 seed)"
                                                          : "full (budgets 480 2400 9600, all situations, 2 seeds)");
    benchmark::RunSpecifiedBenchmarks();
    benchmark::Shutdown();
    return 0;
}
