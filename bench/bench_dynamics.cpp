// bench_dynamics — derivative evaluations/s of the Aerosonde (one state, a batch of 48 = the
// paper's GA population), and 40-step RK4 rollouts/s (the paper's 1 s horizon at 40 Hz, §5).
// Floors: one 40-step Aerosonde rollout < 20 us on one core, and the same inside
// a batch of 48 (BatchRollout/48, counter per_candidate_us) <= 2 us per candidate, next to the
// scalar figure (ScalarRollout/48) and the arithmetic limit (PeakMulAdd/*: flops_per_s).
// flops_per_derivative: executed floating-point operations per column of one derivative (one RK4
// stage; the stage sums are not counted), counted from the compiled code by bench/count_flops.py
// (every SSE/AVX arithmetic instruction counts its lanes, an FMA 2 per lane, divisions and square
// roots 1 per lane; compares, selects, moves and conversions 0) from derive_lanes<true, true> and
// its callees, divided by the 8 columns of one AVX-512 lane block. The count is static, so it is
// taken on a build whose branches are fixed to the side BatchRollout/48 runs (every block in the
// short forms of sincos, atan2 and the engine tables, still air, linear lift, no singular pitch:
// counted at run time, no block leaves them): 4045 / 8. The unmodified function, both sides of
// every branch, counts 6485. FMA contraction lowers the instruction count, not the work.
// The batch step's input check (every entry finite) on the active ISA's lanes, four vectors of
// accumulators, instead of Eigen's sum outside the pass: BatchRollout/48 per candidate, CPU
// medians of 5, main and this tree alternated at load 8-9: default build 1.88 -> 1.82 and 1.87 ->
// 1.81 us, -DMMS_NATIVE_ARCH=ON 1.80 -> 1.76 and 1.80 -> 1.76 us (default within 3 % of native).
#include <benchmark/benchmark.h>

#include <array>
#include <vector>

#include "isa_label.hpp"
#include "mms/dynamics.hpp"

using namespace mms::dynamics;

namespace {
struct Setup {
    Aerosonde model = make_aerosonde(2.0);
    TrimResult<Aerosonde> trimmed = trim(model, TrimTarget{});
    // A second start, away from the first's special values: heading 120 deg (psi outside the
    // lanes' small-angle sincos) and 1050 m (mid-way between two of the atmosphere's 100 m nodes;
    // 1000 m is a node, so candidates starting there straddle it).
    TrimResult<Aerosonde> turned = trim(model, TrimTarget{.altitude = 1050.0, .heading = 120.0 * mms::pi / 180.0});
    // A steady 5 m/s wind (from the south-west, NED (3, 4, 0)): the derivative then rotates the
    // wind into body axes, which it skips in still air.
    Aerosonde windy =
        make_aerosonde(2.0, Environment{Atmosphere::isa(), Wind{mms::Vec3(3.0, 4.0, 0.0), mms::Vec3::Zero()}});
};
const Setup& setup()
{
    static const Setup s;
    return s;
}

// The NMPC's command profile shape (eq. 13): a linear ramp from the trim command.
struct Ramp {
    Aerosonde::Control u0, slope;
    Aerosonde::Control operator()(double t) const { return u0 + t * slope; }
};
} // namespace

static void BM_AerosondeDerivative(benchmark::State& st)
{
    const auto& s = setup();
    Aerosonde::State x = s.trimmed.state;
    const Aerosonde::Control u = s.trimmed.control;
    for (auto _ : st) {
        benchmark::DoNotOptimize(x);
        Aerosonde::State xd = s.model.derivative(x, u);
        benchmark::DoNotOptimize(xd);
    }
    st.SetItemsProcessed(st.iterations());
}
BENCHMARK(BM_AerosondeDerivative);

static void BM_AerosondeDerivativeUnchecked(benchmark::State& st)
{
    const auto& s = setup();
    Aerosonde::State x = s.trimmed.state;
    const Aerosonde::Control u = s.trimmed.control;
    for (auto _ : st) {
        benchmark::DoNotOptimize(x);
        Aerosonde::State xd = s.model.derivative_unclamped(x, u);
        benchmark::DoNotOptimize(xd);
    }
    st.SetItemsProcessed(st.iterations());
}
BENCHMARK(BM_AerosondeDerivativeUnchecked);

static void BM_AerosondeDerivativeBatch48(benchmark::State& st)
{
    const auto& s = setup();
    const int n = 48;
    Aerosonde::StateBatch x(13, n), xd(13, n);
    Aerosonde::ControlBatch u(4, n);
    mms::Rng rng(1);
    for (int k = 0; k < n; ++k) {
        x.col(k) = s.trimmed.state;
        x(idx::q, k) += rng.uniform(-0.1, 0.1);
        u.col(k) = s.trimmed.control;
        u(idx::elevator, k) += rng.uniform(-0.05, 0.05);
    }
    for (auto _ : st) {
        derivative_batch(s.model, x, u, xd);
        benchmark::DoNotOptimize(xd.data());
        benchmark::ClobberMemory();
    }
    st.SetItemsProcessed(st.iterations() * n);
}
BENCHMARK(BM_AerosondeDerivativeBatch48);

static void BM_AerosondeRollout40(benchmark::State& st)
{
    const auto& s = setup();
    const Ramp prof{s.trimmed.control, Aerosonde::Control(0.2, -0.1, 0.05, 0.1)};
    std::array<Aerosonde::State, 41> buf;
    for (auto _ : st) {
        const auto xf = rollout(s.model, s.trimmed.state, prof, 0.025, 40, std::span(buf));
        benchmark::DoNotOptimize(xf);
        benchmark::ClobberMemory();
    }
    st.SetItemsProcessed(st.iterations());
}
BENCHMARK(BM_AerosondeRollout40)->Unit(benchmark::kMicrosecond);

static void BM_AerosondeRollout40Population48(benchmark::State& st)
{
    const auto& s = setup();
    std::vector<Ramp> pop;
    mms::Rng rng(3);
    for (int k = 0; k < 48; ++k)
        pop.push_back({s.trimmed.control, Aerosonde::Control(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1),
                                                             rng.uniform(-1, 1))});
    std::vector<Aerosonde::State> buf(41 * 48);
    for (auto _ : st) {
        for (int k = 0; k < 48; ++k)
            rollout(s.model, s.trimmed.state, pop[static_cast<std::size_t>(k)], 0.025, 40,
                    std::span(buf).subspan(static_cast<std::size_t>(k) * 41, 41));
        benchmark::DoNotOptimize(buf.data());
        benchmark::ClobberMemory();
    }
    st.SetItemsProcessed(st.iterations() * 48);
}
BENCHMARK(BM_AerosondeRollout40Population48)->Unit(benchmark::kMicrosecond);

static void BM_AerosondeRk4Batch48x40(benchmark::State& st)
{
    const auto& s = setup();
    const int n = 48;
    Aerosonde::StateBatch x0(13, n), x(13, n);
    Aerosonde::ControlBatch u(4, n);
    x0.colwise() = s.trimmed.state;
    u.colwise() = s.trimmed.control;
    Rk4Batch<Aerosonde> integ(n);
    for (auto _ : st) {
        x = x0;
        for (int k = 0; k < 40; ++k) integ.step(s.model, x, u, 0.025);
        benchmark::DoNotOptimize(x.data());
        benchmark::ClobberMemory();
    }
    st.SetItemsProcessed(st.iterations() * n);
}
BENCHMARK(BM_AerosondeRk4Batch48x40)->Unit(benchmark::kMicrosecond);

static void BM_PointMassRollout40(benchmark::State& st)
{
    const PointMass m;
    PointMass::State x0;
    x0 << 0, 0, -1000, 25, 0, 0;
    auto prof = [](double t) { return PointMass::Control(0.3 * t, 1.0, 0.5); };
    std::array<PointMass::State, 41> buf;
    for (auto _ : st) {
        const auto xf = rollout(m, x0, prof, 0.025, 40, std::span(buf));
        benchmark::DoNotOptimize(xf);
        benchmark::ClobberMemory();
    }
    st.SetItemsProcessed(st.iterations());
}
BENCHMARK(BM_PointMassRollout40)->Unit(benchmark::kMicrosecond);

// The NMPC's batch rollout (nmpc.hpp run_block): 48 candidates (the paper's GA population), a
// different ramp each, 1 s = 40 RK4 steps at 40 Hz through Rk4Batch -> FixedWing::derivative_batch
// (the structure-of-arrays lanes path). per_candidate_us is the figure the floor is on
// (<= 2 us); the scalar figure is BM_AerosondeRollout40 / ScalarRollout/48 below. flops_per_s =
// derivatives_per_s x flops_per_derivative: divide by PeakMulAdd's flops_per_s for the fraction
// of the arithmetic limit.
// 4045 / 8, default AeroSim Aerosonde, -march=native (AVX-512) build, with the atmosphere's series
// and the alpha_dot loop in closed form (4109 / 8 before it; 567 was a whole-function count
// taken before the short forms existed).
constexpr double flops_per_derivative = 506.0;
// What a rollout also computes of every state it passes: nothing (the figure above), the air data
// in a pass of its own (air_data_batch of each state, then the step: the NMPC's samples before
// the fused step), or taken from the step's first stage (rk4_step_batch with an air data output,
// into a second state batch: what the NMPC's rollout runs). Per candidate, CPU time, medians of 5,
// this AVX-512 machine loaded by other jobs: default build 1.87-1.91 (none), 2.09-2.14
// (separate), 2.00 us (from_step); -DMMS_NATIVE_ARCH=ON 1.78-1.81, 2.01-2.02, 1.88-1.89 us.
enum class AirData { none, separate, from_step };
static void batch_rollout(benchmark::State& st, const TrimResult<Aerosonde>& start, const Aerosonde& model,
                          AirData air_data = AirData::none)
{
    const auto n = static_cast<Eigen::Index>(st.range(0));
    Aerosonde::StateBatch x(13, n), x_next(13, n);
    Aerosonde::AirDataBatch air(Aerosonde::air_row::count, n);
    Aerosonde::ControlBatch u(4, n), slope(4, n);
    mms::Rng rng(3);
    for (Eigen::Index k = 0; k < n; ++k)
        for (int i = 0; i < 4; ++i) slope(i, k) = rng.uniform(-0.2, 0.2);
    Rk4Batch<Aerosonde> integ(n);
    for (auto _ : st) {
        x.colwise() = start.state;
        for (int k = 0; k < 40; ++k) {
            const double tau = (k + 0.5) * 0.025;
            u.noalias() = tau * slope; // the harness's ramps as one array expression, not per column
            u.colwise() += start.control;
            if (air_data == AirData::from_step) {
                model.rk4_step_batch(x, x_next, u, 0.025, air);
                x.swap(x_next);
                continue;
            }
            if (air_data == AirData::separate) model.air_data_batch(x, air);
            integ.step(model, x, u, 0.025);
        }
        benchmark::DoNotOptimize(x.data());
        benchmark::DoNotOptimize(air.data());
        benchmark::ClobberMemory();
    }
    st.SetItemsProcessed(st.iterations() * n);
    st.SetLabel(mms::bench::isa_label());
    st.counters["per_candidate_us"] = benchmark::Counter(static_cast<double>(st.iterations() * n) * 1e-6,
                                                         benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
    st.counters["derivatives_per_s"] =
        benchmark::Counter(static_cast<double>(st.iterations() * n * 160), benchmark::Counter::kIsRate);
    st.counters["rollouts_per_s"] =
        benchmark::Counter(static_cast<double>(st.iterations() * n), benchmark::Counter::kIsRate);
    st.counters["flops_per_derivative"] = flops_per_derivative;
    st.counters["flops_per_s"] = benchmark::Counter(
        static_cast<double>(st.iterations() * n * 160) * flops_per_derivative, benchmark::Counter::kIsRate);
}
static void BM_BatchRollout(benchmark::State& st) { batch_rollout(st, setup().trimmed, setup().model); }
static void BM_BatchRolloutTurned(benchmark::State& st) { batch_rollout(st, setup().turned, setup().model); }
static void BM_BatchRolloutWindy(benchmark::State& st) { batch_rollout(st, setup().trimmed, setup().windy); }
BENCHMARK(BM_BatchRollout)->Name("BatchRollout")->Arg(48)->Arg(8)->Arg(16)->Unit(benchmark::kMicrosecond);
// The same from the second start: the figure for a heading and altitude in general position.
BENCHMARK(BM_BatchRolloutTurned)->Name("BatchRollout/heading120_1050m")->Arg(48)->Unit(benchmark::kMicrosecond);
// And in a steady wind (the still-air short form not taken).
BENCHMARK(BM_BatchRolloutWindy)->Name("BatchRollout/wind5ms")->Arg(48)->Unit(benchmark::kMicrosecond);
// With every state's air data, as the NMPC scores them: in a pass of its own, or from the step.
static void BM_BatchRolloutAirSeparate(benchmark::State& st)
{
    batch_rollout(st, setup().trimmed, setup().model, AirData::separate);
}
static void BM_BatchRolloutAirFromStep(benchmark::State& st)
{
    batch_rollout(st, setup().trimmed, setup().model, AirData::from_step);
}
BENCHMARK(BM_BatchRolloutAirSeparate)->Name("BatchRollout/air_data_separate")->Arg(48)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_BatchRolloutAirFromStep)->Name("BatchRollout/air_data_from_step")->Arg(48)->Unit(benchmark::kMicrosecond);

// The same 48 candidates column by column through the scalar derivative (the pre-batch path).
static void BM_ScalarRollout(benchmark::State& st)
{
    const auto& s = setup();
    const auto n = static_cast<Eigen::Index>(st.range(0));
    Aerosonde::StateBatch x(13, n);
    Aerosonde::ControlBatch slope(4, n);
    mms::Rng rng(3);
    for (Eigen::Index k = 0; k < n; ++k)
        for (int i = 0; i < 4; ++i) slope(i, k) = rng.uniform(-0.2, 0.2);
    for (auto _ : st) {
        for (Eigen::Index c = 0; c < n; ++c) {
            Aerosonde::State xc = s.trimmed.state;
            for (int k = 0; k < 40; ++k) {
                const Aerosonde::Control uc = s.trimmed.control + ((k + 0.5) * 0.025) * slope.col(c);
                xc = Rk4{}.step(s.model, xc, uc, 0.025);
            }
            x.col(c) = xc;
        }
        benchmark::DoNotOptimize(x.data());
        benchmark::ClobberMemory();
    }
    st.SetItemsProcessed(st.iterations() * n);
    st.counters["per_candidate_us"] = benchmark::Counter(static_cast<double>(st.iterations() * n) * 1e-6,
                                                         benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
    st.counters["derivatives_per_s"] =
        benchmark::Counter(static_cast<double>(st.iterations() * n * 160), benchmark::Counter::kIsRate);
    st.counters["rollouts_per_s"] =
        benchmark::Counter(static_cast<double>(st.iterations() * n), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_ScalarRollout)->Name("ScalarRollout")->Arg(48)->Unit(benchmark::kMicrosecond);

// Arithmetic limit of this build: independent multiply-add chains, scalar and 2/4/8-wide (2 =
// SSE2, the baseline x86-64 target; 4 = AVX2, 8 = AVX-512 under -march=native, else split into
// SSE2 halves), 16 chains to cover latency. flops_per_s = 2 flops (mul + add, or one FMA) x
// chains x lanes per iteration. "scalar" is scalar source: the compiler may still pack it.
template <int Lanes>
static void BM_PeakMulAdd(benchmark::State& st)
{
    using V = Eigen::Array<double, Lanes, 1>;
    std::array<V, 16> acc;
    for (std::size_t i = 0; i < acc.size(); ++i) acc[i] = V::Constant(1.0 + 1e-3 * static_cast<double>(i));
    V a = V::Constant(0.999999), b = V::Constant(1e-7);
    benchmark::DoNotOptimize(a);
    benchmark::DoNotOptimize(b);
    constexpr int inner = 256;
    for (auto _ : st) {
        for (int r = 0; r < inner; ++r)
            for (auto& v : acc) v = v * a + b;
        benchmark::DoNotOptimize(acc);
    }
    st.counters["flops_per_s"] =
        benchmark::Counter(static_cast<double>(st.iterations()) * inner * 16 * Lanes * 2, benchmark::Counter::kIsRate);
}
BENCHMARK(BM_PeakMulAdd<1>)->Name("PeakMulAdd/scalar");
BENCHMARK(BM_PeakMulAdd<2>)->Name("PeakMulAdd/simd2");
BENCHMARK(BM_PeakMulAdd<4>)->Name("PeakMulAdd/simd4");
BENCHMARK(BM_PeakMulAdd<8>)->Name("PeakMulAdd/simd8");
