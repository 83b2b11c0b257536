// Closed loop (mission::ClosedLoop) with the point-mass model as plant and prediction model:
// tracking of a straight line and of a constant-radius turn converges from an offset start, stop
// conditions say why the flight ended, and the observation/supervisor hooks are honoured.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstddef>
#include <string>

#include "control/fixtures.hpp"
#include "mms/control.hpp"
#include "mms/mission.hpp"

using namespace mms;
using namespace mms::control;
using namespace mms::mission;
namespace t = mms::test;

namespace {

template <class Ctl>
FlightLog fly(Ctl& ctl, const planning::Path& path, const dynamics::PointMass::State& x0, double duration,
              double settle = 10.0)
{
    ClosedLoopSettings cs;
    cs.duration_s = duration;
    cs.settle_s = settle;
    // The point mass flies no air mass (its airspeed is its speed): the estimator would see only
    // the sensors' noise, and these tests time the path exactly (the path's end at 8.0 s).
    cs.wind_estimation.source = WindSource::still_air;
    ClosedLoop loop(dynamics::PointMass{}, ctl, path, cs);
    const dynamics::PointMass m;
    return loop.run(x0, dynamics::PointMass::Control(0.0, 1.0, t::point_mass_level_throttle(m, x0[3], -x0[2])));
}

/// A supervisor using every optional hook.
struct Sup {
    int solves = 0;
    void before_solve(auto& ctx)
    {
        ++solves;
        ctx.controller.cost().template get<AirspeedHold>().weight = 2.0;
        if (solves == 2) ctx.events.add(ctx.t_s, "mode", "1");
    }
    int mode() const { return solves >= 2 ? 1 : 0; }
    std::vector<std::string> columns() const { return {"solves_n"}; }
    void log(const auto& view, std::span<double> out) const { out[0] = solves + 0.0 * view.t_s; }
    std::optional<std::string> stop(const auto& view) const
    {
        return view.t_s >= 3.0 ? std::optional<std::string>("collision") : std::nullopt;
    }
};

} // namespace

TEST_CASE("closed loop (point mass): a straight line is acquired from 30 m off and 10 m low", "[mission][closed_loop]")
{
    const auto path = t::straight_path(Vec3(0, 0, 1000), 0.3, 0.0, 20.0, 60.0);
    Nmpc ctl(dynamics::PointMass{}, t::small_ga(), t::point_mass_cost(), t::point_mass_settings(20));
    const Vec3 start = Vec3(0, 0, 1000) + Vec3(-30.0 * std::sin(0.3), 30.0 * std::cos(0.3), -10.0);
    const auto log = fly(ctl, path, t::point_mass_state(start, 20.0, 0.3), 30.0);
    REQUIRE(log.stop == StopReason::time_limit);
    // Initial error ~32 m; from 10 s on (measured: RMS 0.30 m, max 1.15 m, 0.09 m at 30 s).
    CHECK(log.rows.front().error().norm() > 25.0);
    CHECK(log.summary.rms_3d_m < 1.0);
    CHECK(log.summary.max_3d_m < 3.0);
    CHECK(log.summary.rms_path_distance_m < 1.0);
    CHECK(log.rows.back().error().norm() < 0.5);
    CHECK(log.summary.solves == 30);
    // The 30 m offset does not drift the timing: a re-sync (if any) comes only once the aircraft
    // is back near the path's line and behind or ahead along it, never during the acquisition.
    CHECK(log.summary.resyncs <= 1);
    for (const auto& e : log.events.events) {
        if (e.kind != "resync") continue;
        const auto& row = log.rows.at(static_cast<std::size_t>(std::lround(e.t_s * 40.0)));
        const Vec3 off = row.position - Vec3(0, 0, 1000);
        const double across = -std::sin(0.3) * off.x() + std::cos(0.3) * off.y();
        INFO("re-sync at " << e.t_s << " s, " << across << " m across, " << off.z() << " m vertically");
        CHECK(std::hypot(across, off.z()) < 5.0);
    }
    CHECK(log.rows.size() == 30 * 40 + 1);
}

TEST_CASE("closed loop (point mass): a 200 m radius turn is tracked", "[mission][closed_loop]")
{
    const auto path = t::turn_path(Vec3(0, 0, 800), 0.0, 200.0, 20.0, 60.0);
    Nmpc ctl(dynamics::PointMass{}, t::small_ga(), t::point_mass_cost(), t::point_mass_settings(20));
    const auto log = fly(ctl, path, t::point_mass_state(Vec3(-15, 0, 805), 20.0, 0.0), 30.0);
    REQUIRE(log.stop == StopReason::time_limit);
    // Measured from 10 s: RMS 0.09 m, max 0.21 m.
    CHECK(log.summary.rms_3d_m < 1.0);
    CHECK(log.summary.max_3d_m < 2.0);
    CHECK(log.rows.back().error().norm() < 0.5);
    // The bank of a coordinated 200 m turn at 20 m/s: atan(V^2 / (g R)) = 11.5 deg.
    double bank = 0.0;
    int n = 0;
    for (const auto& r : log.rows)
        if (r.t_s > 15.0) {
            bank += r.command[0];
            ++n;
        }
    CHECK(bank / n == Approx(std::atan(400.0 / (9.81 * 200.0))).margin(0.05));
}

TEST_CASE("closed loop: stop conditions say why the flight ended", "[mission][closed_loop]")
{
    const auto path = t::straight_path(Vec3(0, 0, 1000), 0.0, 0.0, 20.0, 8.0);
    Nmpc ctl(dynamics::PointMass{}, t::small_ga(12), t::point_mass_cost(), t::point_mass_settings(5));
    SECTION("end of path")
    {
        const auto log = fly(ctl, path, t::point_mass_state(Vec3(0, 0, 1000), 20.0, 0.0), 100.0);
        CHECK(log.stop == StopReason::path_end);
        CHECK(log.rows.back().t_s == Approx(8.0));
        REQUIRE(!log.events.events.empty());
        CHECK(log.events.events.back().kind == "stop");
    }
    SECTION("terrain: a flat ground 1 m below the path and a required clearance of 50 m")
    {
        terrain::GridGeometry g;
        g.rows = g.cols = 3;
        g.origin_north_m = -1000.0;
        g.origin_east_m = -1000.0;
        g.spacing_north_m = g.spacing_east_m = 1000.0;
        const terrain::ElevationGrid ground(g, std::vector<float>(9, 999.0f));
        ClosedLoopSettings cs;
        cs.terrain = &ground;
        cs.min_clearance_m = 50.0;
        ClosedLoop loop(dynamics::PointMass{}, ctl, path, cs);
        const auto log =
            loop.run(t::point_mass_state(Vec3(0, 0, 1000), 20.0, 0.0), dynamics::PointMass::Control(0, 1, 0.4));
        CHECK(log.stop == StopReason::terrain);
        CHECK(log.rows.size() == 1);
        CHECK(log.summary.min_clearance_m == Approx(1.0));
    }
    SECTION("a supervisor's stop, columns, mode and weight change")
    {
        ClosedLoop loop(dynamics::PointMass{}, ctl, path, ClosedLoopSettings{}, Sup{});
        const auto log =
            loop.run(t::point_mass_state(Vec3(0, 0, 1000), 20.0, 0.0), dynamics::PointMass::Control(0, 1, 0.4));
        CHECK(log.stop == StopReason::supervisor);
        CHECK(log.stop_detail == "collision");
        CHECK(log.rows.back().t_s == Approx(3.0));
        CHECK(log.rows.back().mode == 1);
        CHECK(log.extra_columns == std::vector<std::string>{"solves_n"});
        CHECK(log.extra.size() == log.rows.size());
        CHECK(log.extra.back() == 3.0);
        CHECK(ctl.cost().get<AirspeedHold>().weight == 2.0);
    }
}

TEST_CASE("closed loop: bad input is a clear mms::Error", "[mission][closed_loop][bad_input]")
{
    Nmpc ctl(dynamics::PointMass{}, t::small_ga(12), t::point_mass_cost(), t::point_mass_settings(5));
    const auto tiny = t::straight_path(Vec3(0, 0, 1000), 0.0, 0.0, 20.0, 0.5);
    CHECK_THROWS_WITH(ClosedLoop(dynamics::PointMass{}, ctl, tiny, ClosedLoopSettings{}),
                      Catch::Contains("shorter than the prediction horizon"));
    const planning::Path empty;
    CHECK_THROWS_WITH(ClosedLoop(dynamics::PointMass{}, ctl, empty, ClosedLoopSettings{}), Catch::Contains("empty"));
    const auto path = t::straight_path(Vec3(0, 0, 1000), 0.0, 0.0, 20.0, 10.0);
    ClosedLoopSettings cs;
    cs.solve_hz = 3.0; // 40 / 3 is not whole
    CHECK_THROWS_WITH(ClosedLoop(dynamics::PointMass{}, ctl, path, cs), Catch::Contains("whole number"));
    cs = {};
    cs.duration_s = -1.0;
    CHECK_THROWS_AS(ClosedLoop(dynamics::PointMass{}, ctl, path, cs), Error);
    cs = {};
    cs.wind.steady_ned = Vec3(3, 0, 0); // the point mass takes no wind
    CHECK_THROWS_WITH(ClosedLoop(dynamics::PointMass{}, ctl, path, cs), Catch::Contains("set_wind"));
    ClosedLoop loop(dynamics::PointMass{}, ctl, path, ClosedLoopSettings{});
    auto x = t::point_mass_state(Vec3(0, 0, 1000), 20.0, 0.0);
    x[1] = std::nan("");
    CHECK_THROWS_WITH(loop.run(x, dynamics::PointMass::Control(0, 1, 0.4)), Catch::Contains("non-finite"));
}

// A plant of another type than the controller's model needs an observation: with the identity
// default the loop's constraint (ObservationFor) is not satisfied, so it does not compile.
using PmCtl = Nmpc<dynamics::PointMass, optim::GeneticAlgorithm<>, t::PointMassCost>;
static_assert(ObservationFor<IdentityObservation, dynamics::PointMass, dynamics::PointMass>);
static_assert(!ObservationFor<IdentityObservation, dynamics::Aerosonde, dynamics::PointMass>);
static_assert(ObservationFor<IdentityObservation, dynamics::AerosondeBM2, dynamics::Aerosonde>);

namespace {
/// The Aerosonde seen as a point mass (position, airspeed, course, climb).
struct AerosondeAsPointMass {
    dynamics::PointMass::State observe(const dynamics::Aerosonde& m, const dynamics::Aerosonde::State& x) const
    {
        const auto f = control::flight_sample(m, x);
        const Vec3& v = f.velocity_ned;
        dynamics::PointMass::State s;
        s << f.position_ned, v.norm(), std::atan2(v.y(), v.x()), std::atan2(-v.z(), std::hypot(v.x(), v.y()));
        return s;
    }
};
template <class Plant, class Obs>
concept LoopCompiles = requires(Plant p, PmCtl& c, const planning::Path& path, Obs o) {
    ClosedLoop<PmCtl, Plant, NoSupervisor, Obs>(p, c, path, ClosedLoopSettings{}, NoSupervisor{}, o);
};
} // namespace
static_assert(LoopCompiles<dynamics::PointMass, IdentityObservation>);
// An observation that gives the plant's state to a controller of another model is refused by
// ClosedLoop's static_assert (a hard error naming ObservationFor, so not testable with requires
// here): compile-fail case tests/compile_fail/closed_loop.observation_wrong_state.cpp.
static_assert(ObservationFor<AerosondeAsPointMass, dynamics::Aerosonde, dynamics::PointMass>);
