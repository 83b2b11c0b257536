// NMPC fallback: when no candidate has a finite cost (terrain above the aircraft over
// the whole horizon, an obstacle enveloping it) the controller flies the least-violating candidate
// with the hard terms softened — never the stale command — reports it as NmpcMode::fallback with
// the constraints it had to violate, and does so bit-identically on 1 and 2 threads. When not even
// a soft cost is finite, the Aerosonde's safety command is ramped to (a model without one holds).
#include <catch2/catch.hpp>

#include <cmath>
#include <limits>

#include "fixtures.hpp"
#include "mms/control.hpp"
#include "mms/control/concepts.hpp"
#include "mms/guidance/reference.hpp"

using namespace mms;
using namespace mms::control;
namespace t = mms::test;

namespace {

/// A flat grid 4 km square about the origin at `height_m` (above the aircraft: every horizon hits it).
terrain::ElevationGrid fb_flat_grid(double height_m)
{
    const int n = 41;
    return terrain::ElevationGrid(terrain::GridGeometry{-2000.0, -2000.0, 100.0, 100.0, n, n},
                                  std::vector<float>(static_cast<std::size_t>(n) * n, static_cast<float>(height_m)));
}

/// A term that is +inf everywhere and cannot be softened (no violation()): nothing to rank.
struct FbAlwaysInfinite {
    double stage(const Stage&) const noexcept { return std::numeric_limits<double>::infinity(); }
};

/// Half of SoftConstraint: a misspelled violation() must be caught, not leave the barrier hard.
struct FbMisspelledSoft {
    static constexpr ConstraintKind hard_constraint = ConstraintKind::other;
    double stage(const Stage&) const noexcept { return 0.0; }
    double violaton(const Stage&) const noexcept { return 0.0; }
};
static_assert(PartialSoftConstraint<FbMisspelledSoft> && !SoftConstraint<FbMisspelledSoft>);
static_assert(SoftConstraint<TerrainClearance> && SoftConstraint<FeatureTerm>);
struct FbMisspelledSafety : dynamics::PointMass {
    Control safety_command() const { return Control::Zero(); } // no state argument
};
static_assert(dynamics::PartialSafetyCommand<FbMisspelledSafety> && dynamics::SafetyCommand<dynamics::Aerosonde>);
static_assert(ModeReport<NmpcSolution<dynamics::Aerosonde>> && SolveReport<NmpcSolution<dynamics::Aerosonde>>);

/// The Aerosonde at its 20 m/s level trim, 1000 m, heading north on a straight level path.
struct FbAerosonde {
    dynamics::Aerosonde model = dynamics::make_aerosonde();
    dynamics::TrimResult<dynamics::Aerosonde> trim = dynamics::trim(model, dynamics::TrimTarget{20.0, 1000.0});
    dynamics::Aerosonde::State x0 = [this] {
        auto x = trim.state;
        x[dynamics::idx::x] = 0.0, x[dynamics::idx::y] = 0.0, x[dynamics::idx::z] = -1000.0;
        return x;
    }();
    planning::Path path = t::straight_path(Vec3(0, 0, 1000), 0.0, 0.0, 20.0, 30.0);
    guidance::ReferenceWindow window;

    template <class Ctl>
    const guidance::ReferenceWindow& fill(Ctl& ctl)
    {
        guidance::PathReference(path).fill(0.0, Vec3(0, 0, 1000), ctl.steps(), ctl.dt(), window);
        return window;
    }
    TrackingCost cost(const terrain::ElevationGrid* grid) const
    {
        return aerosonde_tracking_cost(trim.control, grid, 0.0, AerosondeTrackingWeights{}, trim.alpha);
    }
    /// The prediction of holding the trim command (what the controller used to do).
    dynamics::Aerosonde::State hold_end(int steps, double dt) const
    {
        auto x = x0;
        for (int k = 0; k < steps; ++k) x = dynamics::rk4_step(model, x, trim.control, dt);
        return x;
    }
};

double fb_altitude(const dynamics::Aerosonde::State& x) { return -x[dynamics::idx::z]; }

} // namespace

TEST_CASE("nmpc fallback: terrain above the whole horizon gives the least-violating climb, not a hold",
          "[control][nmpc][fallback]")
{
    FbAerosonde s;
    REQUIRE(static_cast<bool>(s.trim));
    const auto grid = fb_flat_grid(1010.0); // 10 m above the aircraft everywhere
    Nmpc ctl(s.model, t::small_ga(), s.cost(&grid), paper_nmpc_settings(10));
    ctl.reset(0.0, s.trim.control);
    const auto& sol = ctl.solve(0.0, s.x0, s.fill(ctl));
    CHECK_FALSE(static_cast<bool>(sol.result)); // the tracking search found nothing finite
    CHECK(sol.mode == NmpcMode::fallback);
    CHECK_FALSE(sol.held);
    CHECK(sol.violated == mask_of(ConstraintKind::terrain));
    CHECK(sol.reason() == "no_finite_cost: terrain");
    CHECK(std::isfinite(sol.violation_m_s));
    CHECK(sol.violation_m_s > 0.0);
    CHECK(sol.fallback_result.evaluations > 0);
    // Finite commands that are not the held trim, and a prediction that climbs above the hold's.
    bool differs = false;
    for (const auto& u : sol.commands) {
        REQUIRE(u.allFinite());
        differs = differs || (u - s.trim.control).cwiseAbs().maxCoeff() > 1e-3;
    }
    CHECK(differs);
    // The terrain escape (the nmpc.hpp header): the safety seed, wings level at full throttle and
    // pitching up, climbs 0.08 m over the 1 s horizon (the least-violating candidate of the search
    // climbed 0.96 m there, in a 43 deg bank pitched 2.4 deg down: the start of the spiral the
    // encounter campaign's terrain contacts ended in).
    const auto hold = s.hold_end(ctl.steps(), ctl.dt());
    const auto end = flight_sample(s.model, sol.predicted.back());
    INFO("fallback end altitude " << fb_altitude(sol.predicted.back()) << " m, hold " << fb_altitude(hold)
                                  << " m, bank " << rad_to_deg(end.phi) << " deg, pitch " << rad_to_deg(end.theta)
                                  << " deg");
    CHECK(fb_altitude(sol.predicted.back()) > fb_altitude(hold) + 0.05);
    CHECK(std::abs(end.phi) < deg_to_rad(5.0));
    CHECK(end.theta > s.trim.state[dynamics::idx::theta]); // pitching up from the level trim
    CHECK(sol.commands.back()[dynamics::idx::throttle] > 0.9 * s.model.control_upper()[dynamics::idx::throttle]);
}

TEST_CASE("nmpc fallback: an obstacle enveloping the aircraft is left by the shortest way", "[control][nmpc][fallback]")
{
    FbAerosonde s;
    FeatureTerm obstacle;
    obstacle.active = true;
    obstacle.obstacle_ned = Vec3(30.0, 5.0, -1000.0); // 30 m ahead, 5 m right: inside its 100 m radius
    obstacle.obstacle_radius_m = 100.0;
    Nmpc ctl(s.model, t::small_ga(), with_term(s.cost(nullptr), obstacle), paper_nmpc_settings(10));
    ctl.reset(0.0, s.trim.control);
    const auto& sol = ctl.solve(0.0, s.x0, s.fill(ctl));
    CHECK(sol.mode == NmpcMode::fallback);
    CHECK(sol.reason() == "no_finite_cost: obstacle");
    const auto dist = [&](const dynamics::Aerosonde::State& x) {
        return (Vec3(x[dynamics::idx::x], x[dynamics::idx::y], x[dynamics::idx::z]) - obstacle.obstacle_ned).norm();
    };
    CHECK(dist(sol.predicted.back()) > dist(s.hold_end(ctl.steps(), ctl.dt())) + 0.5);
}

TEST_CASE("nmpc fallback: a normal solve never reports it", "[control][nmpc][fallback]")
{
    FbAerosonde s;
    const auto grid = fb_flat_grid(500.0); // 500 m below: the barrier is there but never reached
    Nmpc ctl(s.model, t::small_ga(), s.cost(&grid), paper_nmpc_settings(10));
    ctl.reset(0.0, s.trim.control);
    for (double time : {0.0, 1.0}) {
        const auto& sol = ctl.solve(time, s.x0, s.fill(ctl));
        CHECK(static_cast<bool>(sol.result));
        CHECK(sol.mode == NmpcMode::tracking);
        CHECK(sol.reason().empty());
        CHECK(sol.violated == 0);
        CHECK_FALSE(sol.held);
        CHECK(sol.fallback_result.status == optim::OptimStatus::not_evaluated);
    }
}

TEST_CASE("nmpc fallback: bit-identical on 1 and 2 threads", "[control][nmpc][fallback][determinism]")
{
    FbAerosonde s;
    const auto grid = fb_flat_grid(1010.0);
    auto run = [&](std::size_t threads) {
        ThreadPool pool(threads);
        Nmpc ctl(s.model, t::small_ga(), s.cost(&grid), paper_nmpc_settings(10), &pool);
        ctl.reset(0.0, s.trim.control);
        const auto sol = ctl.solve(0.0, s.x0, s.fill(ctl)); // a copy: the controller dies here
        return sol;
    };
    const auto a = run(1), b = run(2);
    REQUIRE(a.mode == NmpcMode::fallback);
    CHECK(b.mode == a.mode);
    CHECK(a.fallback_result.x == b.fallback_result.x);
    CHECK(a.fallback_result.cost == b.fallback_result.cost);
    CHECK(a.violation_m_s == b.violation_m_s);
    CHECK(a.commands == b.commands);
    CHECK(a.predicted == b.predicted);
}

TEST_CASE("nmpc fallback: nothing rankable gives the safety command, or a hold without one",
          "[control][nmpc][fallback]")
{
    SECTION("Aerosonde: a ramp towards wings level, full throttle, climbing attitude")
    {
        FbAerosonde s;
        Nmpc ctl(s.model, t::small_ga(), with_term(s.cost(nullptr), FbAlwaysInfinite{}), paper_nmpc_settings(5));
        ctl.reset(0.0, s.trim.control);
        const auto& sol = ctl.solve(0.0, s.x0, s.fill(ctl));
        CHECK(sol.mode == NmpcMode::safety_command);
        CHECK(sol.held);
        CHECK((sol.violated & unscored_mask) != 0);
        CHECK(sol.reason() == "no_finite_cost: unscored");
        const auto target = s.model.safety_command(s.x0);
        CHECK((ctl.command(1.0) - target).cwiseAbs().maxCoeff() < 1e-12); // reached at T_c within the slope bounds
        CHECK((ctl.command(0.0) - s.trim.control).cwiseAbs().maxCoeff() < 1e-12); // continuous: no jump
    }
    SECTION("point mass (no SafetyCommand): the current command is held, and says so")
    {
        static_assert(!dynamics::SafetyCommand<dynamics::PointMass>);
        const auto x0 = t::point_mass_state(Vec3(0, 0, 1000), 20.0, 0.0);
        const dynamics::PointMass model;
        const dynamics::PointMass::Control u0(0.0, 1.0, t::point_mass_level_throttle(model, 20.0, 1000.0));
        Nmpc ctl(model, t::small_ga(), with_term(t::point_mass_cost(), FbAlwaysInfinite{}), t::point_mass_settings(5));
        ctl.reset(0.0, u0);
        guidance::ReferenceWindow w;
        guidance::PathReference(t::straight_path(Vec3(0, 0, 1000), 0.0, 0.0, 20.0, 30.0))
            .fill(0.0, Vec3(0, 0, 1000), ctl.steps(), ctl.dt(), w);
        const auto& sol = ctl.solve(0.0, x0, w);
        CHECK(sol.mode == NmpcMode::hold);
        CHECK(sol.held);
        for (const auto& u : sol.commands) CHECK((u - u0).cwiseAbs().maxCoeff() == 0.0);
    }
}

TEST_CASE("nmpc fallback: the point mass (no safety seed) finds the least-violating climb by search alone",
          "[control][nmpc][fallback]")
{
    const auto x0 = t::point_mass_state(Vec3(0, 0, 1000), 20.0, 0.0);
    const dynamics::PointMass model;
    const dynamics::PointMass::Control u0(0.0, 1.0, t::point_mass_level_throttle(model, 20.0, 1000.0));
    const auto grid = fb_flat_grid(1010.0);
    Nmpc ctl(model, t::small_ga(), with_term(t::point_mass_cost(), TerrainClearance{&grid, 50.0, 0.0, 1.0}),
             t::point_mass_settings(10));
    ctl.reset(0.0, u0);
    guidance::ReferenceWindow w;
    guidance::PathReference(t::straight_path(Vec3(0, 0, 1000), 0.0, 0.0, 20.0, 30.0))
        .fill(0.0, Vec3(0, 0, 1000), ctl.steps(), ctl.dt(), w);
    const auto& sol = ctl.solve(0.0, x0, w);
    CHECK(sol.mode == NmpcMode::fallback);
    CHECK(sol.reason() == "no_finite_cost: terrain");
    auto hold = x0;
    for (int k = 0; k < ctl.steps(); ++k) hold = dynamics::rk4_step(model, hold, u0, ctl.dt());
    CHECK(-sol.predicted.back()[2] > -hold[2] + 1.0);
}

TEST_CASE("safety command: the Aerosonde flown on it levels its wings and climbs", "[control][fallback][dynamics]")
{
    // The command of last resort must be safe on its own, not only as a seed: 20 s of it from the
    // trim rolled to 0.5 rad (the law re-evaluated every 40 Hz step, as a pilot would fly it).
    FbAerosonde s;
    auto x = s.x0;
    x[dynamics::idx::phi] = 0.5;
    double min_airspeed = 1e9;
    for (int k = 0; k < 800; ++k) {
        x = dynamics::rk4_step(s.model, x, s.model.safety_command(x), 0.025);
        min_airspeed = std::min(min_airspeed, flight_sample(s.model, x).airspeed);
    }
    const auto f = flight_sample(s.model, x);
    INFO("phi " << f.phi << " theta " << f.theta << " airspeed " << f.airspeed << " min " << min_airspeed << " alt "
                << fb_altitude(x));
    CHECK(std::abs(f.phi) < 0.05);
    CHECK(fb_altitude(x) > 1000.0 + 15.0); // measured +22 m (climbing ~1.1 m/s at the end)
    CHECK(min_airspeed > 18.0);            // measured 21 m/s: far from the stall
    CHECK(std::abs(f.rates_body.x()) < 0.05);
}

TEST_CASE("nmpc fallback: terrain rising ahead inside the barrier gives a climb at full throttle, not a dive",
          "[control][nmpc][fallback]")
{
    // A slope rising 30 % to the north (17 deg: steeper than the Aerosonde can climb), 45 m below
    // the aircraft where it is, with the barrier at 50 m: every candidate violates it, and the
    // least-violating one must gain height, wings level or rolling towards it, at full throttle
    // (the encounter campaign's terrain contacts ended in a -25..-50 deg dive at idle). Level and
    // from a 45 deg bank (those flights entered the fallback turning).
    FbAerosonde s;
    const int n = 41;
    std::vector<float> z(static_cast<std::size_t>(n) * n);
    for (int r = 0; r < n; ++r)
        for (int c = 0; c < n; ++c)
            z[static_cast<std::size_t>(r) * n + c] = static_cast<float>(955.0 + 0.3 * (-2000.0 + 100.0 * r));
    const terrain::ElevationGrid grid(terrain::GridGeometry{-2000.0, -2000.0, 100.0, 100.0, n, n}, std::move(z));
    for (const double bank : {0.0, deg_to_rad(45.0)}) {
        auto x0 = s.x0;
        x0[dynamics::idx::phi] = bank;
        Nmpc ctl(s.model, t::small_ga(),
                 aerosonde_tracking_cost(s.trim.control, &grid, 50.0, AerosondeTrackingWeights{}, s.trim.alpha),
                 paper_nmpc_settings(10));
        ctl.reset(0.0, s.trim.control);
        const auto& sol = ctl.solve(0.0, x0, s.fill(ctl));
        REQUIRE(sol.mode == NmpcMode::fallback);
        CHECK(sol.reason() == "no_finite_cost: terrain");
        const auto end = flight_sample(s.model, sol.predicted.back());
        auto hold = x0; // the trim command held from the same state
        for (int k = 0; k < ctl.steps(); ++k) hold = dynamics::rk4_step(s.model, hold, s.trim.control, ctl.dt());
        INFO("bank " << rad_to_deg(bank) << " deg: end altitude " << fb_altitude(sol.predicted.back()) << " m (hold "
                     << fb_altitude(hold) << "), pitch " << rad_to_deg(end.theta) << " deg, bank "
                     << rad_to_deg(end.phi) << " deg, throttle " << sol.commands.back()[dynamics::idx::throttle]);
        // Measured before the terrain escape: from wings level a -42.5 deg bank, -2.1 deg of pitch,
        // 34 % throttle; from 45 deg a -62.5 deg bank at 75 %.
        CHECK(fb_altitude(sol.predicted.back()) > fb_altitude(hold));
        CHECK(end.theta > 0.0);
        CHECK(std::abs(end.phi) <= std::max(std::abs(bank), deg_to_rad(5.0)));
        CHECK(sol.commands.back()[dynamics::idx::throttle] > 0.9 * s.model.control_upper()[dynamics::idx::throttle]);
    }
}
