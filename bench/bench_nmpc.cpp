// bench_nmpc — one NMPC solve at the paper's settings (section 5: GA 48 individuals, tolerance
// 1e-3, T_p = T_c = 1 s, 40 Hz, 1 Hz commands, slopes +-1) on the AeroSim Aerosonde, tracking a
// 103 m radius turn from 2 m below and 3 m outside it. Floor: median < 50 ms on one core.
// Each repetition is one solve from the same situation (controller reset), so the spread is the
// machine's; run with --benchmark_repetitions=50 for the median and p99 (the "p99" statistic).
// Columns: "Time" is the wall-clock latency of one solve (manual time, ctl.solve() alone): the
// figure a control loop waits for, and the one the threaded cases exist for. "CPU" is the CPU
// time of the whole process over the iteration (MeasureProcessCPUTime: the pool's workers, their
// spin-waits between generations included), so on two threads it is the work spent, not the
// main thread's share of it. On one thread the two agree unless the machine is loaded (wall
// counts the time the thread waited for a core); on two threads wall can only drop below CPU
// when both cores are free.
// Counters: generations and rollouts (evaluations) per solve, rollouts/s. NmpcSolve_PaperGA_Wind
// is the same solve with a 5 m/s steady wind in the prediction model and the reference re-timed in
// it (what every solve in wind does with the estimate; docs/wind_matrix.md: within 10 % of the still-air solve).
// NmpcSolve_PaperGA/threads:1/block:0, CPU time, medians of 5, this 2-core AVX-512 machine loaded by
// other jobs (load 7-12), main and this tree alternated: default build 4.28 -> 4.15 and 4.34 -> 4.19
// ms, -DMMS_NATIVE_ARCH=ON 4.29 -> 4.21 and 4.28 -> 4.17 ms, with each state's air data taken from
// the rollout step's first stage (FixedWing::rk4_step_batch with an air data output) instead of a
// separate air_data_batch pass; the same generations, rollouts and bits.
// Then the effort terms' batch form over raw arrays (eight candidates' sums side by side),
// AttitudeLimits' batch form and the batch input check on the active ISA's lanes: CPU medians of
// 5, main and this tree alternated, load 7-10 on the 2 cores: default build 4.14 -> 3.96 and 4.18
// -> 4.03 ms, -DMMS_NATIVE_ARCH=ON 4.20 -> 4.02 and 4.19 -> 4.12 ms; the same generations,
// rollouts and bits (tracking_task and mission trajectories byte-identical). Two threads, block
// 0, same sitting: wall 16.6-17.3 ms against 16.8-17.5 on main, process CPU 6.3 ms (the workers'
// spin-waits between generations included): under that load wall says nothing about the 2.5 ms
// floor (at load 2.3, main: 9.2 ms wall, 2.8 ms main-thread CPU).
// Then the block's command profiles as one CommandProfileBlock (no out-of-line at() per candidate
// and step), each thread's Scratch on a cache line of its own and sized by its thread, and the
// window's course sine/cosine once per solve (StageBlock::course_trig): default build (AVX-512
// dispatched), CPU medians of 5, main and this tree alternated in one sitting at load 10-12:
// threads:1/block:0 4.04 -> 3.93, 4.00 -> 3.95, 3.99 -> 3.90 ms; _Receding/threads:1 5.31 -> 5.24,
// 5.38 -> 5.26, 5.27 -> 5.20 ms; the same generations, rollouts and bits (tracking_task 300 s at 1
// and 2 Hz, calm and 5 m/s from 270 deg, and mission --threads 1: trajectories byte-identical).
// Two threads' process CPU (spin-waits included) 6.39-6.48 ms on main against 4.95-6.50 on this
// tree, wall 15-17 ms on both: at that load nothing about the wall floors can be read.
// block:24 and block:8 on one thread are the per-block overhead a finer split pays: 4.09 and 4.38
// ms against 3.93 for one block of 48 (the rk4 groups of one lane vector, the terms' per-block
// set-up); that is why two threads run one block each.
// NmpcSolve_PaperGA_Receding: the default 2 Hz flight's weight set (AerosondeTrackingWeights::
// for_solve_rate) costs 1.7 times the paper set per generation (250 against 146 us of CPU per generation); sampled,
// libm takes 36 % of it (atan 17 %: the course and climb bends, the climb's computed by both CourseClimbTracking and
// AttitudeTracking; cos 12 % and sincos 7 %: RateLimits' reference-turn rates and AttitudeTracking's banked pitch
// offset, cos(phi) twice), derive_lanes 32 %.
// Then the values two terms take of the same sample computed once per block chunk
// (SharedSampleValues: the climb bend's atan, the bank's sine and cosine): default build
// (AVX-512 dispatched), CPU medians of 5, the previous tree and this one alternated in one
// sitting at load 5-7: _Receding/threads:1 5.15 -> 4.53, 5.17 -> 4.52, 5.16 -> 4.54 ms (226 us
// per generation, -12 %); threads:1/block:0 (the paper set, no bends: nothing shared) 3.85 ->
// 3.82, 3.84 -> 3.80, 3.86 -> 3.82 ms; the same generations, rollouts and bits (tracking_task 300 s at 1 and 2 Hz, calm
// and 5 m/s from 270 deg, mission --threads 1: trajectories byte-identical). Sampled after, the receding solve's libm
// is 28 % (atan 12.6 %: the course and the climb bends, one each; sincos 8.2 %: the bank's, for both terms; cos 7.2 %:
// RateLimits' cos(theta)), derive_lanes 37 %.
// Then those from the lanes: the bank's sine and cosine and the pitch's cosine as rows of the
// rollout's air data (FlightSample::sin_phi, cos_phi, cos_theta), the two bends' atan as
// lanes::atan2_array over each block chunk: default build (AVX-512 dispatched), CPU medians of 5,
// main and this tree alternated in one sitting at load 12-14: _Receding/threads:1 4.76 -> 3.61,
// 4.68 -> 3.65 ms (181 us per generation, -23 %), _Receding/threads:2 process CPU 6.37 -> 5.43
// ms; threads:1/block:0 (the paper set: neither is used) 3.98 -> 4.00, 3.95 -> 4.12 ms, within
// this load's noise; the same generations and rollouts, and tracking_task at 1 and 10 Hz, calm
// and 8 m/s from 270 deg, flies the same figures to every digit (trajectory.csv byte-identical).
// Sampled after, the receding solve: derive_lanes 46 %, rk4_lanes 9 %, lanes::atan2_array 5 %,
// libm 0.9 % in all.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <vector>

#include "isa_label.hpp"
#include "mms/control.hpp"
#include "mms/dynamics.hpp"
#include "mms/guidance/reference.hpp"
#include "mms/optim.hpp"

using namespace mms;

namespace {

struct Situation {
    dynamics::Aerosonde model = dynamics::make_aerosonde();
    planning::Path path;
    dynamics::TrimResult<dynamics::Aerosonde> trim;
    dynamics::Aerosonde::State x0;

    Situation()
    {
        const double v = 20.0, r = 103.4; // the envelope's cruise speed and planning radius
        std::vector<planning::Waypoint> w;
        for (double t = 0.0; t <= 60.0; t += 0.25) {
            const double chi = v * t / r;
            w.push_back({t, Vec3(r * std::sin(chi), r * (1.0 - std::cos(chi)), 1000.0), wrap_pi(chi), 0.0, v});
        }
        path = planning::Path(w, w);
        dynamics::TrimTarget tt;
        tt.airspeed = v;
        tt.altitude = 1000.0;
        tt.turn_radius = r;
        trim = dynamics::trim(model, tt);
        x0 = trim.state;
        x0[dynamics::idx::x] = 0.0;
        x0[dynamics::idx::y] = -3.0; // 3 m outside the turn
        x0[dynamics::idx::z] = -998.0; // 2 m low
    }
};

const Situation& situation()
{
    static const Situation s;
    return s;
}

double p99(const std::vector<double>& v)
{
    std::vector<double> s = v;
    std::sort(s.begin(), s.end());
    return s[static_cast<std::size_t>(std::ceil(0.99 * static_cast<double>(s.size()))) - 1];
}

template <class Optimizer>
void solve_bench(benchmark::State& st, Optimizer opt, std::size_t threads, Eigen::Index block = 0,
                 const Vec3& wind_ned = Vec3::Zero(),
                 const control::AerosondeTrackingWeights& w = {}) // the tuned defaults of the tracking task
{
    const auto& s = situation();
    ThreadPool pool(threads);
    control::NmpcSettings settings = control::paper_nmpc_settings();
    settings.block_size = block;
    auto model = s.model;
    model.set_wind(dynamics::Wind{wind_ned, Vec3::Zero()});
    // The same air-relative state in the wind: the body velocity over the ground gains the wind.
    auto x0 = s.x0;
    namespace ix = dynamics::idx;
    const Vec3 wind_body = ned_from_body(x0[ix::phi], x0[ix::theta], x0[ix::psi]).transpose() * wind_ned;
    for (int k = 0; k < 3; ++k) x0[ix::u + k] += wind_body[k];
    control::Nmpc ctl(model, std::move(opt),
                      control::aerosonde_tracking_cost(s.trim.control, nullptr, 0.0, w, s.trim.alpha), settings, &pool);
    guidance::PathReference ref(s.path);
    ref.set_wind(0.0, wind_ned);
    guidance::ReferenceWindow window;
    ref.fill(0.0, Vec3(x0[9], x0[10], x0[11]), ctl.steps(), ctl.dt(), window);
    double evaluations = 0.0, generations = 0.0, solves = 0.0;
    for (auto _ : st) {
        ctl.reset(0.0, s.trim.control);
        const auto t0 = std::chrono::steady_clock::now();
        const auto& sol = ctl.solve(0.0, x0, window);
        st.SetIterationTime(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
        evaluations += static_cast<double>(sol.result.evaluations);
        generations += static_cast<double>(sol.result.generations);
        solves += 1.0;
        benchmark::DoNotOptimize(sol.result.cost);
    }
    st.SetLabel(bench::isa_label());
    st.counters["rollouts"] = evaluations / solves;
    st.counters["generations"] = generations / solves;
    st.counters["rollouts_per_s"] = benchmark::Counter(evaluations, benchmark::Counter::kIsRate);
}

optim::GeneticAlgorithm<> paper_ga()
{
    optim::GeneticAlgorithmSettings g;
    g.population = 48;
    g.tolerance = 1e-3;
    g.seed = 1;
    return optim::GeneticAlgorithm<>(g);
}

} // namespace

// block 0: the default, one block of candidates per thread (48 = 2 x 24 on 2 threads); 16, the
// former fixed size, makes 3 blocks: on 2 threads one thread rolls out 32 candidates, the other 16.
// On one thread, 24 is the share each of two threads rolls out, 8 one lane vector per block.
static void NmpcSolve_PaperGA(benchmark::State& st)
{
    solve_bench(st, paper_ga(), static_cast<std::size_t>(st.range(0)), st.range(1));
}
// On one thread the main thread's CPU time is the process's; on two, the workers' is counted too
// (the name gains "process_time").
BENCHMARK(NmpcSolve_PaperGA)
    ->Args({1, 0})
    ->Args({1, 16})
    ->Args({1, 24})
    ->Args({1, 8})
    ->ArgNames({"threads", "block"})
    ->UseManualTime()
    ->Unit(benchmark::kMillisecond)
    ->ComputeStatistics("p99", p99);
BENCHMARK(NmpcSolve_PaperGA)
    ->Args({2, 0})
    ->Args({2, 16})
    ->Args({2, 8})
    ->ArgNames({"threads", "block"})
    ->UseManualTime()
    ->MeasureProcessCPUTime()
    ->Unit(benchmark::kMillisecond)
    ->ComputeStatistics("p99", p99);

// One thread, 5 m/s from the west (NED velocity of the air (0, 5, 0)), beside {1, 0} above.
static void NmpcSolve_PaperGA_Wind(benchmark::State& st) { solve_bench(st, paper_ga(), 1, 0, Vec3(0.0, 5.0, 0.0)); }
BENCHMARK(NmpcSolve_PaperGA_Wind)->UseManualTime()->Unit(benchmark::kMillisecond)->ComputeStatistics("p99", p99);

// The weight set the default 2 Hz flight solves with (AerosondeTrackingWeights::for_solve_rate:
// path axes, bent course, climb and airspeed references), one and two threads, block 0.
static void NmpcSolve_PaperGA_Receding(benchmark::State& st)
{
    solve_bench(st, paper_ga(), static_cast<std::size_t>(st.range(0)), 0, Vec3::Zero(),
                control::AerosondeTrackingWeights::for_solve_rate(2.0));
}
BENCHMARK(NmpcSolve_PaperGA_Receding)
    ->Arg(1)
    ->Arg(2)
    ->ArgName("threads")
    ->UseManualTime()
    ->MeasureProcessCPUTime()
    ->Unit(benchmark::kMillisecond)
    ->ComputeStatistics("p99", p99);

static void NmpcSolve_PCX(benchmark::State& st)
{
    optim::GeneticAlgorithmSettings g;
    g.population = 48;
    g.seed = 1;
    solve_bench(st, optim::GeneticAlgorithm<optim::PcxG3>(g), 1);
}
BENCHMARK(NmpcSolve_PCX)->UseManualTime()->Unit(benchmark::kMillisecond)->ComputeStatistics("p99", p99);

static void NmpcSolve_CEM(benchmark::State& st)
{
    optim::CrossEntropySettings c;
    c.samples = 48;
    c.seed = 1;
    solve_bench(st, optim::CrossEntropy(c), 1);
}
BENCHMARK(NmpcSolve_CEM)->UseManualTime()->Unit(benchmark::kMillisecond)->ComputeStatistics("p99", p99);
