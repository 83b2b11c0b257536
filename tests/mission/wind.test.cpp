// Flight in wind: the prediction model given the estimated wind predicts what the plant does
// over a horizon, the start is trimmed crabbed in the air mass, the closed loop holds a path in a
// steady crosswind with the estimate where the still-air model (the paper's) does not, and the
// verdict turns a flight off its corridor into corridor_violation.
#include <catch2/catch.hpp>

#include <cmath>
#include <string>

#include "control/fixtures.hpp"
#include "mms/control.hpp"
#include "mms/dynamics.hpp"
#include "mms/mission.hpp"
#include "mms/mission/mission_setup.hpp"

using namespace mms;
using namespace mms::control;
using namespace mms::mission;
namespace t = mms::test;

namespace {

/// Positions after integrating `model` and `plant` from the same state under the same command.
double drift_after(const dynamics::Aerosonde& model, const dynamics::Aerosonde& plant,
                   const dynamics::Aerosonde::State& x0, const dynamics::Aerosonde::Control& u, double seconds)
{
    auto xm = x0, xp = x0;
    for (int k = 0; k < static_cast<int>(std::lround(seconds * 40.0)); ++k) {
        xm = dynamics::Rk4{}.step(model, xm, u, 0.025);
        xp = dynamics::Rk4{}.step(plant, xp, u, 0.025);
    }
    namespace ix = dynamics::idx;
    return (Vec3(xm[ix::x], xm[ix::y], xm[ix::z]) - Vec3(xp[ix::x], xp[ix::y], xp[ix::z])).norm();
}

FlightLog fly_straight_in_wind(WindSource source, const Vec3& wind_ned, double seconds,
                               const CorridorSettings& corridor = {}, const InitialOffset& off = {})
{
    const auto model = dynamics::make_aerosonde();
    const auto path = t::straight_path(Vec3(0, 0, 1000), 0.0, 0.0, 20.0, seconds + 10.0);
    const StartOnPath st = start_on_path(model, path, wind_ned, off);
    Nmpc ctl(model, t::small_ga(32), aerosonde_tracking_cost(st.trim.control, nullptr, 0.0, {}, st.trim.alpha),
             paper_nmpc_settings(30), nullptr);
    ClosedLoopSettings cs;
    cs.duration_s = seconds;
    cs.wind.steady_ned = wind_ned;
    cs.wind_estimation.source = source;
    cs.corridor = corridor;
    ClosedLoop loop(model, ctl, path, cs);
    return loop.run(st.x0, st.trim.control);
}

} // namespace

TEST_CASE("wind: the prediction model in the estimated wind matches the plant over 1 s", "[mission][wind]")
{
    const Vec3 wind(0.0, 6.0, 0.0); // 6 m/s from the west
    auto plant = dynamics::make_aerosonde();
    plant.set_wind(dynamics::Wind{wind, Vec3::Zero()});
    const auto path = t::straight_path(Vec3(0, 0, 1000), 0.0, 0.0, 20.0, 60.0);
    const StartOnPath st = start_on_path(dynamics::make_aerosonde(), path, wind);
    // The estimator on 10 s of noisy air data of the trimmed flight.
    sensing::WindEstimator est;
    sensing::AirDataSensors sensors({}, 5);
    auto x = st.x0;
    for (int k = 0; k < 400; ++k) {
        const FlightSample f = flight_sample(plant, x);
        est.update(k == 0 ? 0.0 : 0.025,
                   sensors.measure({f.velocity_ned, f.airspeed, f.alpha, f.beta, f.phi, f.theta, f.psi}));
        x = dynamics::Rk4{}.step(plant, x, st.trim.control, 0.025);
    }
    CHECK((est.estimate() - wind).norm() < 0.2);
    auto predicted = dynamics::make_aerosonde();
    predicted.set_wind(dynamics::Wind{est.estimate(), Vec3::Zero()});
    auto still = dynamics::make_aerosonde();
    const double with_estimate = drift_after(predicted, plant, x, st.trim.control, 1.0);
    const double still_air = drift_after(still, plant, x, st.trim.control, 1.0);
    INFO("1 s prediction error: estimated wind " << with_estimate << " m, still air " << still_air << " m");
    CHECK(with_estimate < 0.2);
    // What the paper's model does (ground velocity taken for air velocity): wrong by ~0.8 m in 1 s.
    CHECK(still_air > 0.5);
    CHECK(still_air > 50.0 * with_estimate);
}

TEST_CASE("wind: the start is trimmed crabbed in the air mass, its ground track along the path", "[mission][wind]")
{
    const auto model = dynamics::make_aerosonde();
    const double chi = 0.3;
    const auto path = t::straight_path(Vec3(0, 0, 1000), chi, 0.02, 20.0, 60.0);
    const Vec3 wind(-3.0, 7.0, 0.0);
    const StartOnPath st = start_on_path(model, path, wind);
    REQUIRE(static_cast<bool>(st.trim));
    auto plant = model;
    plant.set_wind(dynamics::Wind{wind, Vec3::Zero()});
    const FlightSample f = flight_sample(plant, st.x0);
    const auto [course, climb] = ground_course_climb(f);
    CHECK(course == Approx(chi).margin(1e-3));
    CHECK(climb == Approx(0.02).margin(1e-3));
    CHECK(f.airspeed == Approx(20.0).epsilon(1e-6));
    CHECK(std::abs(f.beta) < 1e-3);       // trimmed: no sideslip in the air mass
    CHECK(std::abs(st.crab_rad) > 0.2);   // 7.6 m/s mostly across the track: a real crab angle
    // A 30 m/s headwind: no flight along the path at 20 m/s.
    CHECK_THROWS_AS(start_on_path(model, path, Vec3(-30.0 * std::cos(chi), -30.0 * std::sin(chi), 0.0)), Error);
}

TEST_CASE("wind: a straight path in a 6 m/s crosswind is held with the estimated wind, not in still air",
          "[mission][wind]")
{
    const Vec3 cross(0.0, 6.0, 0.0);
    const auto est = fly_straight_in_wind(WindSource::estimated, cross, 40.0);
    const auto still = fly_straight_in_wind(WindSource::still_air, cross, 40.0);
    INFO("RMS distance to the path: estimated " << est.summary.rms_path_distance_m << " m, still air "
                                                << still.summary.rms_path_distance_m << " m");
    REQUIRE(est.stop == StopReason::time_limit);
    CHECK(est.summary.rms_path_distance_m < 1.5); // 1 Hz, a 32-individual GA, the first seconds included
    CHECK(est.summary.wind_error_max_mps < 0.3);
    CHECK(est.summary.corridor.held());
    CHECK(still.summary.rms_path_distance_m > 2.0 * est.summary.rms_path_distance_m);
    // The trajectory logs the controller's wind and its error.
    REQUIRE(!est.rows.empty());
    CHECK((est.rows.back().wind_estimate_ned - cross).norm() < 0.3);
    CHECK(est.rows.back().wind_error_mps == Approx((est.rows.back().wind_estimate_ned - cross).norm()));
}

TEST_CASE("wind: the corridor monitor arms on capture, counts exits, and skips avoidance", "[mission][corridor]")
{
    CorridorSettings s;
    s.capture_s = 10.0;
    CorridorMonitor m(s);
    const double dt = 0.025;
    double t = 0.0;
    auto run = [&](double seconds, bool tracking, const Vec3& off) {
        for (int k = 0; k < static_cast<int>(seconds / dt); ++k, t += dt) m.add(t, dt, tracking, off);
    };
    run(5.0, true, Vec3(50, 0, 0));   // outside, inside the capture time: not counted
    run(5.0, true, Vec3(3, 4, 1));    // captured
    run(2.0, true, Vec3(0, 31, 0));   // an exit (horizontal)
    run(2.0, true, Vec3(0, 0, 0));
    run(20.0, false, Vec3(300, 0, 0)); // avoidance: not checked
    run(3.0, true, Vec3(40, 0, 0));   // rejoin, within its capture time
    run(1.0, true, Vec3(0, 0, -21));  // captured? no: 21 m vertical is outside
    run(1.0, true, Vec3(0, 0, 5));    // captured
    const auto r = m.finish();
    CHECK(r.exits == 1);
    CHECK(r.time_outside_s == Approx(2.0).margin(0.03));
    CHECK(r.max_horizontal_m == Approx(31.0));
    CHECK(r.first_exit_t_s == Approx(10.0).margin(0.03));
    CHECK_FALSE(r.held());
    CorridorMonitor never(s);
    for (int k = 0; k < 800; ++k) never.add(k * dt, dt, true, Vec3(0, 45, 0)); // 20 s outside: no capture
    CHECK(never.finish().exits == 1);
    CHECK_THROWS_AS(CorridorMonitor(CorridorSettings{0.0, 20.0, 60.0, 50.0}), Error);
    CHECK_THROWS_AS(CorridorMonitor(CorridorSettings{30.0, 20.0, 60.0, 50.0, 0.0}), Error);
    CHECK_THROWS_AS(CorridorMonitor(CorridorSettings{30.0, 20.0, 60.0, 50.0, 1.5}), Error);
}

TEST_CASE("wind: the corridor is armed on a capture with margin, not at its edge", "[mission][corridor]")
{
    CorridorSettings s;
    s.capture_s = 10.0;
    const double dt = 0.025;
    auto fly = [&](CorridorMonitor& m, std::initializer_list<std::pair<double, Vec3>> legs) {
        double t = 0.0;
        for (const auto& [seconds, off] : legs)
            for (int k = 0; k < static_cast<int>(seconds / dt); ++k, t += dt) m.add(t, dt, true, off);
        return m.finish();
    };
    // A dispersed start drifting out through the edge (29 m, then 33 m) before converging: not
    // yet tracking, so no exit; judged from the capture at 5 m on.
    CorridorMonitor start(s);
    const auto r =
        fly(start, {{1.0, Vec3(0, 29, 0)}, {2.0, Vec3(0, 33, 0)}, {3.0, Vec3(0, 5, 0)}, {5.0, Vec3(0, 2, 0)}});
    CHECK(r.held());
    CHECK(r.max_horizontal_m == Approx(5.0));
    // Armed at the edge (capture_fraction 1), the same flight breaks the corridor at 1 s.
    CorridorSettings edge = s;
    edge.capture_fraction = 1.0;
    CorridorMonitor at_edge(edge);
    const auto e =
        fly(at_edge, {{1.0, Vec3(0, 29, 0)}, {2.0, Vec3(0, 33, 0)}, {3.0, Vec3(0, 5, 0)}, {5.0, Vec3(0, 2, 0)}});
    CHECK(e.exits == 1);
    CHECK(e.first_exit_t_s == Approx(1.0).margin(0.03));
    // Never captured but inside the corridor when capture_s runs out: judged from then, no exit.
    CorridorMonitor steady(s);
    const auto w = fly(steady, {{20.0, Vec3(0, 20, 0)}});
    CHECK(w.held());
    CHECK(w.steps_checked > 0);
    CHECK(w.max_horizontal_m == Approx(20.0));
    // Captured, then leaving: an exit as before.
    CorridorMonitor leave(s);
    const auto l = fly(leave, {{2.0, Vec3(0, 0, 4)}, {1.0, Vec3(0, 0, 25)}});
    CHECK(l.exits == 1);
}

TEST_CASE("wind: a flight pushed off its path is judged corridor_violation", "[mission][corridor]")
{
    // Started 60 m to the side of its path with 5 s to get inside a 30 m corridor: the NMPC closes
    // the offset, but not in 5 s.
    CorridorSettings tight;
    tight.capture_s = 5.0;
    InitialOffset off;
    off.position_m = Vec3(0.0, 60.0, 0.0);
    FlightOutcome f;
    f.log = fly_straight_in_wind(WindSource::estimated, Vec3(0.0, 4.0, 0.0), 30.0, tight, off);
    f.sa.min_separation_m = std::numeric_limits<double>::infinity();
    REQUIRE_FALSE(f.log.summary.corridor.held());
    Scenario sc;
    sc.goal = f.log.rows.back().position; // the goal where it ended: only the corridor can fail
    PlanningSettings ps;
    ps.clearance_m = 0.0;
    f.log.summary.stop = StopReason::path_end;
    CHECK(judge(f, sc, ps, tight).status == "corridor_violation");
    // The same flight judged with time to capture (60 s) holds.
    FlightOutcome g;
    g.log = fly_straight_in_wind(WindSource::estimated, Vec3(0.0, 4.0, 0.0), 30.0, {}, off);
    g.sa.min_separation_m = std::numeric_limits<double>::infinity();
    g.log.summary.stop = StopReason::path_end;
    sc.goal = g.log.rows.back().position;
    CHECK(judge(g, sc, ps).status == "ok");

    // The avoidance's promise is part of the verdict: the same flight passing an obstacle's
    // surface at 120 m under the 150 m safety radius did not keep it; at 150 m it did; inside the
    // obstacle is the graver verdict.
    g.sa.promised_separation_m = 150.0;
    g.sa.min_separation_m = 120.0;
    CHECK(judge(g, sc, ps).status == "separation_violation");
    CHECK_FALSE(judge(g, sc, ps).separation_ok);
    g.sa.min_separation_m = 150.0;
    CHECK(judge(g, sc, ps).status == "ok");
    g.sa.min_separation_m = -1.0;
    CHECK(judge(g, sc, ps).status == "obstacle violation");
    // Under the well-clear protection the promise is well clear, whatever the distance.
    g.sa.protection = guidance::Protection::well_clear;
    g.sa.min_separation_m = 400.0;
    g.sa.encounters = {EncounterRecord{.obstacle_id = 1}, EncounterRecord{.obstacle_id = 2}};
    CHECK(judge(g, sc, ps).status == "ok");
    g.sa.encounters[1].lost_well_clear = true;
    CHECK(judge(g, sc, ps).status == "separation_violation");
}
