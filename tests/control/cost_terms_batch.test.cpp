// The cost terms' batch form (StageBlock, BatchCostTerm, control/cost_terms.hpp): every built-in
// term scores a block of candidates as its stage() scores each one (bit for bit; 1e-14 relative
// in a build that may contract to FMA, which may contract the two forms apart), a
// term with only the per-stage form is adapted, and an NMPC whose cost has only the per-stage
// form solves to the same decision as the batch form, whatever the thread count.
#include <catch2/catch.hpp>

#include <array>
#include <cmath>
#include <limits>
#include <random>
#include <span>
#include <vector>

#include "mms/control.hpp"
#include "mms/dynamics.hpp"
#include "mms/guidance/reference.hpp"
#include "mms/optim.hpp"
#include "mms/terrain/elevation_grid.hpp"

using namespace mms;
using namespace mms::control;

namespace cost_batch_test {

/// A block of `n` random candidates around a reference point in a right turn, with the raw
/// state, command and slope columns the block points to.
struct RandomBlock {
    static constexpr std::size_t nx = 13, nu = 4;
    std::vector<FlightSample> flight;
    std::vector<double> state, control, slope;
    ReferencePoint ref;
    int k = 7;

    RandomBlock(std::size_t n, std::uint64_t seed, double course)
    {
        std::mt19937_64 rng(seed);
        std::uniform_real_distribution<double> U(-1.0, 1.0);
        ref.position_ned = Vec3(100.0, -40.0, -1000.0);
        ref.course = course;
        ref.climb = 0.02;
        ref.airspeed = 20.0;
        ref.course_rate = 0.19;
        for (std::size_t c = 0; c < n; ++c) {
            FlightSample f;
            f.position_ned = ref.position_ned + Vec3(30.0 * U(rng), 30.0 * U(rng), 10.0 * U(rng));
            f.velocity_ned = Vec3(20.0 * U(rng), 20.0 * U(rng), 2.0 * U(rng));
            f.velocity_body = Vec3(20.0 + U(rng), U(rng), U(rng));
            f.rates_body = Vec3(0.6 * U(rng), 0.4 * U(rng), 0.4 * U(rng));
            f.phi = 0.9 * U(rng), f.theta = 0.4 * U(rng), f.psi = 3.0 * U(rng);
            f.airspeed = 20.0 + 3.0 * U(rng), f.alpha = 0.1 * U(rng), f.beta = 0.05 * U(rng);
            if (c % 2 == 0) f.course = 3.1 * U(rng), f.climb = 0.1 * U(rng); // else from velocity_ned
            // The bank's and pitch's sine and cosine as the NMPC's sampler fills them (the lanes',
            // here libm's off by an ulp) on every third candidate; the others' from libm.
            if (c % 3 == 0) {
                f.sin_phi = std::nextafter(std::sin(f.phi), 2.0), f.cos_phi = std::nextafter(std::cos(f.phi), 0.0);
                f.cos_theta = std::nextafter(std::cos(f.theta), 0.0);
            }
            flight.push_back(f);
            for (std::size_t i = 0; i < nx; ++i) state.push_back(U(rng));
            for (std::size_t i = 0; i < nu; ++i) control.push_back(0.5 * U(rng)), slope.push_back(U(rng));
        }
    }
    /// `trig`: the reference course's sine and cosine as the NMPC hands them (null: the terms take
    /// them); `shared`: the values the terms share (null: the batch forms make their own per chunk).
    [[nodiscard]] StageBlock block(const SinCos* trig = nullptr, SharedSampleValues* shared = nullptr) const
    {
        return StageBlock{.k = k,
                          .steps = 40,
                          .t_s = 0.175,
                          .dt = 0.025,
                          .flight = flight,
                          .state = state.data(),
                          .control = control.data(),
                          .slope = slope.data(),
                          .state_dim = nx,
                          .control_dim = nu,
                          .ref = ref,
                          .course_trig = trig,
                          .shared = shared};
    }
};

/// Where the compiler may contract to FMA (-march with FMA), the batch loop and stage() may be
/// contracted apart; without FMA the two forms are the same operations: equal bit for bit.
#if defined(__FMA__)
constexpr double tolerance = 1e-14;
#else
constexpr double tolerance = 0.0;
#endif

/// The worst relative difference between the batch form and stage() over the block's candidates.
template <class Term>
double worst_batch_error(const Term& term, const RandomBlock& data, const SinCos* trig = nullptr,
                         SharedSampleValues* shared = nullptr)
{
    const StageBlock b = data.block(trig, shared);
    std::vector<double> acc(b.size(), 0.0);
    control::detail::add_stage_costs(term, b, std::span<double>(acc));
    double worst = 0.0;
    for (std::size_t c = 0; c < b.size(); ++c) {
        const double one = static_cast<double>(term.stage(b.stage(c)));
        INFO("candidate " << c << ": batch " << acc[c] << ", stage " << one);
        REQUIRE(std::isfinite(one));
        worst = std::max(worst, std::abs(acc[c] - one) / std::max(std::abs(one), 1e-300));
    }
    return worst;
}

/// A user's term with the per-stage form only.
struct BelowFloor {
    double floor_m = 1002.0, weight = 3.0;
    double stage(const Stage& s) const { return std::max(0.0, floor_m + s.flight.position_ned.z()) * weight; }
};

/// A cost that hides its batch form: the NMPC then scores it stage by stage.
template <class Cost>
struct PerStageOnly {
    Cost cost;
    double stage(const Stage& s) const { return cost.stage(s); }
    void validate() const { cost.validate(); }
    void begin_solve(const SolveStart& s) { cost.begin_solve(s); }
};

/// A misspelled batch form (not const): PartialBatchCostTerm catches it.
struct MutableBatch {
    double stage(const Stage&) const { return 0.0; }
    void add_stage_costs(const StageBlock&, std::span<double>) {}
};

// The test cases stay in the namespace: this file shares a unity translation unit with others.

TEST_CASE("cost terms: the batch form scores each candidate as stage() does", "[control][cost][batch]")
{
    STATIC_REQUIRE(BatchCostTerm<TrackingCost>);
    STATIC_REQUIRE(BatchCostTerm<AttitudeTracking>);
    STATIC_REQUIRE(BatchCostTerm<PositionTracking>); // the path axes' cos/sin once per block
    STATIC_REQUIRE(!BatchCostTerm<BelowFloor>);
    STATIC_REQUIRE(PartialBatchCostTerm<MutableBatch>);
    STATIC_REQUIRE(!PartialBatchCostTerm<BelowFloor>);

    // A sloped grid under the block (heights 0 .. 80 m) and off it on one side (east < 0).
    std::vector<float> heights(20 * 20);
    for (std::size_t i = 0; i < heights.size(); ++i) heights[i] = static_cast<float>(4 * (i % 20) + 2 * (i / 20));
    const terrain::ElevationGrid valley(terrain::GridGeometry{0.0, -45.0, 10.0, 10.0, 20, 20}, std::move(heights));
    // Both course regimes: near north and near +-pi (where the course difference wraps).
    const double course = GENERATE(0.3, 3.1);
    const RandomBlock data(48, 11, course);
    // The receding weight set switches every re-centring and bend on: each hoisted value is used.
    AerosondeTrackingWeights w = AerosondeTrackingWeights::for_solve_rate(10.0);
    w.effort_about_applied = true;
    TrackingCost cost = aerosonde_tracking_cost(Eigen::Vector4d(0.0, 0.05, 0.0, 0.4), &valley, -1e6, w, 0.04);
    cost.get<TerrainClearance>().margin_m = 2000.0; // every candidate inside the margin: the quadratic part
    std::vector<ReferencePoint> window(41, data.ref);
    for (std::size_t k = 0; k < window.size(); ++k) window[k].course_rate = 0.19 + 0.001 * static_cast<double>(k);
    const std::array<double, 4> applied{0.01, 0.04, -0.02, 0.45};
    cost.begin_solve(SolveStart{0.0, data.flight[0], applied, window});

    CHECK(worst_batch_error(cost, data) <= tolerance);
    // The position error in both axes sets: the path axes rotate by the reference course (the
    // receding set's), the NED axes do not.
    REQUIRE(cost.get<PositionTracking>().axes == PositionAxes::path);
    CHECK(worst_batch_error(cost.get<PositionTracking>(), data) <= tolerance);
    CHECK(worst_batch_error(PositionTracking{Vec3(1.0, 5.0, 2.0), PositionAxes::ned}, data) <= tolerance);
    CHECK(worst_batch_error(cost.get<CourseClimbTracking>(), data) <= tolerance);
    CHECK(worst_batch_error(cost.get<AttitudeTracking>(), data) <= tolerance);
    CHECK(worst_batch_error(cost.get<AirspeedHold>(), data) <= tolerance);
    CHECK(worst_batch_error(cost.get<RateLimits>(), data) <= tolerance);
    CHECK(worst_batch_error(cost.get<CommandEffort>(), data) <= tolerance);
    CHECK(worst_batch_error(cost.get<SlopeEffort>(), data) <= tolerance);
    CHECK(worst_batch_error(cost.get<TerrainClearance>(), data) <= tolerance);
    // With the course's sine and cosine taken once per solve and step (the NMPC's blocks): the
    // same costs (the bent references and the path axes read them).
    const SinCos trig = SinCos::of(data.ref.course);
    CHECK(worst_batch_error(cost, data, &trig) <= tolerance);
    CHECK(worst_batch_error(cost.get<PositionTracking>(), data, &trig) <= tolerance);
    CHECK(worst_batch_error(cost.get<CourseClimbTracking>(), data, &trig) <= tolerance);
    CHECK(worst_batch_error(cost.get<AirspeedHold>(), data, &trig) <= tolerance);
    // Limits the block's banks (|phi| < 0.9) and pitches (|theta| < 0.4) cross, and the default's.
    STATIC_REQUIRE(BatchCostTerm<AttitudeLimits>);
    CHECK(worst_batch_error(AttitudeLimits{0.3, 0.1, 2.0}, data) <= tolerance);
    CHECK(worst_batch_error(cost.get<AttitudeLimits>(), data) <= tolerance);
    // The window's cached bank at step k, and a point the cache does not hold (computed).
    RandomBlock off = data;
    off.ref.course_rate = -0.3;
    CHECK(worst_batch_error(cost.get<AttitudeTracking>(), off) <= tolerance);
    // The 1 Hz set (no bends, no re-centring), and a user's per-stage term inside the sum.
    const auto plain = with_term(aerosonde_tracking_cost(Eigen::Vector4d(0.0, 0.05, 0.0, 0.4)), BelowFloor{});
    CHECK(worst_batch_error(plain, data) <= tolerance);
    CHECK(worst_batch_error(BelowFloor{}, data) == 0.0);
}

TEST_CASE("cost terms: the values the terms share (SharedSampleValues) score as each term's own",
          "[control][cost][batch]")
{
    // The default 2 Hz set: the climb bend (course/climb and pitch terms) and the bank's sine and
    // cosine (pitch offset, reference turn) are each taken by two terms.
    const AerosondeTrackingWeights w = AerosondeTrackingWeights::for_solve_rate(2.0);
    REQUIRE((w.pitch_from_measured_alpha && w.rates_about_reference_turn && w.convergence_time_s > 0.0));
    TrackingCost cost = aerosonde_tracking_cost(Eigen::Vector4d(0.0, 0.05, 0.0, 0.4), nullptr, 0.0, w, 0.04);
    // 150 candidates: CostSum's chunks of 64, 64 and 22, each with its own shared values.
    STATIC_REQUIRE(SharedSampleValues::capacity == 64);
    const RandomBlock big(150, 23, 0.3);
    std::vector<ReferencePoint> window(41, big.ref);
    cost.begin_solve(SolveStart{0.0, big.flight[0], std::array<double, 4>{0.0, 0.05, 0.0, 0.4}, window});
    CHECK(worst_batch_error(cost, big) <= tolerance);

    // The terms in turn on one block's shared values: each reads what the one before filled, and
    // a term with another convergence time (another bend) must not read the first one's.
    const RandomBlock data(40, 29, 3.1);
    SharedSampleValues shared;
    const auto& attitude = cost.get<AttitudeTracking>();
    CHECK(worst_batch_error(attitude, data, nullptr, &shared) <= tolerance); // fills bends and cosines
    CHECK(worst_batch_error(cost.get<CourseClimbTracking>(), data, nullptr, &shared) <= tolerance);
    CHECK(worst_batch_error(cost.get<RateLimits>(), data, nullptr, &shared) <= tolerance);
    CourseClimbTracking slower = cost.get<CourseClimbTracking>();
    slower.convergence_time_s = 7.0;
    slower.climb_weight = 1e6; // the bend's share of the cost far above the course's rounding
    CHECK(worst_batch_error(slower, data, nullptr, &shared) <= tolerance);
    CHECK(worst_batch_error(attitude, data, nullptr, &shared) <= tolerance); // back to the first bend
    // Both in one sum, and a sum inside a sum (the inner one reads the outer one's values).
    const CostSum<CourseClimbTracking, AttitudeTracking, RateLimits> mixed(slower, attitude, cost.get<RateLimits>());
    CHECK(worst_batch_error(mixed, big) <= tolerance);
    const CostSum<TrackingCost, CourseClimbTracking> nested(cost, slower);
    CHECK(worst_batch_error(nested, big) <= tolerance);
}

TEST_CASE("cost terms: the effort terms' batch form with an infinite weight and held controls",
          "[control][cost][batch]")
{
    // 13 candidates (a chunk of eight and a short one); control 1 held (slope and command on the
    // nominal: e = 0, where an infinite weight must give 0, not inf * 0 = NaN) in every other one.
    RandomBlock data(13, 5, 0.0);
    const Eigen::Vector4d nominal(0.01, -0.03, 0.0, 0.4);
    for (std::size_t c = 0; c < 13; c += 2) data.slope[c * 4 + 1] = 0.0, data.control[c * 4 + 1] = nominal[1];
    data.slope[4 * 4 + 2] = -0.0;
    const SlopeEffort held{Eigen::Vector4d(1.0, std::numeric_limits<double>::infinity(), 2.0, 0.0)};
    CommandEffort effort;
    effort.weight = held.weight;
    effort.nominal = nominal;
    // The held candidates finite, the others infinite, and the batch form equal to stage().
    const StageBlock b = data.block();
    std::vector<double> slope_acc(b.size(), 0.0), effort_acc(b.size(), 0.0);
    held.add_stage_costs(b, slope_acc);
    effort.add_stage_costs(b, effort_acc);
    for (std::size_t c = 0; c < b.size(); ++c) {
        INFO("candidate " << c);
        CHECK(std::isfinite(slope_acc[c]) == (c % 2 == 0));
        CHECK(std::isfinite(effort_acc[c]) == (c % 2 == 0));
        CHECK(slope_acc[c] == held.stage(b.stage(c)));
        CHECK(effort_acc[c] == effort.stage(b.stage(c)));
    }
    // Finite weights (the unconditional form): still stage()'s value, and the same with a nominal.
    const SlopeEffort finite{Eigen::Vector4d(1.0, 3.0, 2.0, 0.0)};
    effort.weight = finite.weight;
    CHECK(worst_batch_error(finite, data) <= tolerance);
    CHECK(worst_batch_error(effort, data) <= tolerance);
}

TEST_CASE("cost terms: a size mismatch in the batch form is an mms::Error naming the term", "[control][cost][batch]")
{
    const RandomBlock data(4, 3, 0.0);
    StageBlock b = data.block();
    b.control_dim = 3; // a 3-control model against 4 weights
    std::vector<double> acc(b.size(), 0.0);
    CommandEffort effort;
    effort.weight = Eigen::Vector4d::Ones();
    CHECK_THROWS_WITH(effort.add_stage_costs(b, acc), Catch::Contains("CommandEffort: 4 weights for 3 controls"));
    CHECK_THROWS_WITH(SlopeEffort{Eigen::Vector4d::Ones()}.add_stage_costs(b, acc),
                      Catch::Contains("SlopeEffort: 4 weights for 3 controls"));
}

TEST_CASE("nmpc: a cost with only the per-stage form solves as its batch form does, on 1 and 2 threads",
          "[control][cost][batch][nmpc]")
{
    const dynamics::Aerosonde model = dynamics::make_aerosonde();
    dynamics::TrimTarget tt;
    tt.airspeed = 20.0;
    tt.altitude = 1000.0;
    tt.turn_radius = 103.4;
    const auto trim = dynamics::trim(model, tt);
    REQUIRE(static_cast<bool>(trim));
    std::vector<planning::Waypoint> wp;
    for (double t = 0.0; t <= 20.0; t += 0.25) {
        const double chi = 20.0 * t / 103.4;
        wp.push_back({t, Vec3(103.4 * std::sin(chi), 103.4 * (1.0 - std::cos(chi)), 1000.0), wrap_pi(chi), 0.0, 20.0});
    }
    const planning::Path path(wp, wp);
    dynamics::Aerosonde::State x0 = trim.state;
    x0[dynamics::idx::x] = 0.0, x0[dynamics::idx::y] = -3.0, x0[dynamics::idx::z] = -998.0;
    const auto w = AerosondeTrackingWeights::for_solve_rate(10.0);
    const TrackingCost cost = aerosonde_tracking_cost(trim.control, nullptr, 0.0, w, trim.alpha);
    optim::GeneticAlgorithmSettings g;
    g.population = 48;
    g.seed = 3;
    guidance::PathReference pref(path);
    guidance::ReferenceWindow window;
    ThreadPool pool(2);
    auto solve = [&](auto c, ThreadPool* p) {
        Nmpc ctl(model, optim::GeneticAlgorithm<>(g), std::move(c), paper_nmpc_settings(20), p);
        ctl.reset(0.0, trim.control);
        pref.fill(0.0, Vec3(x0[9], x0[10], x0[11]), ctl.steps(), ctl.dt(), window);
        const auto& s = ctl.solve(0.0, x0, window);
        return std::pair(s.result.cost, Eigen::VectorXd(s.result.x));
    };
    const auto [batch_cost, batch_x] = solve(cost, nullptr);
    const auto [stage_cost, stage_x] = solve(PerStageOnly<TrackingCost>{cost}, nullptr);
    const auto [batch2_cost, batch2_x] = solve(cost, &pool);
    REQUIRE(std::isfinite(batch_cost));
    // The same sums in the same order: equal up to a contraction the compiler may make apart.
    CHECK(std::abs(batch_cost - stage_cost) <= 1e-12 * batch_cost);
    CHECK((batch_x - stage_x).cwiseAbs().maxCoeff() <= 1e-9);
    CHECK(batch_cost == batch2_cost); // thread count: bit for bit
    CHECK(batch_x == batch2_x);
}

} // namespace cost_batch_test
