// The L1/TECS autopilot (control/l1_tecs.hpp) in mission::ClosedLoop with the AeroSim Aerosonde
// as plant at 40 Hz: a straight line (started 20 m off the path and 2 m below it) and a 200 m
// turn at 20 m/s converge in still air and in a 6 m/s steady wind (the controller's wind the
// estimate); at idle throttle in rising air on a descent the pitch sheds the energy into
// airspeed and keeps the aircraft near its path; bad settings, a slower solve rate and a skipped
// step are mms::Errors; the NMPC and the autopilot model ClosedLoopController, an int does not.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <utility>

#include "control/fixtures.hpp"
#include "mms/control.hpp"
#include "mms/control/concepts.hpp"
#include "mms/control/l1_tecs.hpp"
#include "mms/dynamics.hpp"
#include "mms/mission.hpp"

using namespace mms;
namespace t = mms::test;

static_assert(!control::ClosedLoopController<int>);
static_assert(control::ClosedLoopController<control::L1Tecs<dynamics::PistonPropeller>>);
static_assert(control::RunsEveryStep<control::L1Tecs<dynamics::PistonPropeller>>);
static_assert(!control::RunsEveryStep<control::Nmpc<dynamics::PointMass, optim::GeneticAlgorithm<>, t::PointMassCost>>);
static_assert(
    control::ClosedLoopController<control::Nmpc<dynamics::PointMass, optim::GeneticAlgorithm<>, t::PointMassCost>>);
static_assert(
    control::ClosedLoopController<control::Nmpc<dynamics::Aerosonde, optim::AnyOptimizer, control::TrackingCost>>);

namespace {

struct L1Flight {
    mission::FlightLog log;
    double max_airspeed_error_mps = 0.0; ///< after the settle time
    double rms_altitude_m = 0.0;         ///< to the closest path point, after the settle time
};

L1Flight fly_l1tecs(const planning::Path& path, double wind_mps, const Vec3& offset_local, bool in_turn,
                    double duration_s = 60.0, double settle_s = 20.0)
{
    const auto model = dynamics::make_aerosonde();
    const Vec3 wind = mission::steady_wind(wind_mps, 270.0).steady_ned;
    mission::InitialOffset off;
    off.position_m = offset_local;
    const auto st = mission::start_on_path(model, path, wind, off, in_turn);
    control::L1Tecs ctl(model);
    mission::ClosedLoopSettings cs;
    cs.duration_s = duration_s;
    cs.settle_s = settle_s;
    cs.solve_hz = 40.0;
    cs.wind = mission::steady_wind(wind_mps, 270.0);
    mission::ClosedLoop loop(model, ctl, path, cs);
    L1Flight f{loop.run(st.x0, st.trim.control)};
    const guidance::PathReference pref(path);
    double z2 = 0.0;
    int n = 0;
    for (const auto& r : f.log.rows) {
        if (r.t_s < settle_s) continue;
        const Vec3 ned = ned_from_local(r.position);
        const double tp = pref.closest_path_time(ned, r.t_s, 60.0);
        f.max_airspeed_error_mps = std::max(f.max_airspeed_error_mps, std::abs(r.airspeed - path.sample(tp).speed));
        const double dz = r.position.z() - path.sample(tp).position.z();
        z2 += dz * dz;
        ++n;
    }
    f.rms_altitude_m = std::sqrt(z2 / std::max(n, 1));
    return f;
}

/// A -1.5 deg descent at 20 m/s (the planner's steepest: 70 % of the Aerosonde's idle glide,
/// -2.2 deg at 20 m/s) into a column of air rising 2 m/s from 200 to 800 m north (~25 s): the
/// largest height above the path (m) and the largest airspeed (m/s) flown.
std::pair<double, double> l1tecs_in_rising_air(const control::L1TecsSettings& s)
{
    const auto model = dynamics::make_aerosonde();
    const auto path = t::straight_path(Vec3(0, 0, 1000), 0.0, deg_to_rad(-1.5), 20.0, 70.0);
    const auto st = mission::start_on_path(model, path, Vec3::Zero());
    t::VerticalAirColumn plant{model};
    plant.north_begin_m = 200.0;
    plant.north_end_m = 800.0;
    plant.down_mps = -2.0;
    control::L1Tecs ctl(model, s);
    mission::ClosedLoopSettings cs;
    cs.duration_s = 55.0;
    cs.settle_s = 0.0;
    cs.solve_hz = 40.0;
    mission::ClosedLoop loop(plant, ctl, path, cs);
    const auto log = loop.run(st.x0, st.trim.control);
    REQUIRE(log.stop == mission::StopReason::time_limit);
    double high = 0.0, fastest = 0.0;
    for (const auto& r : log.rows) {
        high = std::max(high, r.position.z() - r.reference.z()); // local z up
        fastest = std::max(fastest, r.airspeed);
    }
    return {high, fastest};
}

} // namespace

TEST_CASE("L1/TECS: at idle in rising air on the steepest descent the pitch takes the energy into airspeed, not height",
          "[control][l1tecs][mission][wind]")
{
    // The moderate campaign's L1/TECS failures above the band (docs/campaign.md): the throttle at
    // idle and the pitch balancing height against speed leave part of the updraft's energy in
    // height; in gusts the estimator does not follow, 20-89 m of it.
    const control::L1TecsSettings now;
    REQUIRE(now.idle_overspeed_mps > 0.0);
    auto balanced = now;
    balanced.idle_overspeed_mps = 0.0; // the pitch keeps speed_weight 1 at idle
    const auto [high, fastest] = l1tecs_in_rising_air(now);
    const auto [high_balanced, fastest_balanced] = l1tecs_in_rising_air(balanced);
    INFO("above the path: " << high << " m (fastest " << fastest << " m/s); balanced at idle " << high_balanced
                            << " m (" << fastest_balanced << " m/s)");
    // Measured: 0.48 m against 2.1 m balanced.
    CHECK(high < 1.0);
    CHECK(high_balanced > 1.5);
    // The airspeed is held near the allowance (20 + 8 m/s), not let run away.
    CHECK(fastest < 20.0 + now.idle_overspeed_mps + 3.0);
}

TEST_CASE("L1/TECS: a straight line started 20 m off and 2 m below converges, calm and in wind",
          "[control][l1tecs][mission]")
{
    const auto path = t::straight_path(Vec3(0, 0, 1000), 0.3, 0.0, 20.0, 80.0);
    for (double wind : {0.0, 6.0}) {
        const auto f = fly_l1tecs(path, wind, Vec3(0.0, 20.0, -2.0), false);
        const auto& s = f.log.summary;
        INFO("wind " << wind << " m/s: path RMS " << s.rms_path_distance_m << " m, altitude RMS " << f.rms_altitude_m
                     << " m, max airspeed error " << f.max_airspeed_error_mps << " m/s");
        REQUIRE(f.log.stop == mission::StopReason::time_limit);
        CHECK(s.rms_path_distance_m < 0.5); // measured (6 m/s): see docs/l1_tecs.md
        CHECK(f.rms_altitude_m < 0.3);
        CHECK(f.max_airspeed_error_mps < 0.5);
        CHECK(s.solves + 1 == s.steps); // every 40 Hz step flown computed from its own state (the last is the stop)
    }
}

TEST_CASE("L1/TECS: a 200 m turn at 20 m/s is held, calm and in a 6 m/s wind", "[control][l1tecs][mission]")
{
    const auto path = t::turn_path(Vec3(0, 0, 1000), 0.0, 200.0, 20.0, 80.0);
    for (double wind : {0.0, 6.0}) {
        const auto f = fly_l1tecs(path, wind, Vec3::Zero(), true);
        const auto& s = f.log.summary;
        INFO("wind " << wind << " m/s: path RMS " << s.rms_path_distance_m << " m, altitude RMS " << f.rms_altitude_m
                     << " m, max airspeed error " << f.max_airspeed_error_mps << " m/s, mean |beta| "
                     << rad_to_deg(s.mean_abs_beta_rad) << " deg");
        REQUIRE(f.log.stop == mission::StopReason::time_limit);
        CHECK(s.rms_path_distance_m < 0.5);
        CHECK(f.rms_altitude_m < 0.3);
        CHECK(f.max_airspeed_error_mps < 0.5);
        CHECK(s.mean_abs_beta_rad < deg_to_rad(0.5));
    }
}

TEST_CASE("L1/TECS: bad settings, a solve rate below the step rate and a skipped step are mms::Errors",
          "[control][l1tecs]")
{
    const auto model = dynamics::make_aerosonde();
    auto bad = [&](auto edit) {
        control::L1TecsSettings s;
        edit(s);
        CHECK_THROWS_AS(s.validate(), Error);
        CHECK_THROWS_AS(control::L1Tecs(model, s), Error);
    };
    bad([](auto& s) { s.l1_period_s = 0.0; });
    bad([](auto& s) { s.l1_damping = std::nan(""); });
    bad([](auto& s) { s.max_bank_rad = 1.5; });
    bad([](auto& s) { s.speed_weight = 2.5; });
    bad([](auto& s) { s.idle_overspeed_mps = -1.0; });
    bad([](auto& s) { s.weight_time_constant_s = 0.0; });
    bad([](auto& s) { s.roll_ki = -1.0; });
    bad([](auto& s) { s.window_s = 0.01; });
    bad([](auto& s) { s.curvature_lead_s = 10.0; });
    CHECK_NOTHROW(control::L1TecsSettings{}.validate());

    const auto path = t::straight_path(Vec3(0, 0, 1000), 0.0, 0.0, 20.0, 30.0);
    const auto st = mission::start_on_path(model, path, Vec3::Zero());
    control::L1Tecs ctl(model);
    mission::ClosedLoopSettings cs;
    cs.duration_s = 5.0;
    cs.solve_hz = 20.0; // every other step: the held command would be stale
    CHECK_THROWS_WITH(mission::ClosedLoop(model, ctl, path, cs), Catch::Contains("every integration step"));

    guidance::PathReference pref(path);
    guidance::ReferenceWindow w;
    ctl.reset(0.0, st.trim.control);
    pref.fill(0.0, ned_from_local(path.sample(0.0).position), ctl.steps(), ctl.dt(), w);
    const auto& sol = ctl.solve(0.0, st.x0, w);
    CHECK_FALSE(sol.held);
    CHECK(ctl.command_for_step(0.0).allFinite());
    CHECK_THROWS_WITH(ctl.solve(2.0 * ctl.dt(), st.x0, w), Catch::Contains("every step")); // a step skipped
    guidance::ReferenceWindow short_window = w;
    short_window.points.pop_back();
    CHECK_THROWS_AS(ctl.solve(ctl.dt(), st.x0, short_window), Error);
    auto x_bad = st.x0;
    x_bad[0] = std::nan("");
    CHECK_THROWS_AS(ctl.solve(ctl.dt(), x_bad, w), Error);
}
