// The flags every flying program shares mean one thing (issue: --turbulence light was the
// low-altitude table in the tracking task and the medium-altitude one in the mission; the
// tracking task's summary said 48 individuals for pcx, which has 100). Both programs turn them
// into closed-loop settings through mission::flight_loop_settings and the optimizer through
// make_optimizer, so these meanings are checked once, here. And the controller: fly() flies the one
// the flight names (the NMPC or the L1/TECS autopilot), the autopilot never with obstacles.
#include <catch2/catch.hpp>

#include <vector>

#include "mms/core/random.hpp"
#include "mms/mission/mission_setup.hpp"
#include "mms/terrain.hpp"

using namespace mms;
using namespace mms::mission;

namespace {
/// 60 s level and straight at 20 m/s, heading north.
planning::Path straight_path()
{
    std::vector<planning::Waypoint> w;
    for (double t = 0.0; t <= 60.0; t += 0.25) w.push_back({t, Vec3(20.0 * t, 0.0, 1000.0), 0.0, 0.0, 20.0});
    return {w, w};
}
} // namespace

TEST_CASE("shared flags: wind, turbulence, seed, wind source and time limit have one meaning", "[mission][flags]")
{
    const auto path = straight_path();
    FlightConditions c;
    c.wind_mps = 5.0, c.wind_from_deg = 90.0; // from the east: the air moves west (NED -y)
    c.turbulence = "light";
    c.seed = 7;
    c.wind_source = WindSource::oracle;
    const auto cs = flight_loop_settings(c, path, 10.0, 30.0);
    CHECK(cs.wind.steady_ned.x() == Approx(0.0).margin(1e-12));
    CHECK(cs.wind.steady_ned.y() == Approx(-5.0));
    CHECK(cs.wind.steady_ned.z() == 0.0);
    REQUIRE(cs.turbulence);
    // light: MIL-F-8785C at the aircraft's height (the missions fly 120-354 m above the terrain).
    REQUIRE(cs.turbulence->height_dependent());
    const auto light_200 = dynamics::mil_f_8785c::params_at(dynamics::TurbulenceSeverity::light, 200.0);
    CHECK(cs.turbulence->at(200.0).sigma_w == light_200.sigma_w);
    CHECK(cs.turbulence->at(200.0).length_w == light_200.length_w);
    CHECK(cs.turbulence->at(100.0).length_w != light_200.length_w);
    c.turbulence = "severe";
    CHECK(flight_loop_settings(c, path, 10.0, 30.0).turbulence->name() == "MIL-F-8785C severe");
    CHECK(cs.seed == Rng::stream(7, 2)()); // stream 1 is the optimizer's (make_optimizer)
    CHECK(cs.seed != Rng::stream(7, 1)());
    CHECK(cs.wind_estimation.source == WindSource::oracle);
    CHECK(cs.solve_hz == 10.0);
    // duration 0: the path's 60 s at the 15 m/s a full 5 m/s headwind leaves, plus the margin.
    CHECK(cs.duration_s == Approx(60.0 * 20.0 / 15.0 + 30.0));
    c.duration_s = 12.5;
    CHECK(flight_loop_settings(c, path, 1.0, 30.0).duration_s == 12.5);
    c.turbulence = "none";
    CHECK_FALSE(flight_loop_settings(c, path, 1.0, 0.0).turbulence);
    c.turbulence = "gusty";
    CHECK_THROWS_AS(flight_loop_settings(c, path, 1.0, 0.0), mms::Error);
}

TEST_CASE("shared flags: --optimizer names one optimizer, whose population the summaries record", "[mission][flags]")
{
    CHECK(optimizer_population("ga") == 48);
    CHECK(optimizer_population("pcx") == 100);
    CHECK(optimizer_population("rs") == 48);
    CHECK(optimizer_population("cem") == 48);
    CHECK_THROWS_AS(optimizer_population("de"), mms::Error);
    // The population recorded is the one that runs: the first batch each scores is exactly it.
    for (const char* name : {"ga", "pcx", "rs", "cem"}) {
        auto opt = make_optimizer(name, 3);
        Eigen::Index first_batch = 0;
        auto f = [&](Eigen::Ref<const Eigen::MatrixXd> pop, Eigen::Ref<Eigen::VectorXd> cost) {
            if (first_batch == 0) first_batch = pop.cols();
            cost = pop.colwise().squaredNorm().transpose();
        };
        (void)opt.minimize(f, optim::Bounds::uniform(4, -1.0, 1.0), Eigen::VectorXd(), optim::Budget::generations(1));
        INFO(name);
        CHECK(first_batch == optimizer_population(name));
    }
}

TEST_CASE("shared flags: --controller names one controller, whose rate the closed loop runs at", "[mission][flags]")
{
    CHECK(controller_from_string("nmpc") == ControllerKind::nmpc);
    CHECK(controller_from_string("l1tecs") == ControllerKind::l1tecs);
    CHECK(to_string(ControllerKind::l1tecs) == "l1tecs");
    CHECK_THROWS_AS(controller_from_string("pid"), mms::Error);
    CHECK_THROWS_AS(controller_from_string("L1TECS"), mms::Error);
    const auto path = straight_path();
    FlightConditions c;
    CHECK(flight_loop_settings(c, path, 2.0, 0.0).solve_hz == 2.0);
    // The autopilot runs every integration step, whatever the NMPC's rate asked.
    c.controller = ControllerKind::l1tecs;
    CHECK(flight_loop_settings(c, path, 2.0, 0.0).solve_hz == control::L1TecsSettings{}.integration_hz);
}

namespace {
/// Flat ground at 500 m; a 3 km leg north at 700 m, planned by the mission's planner.
struct FlatLeg {
    Scenario sc;
    PlanningSettings ps;
    PlanOutcome r;
    FlatLeg()
    {
        terrain::GridGeometry g{0.0, 0.0, 90.0, 90.0, 56, 34};
        set_terrain(
            sc, terrain::planning_terrain_from_grid(
                    terrain::ElevationGrid(g, std::vector<float>(static_cast<std::size_t>(g.rows) * g.cols, 500.0f)),
                    "flat 500 m"));
        sc.start = Vec3(500.0, 1500.0, 700.0);
        sc.goal = Vec3(3500.0, 1500.0, 700.0);
        r = plan(sc, ps);
    }
};
} // namespace

TEST_CASE("fly: the flight's controller choice reaches the closed loop, L1/TECS refuses obstacles", "[mission][flags]")
{
    const FlatLeg leg;
    REQUIRE(leg.r.status == planning::PlanStatus::found);
    FlightConditions c;
    c.threads = 1;
    c.wind_mps = 5.0, c.wind_from_deg = 60.0;
    const FlightSettings fs;

    c.controller = ControllerKind::l1tecs;
    const FlightOutcome a = fly(leg.sc, leg.r.path, c, fs, leg.ps);
    const auto& s = a.log.summary;
    // The autopilot flew: a command every 40 Hz step (the last step, the stop, is not solved) and
    // no search (an NMPC solve scores hundreds of candidates).
    CHECK(s.solves >= s.steps - 1);
    CHECK(s.mean_evaluations == 0.0);
    CHECK(judge(a, leg.sc, leg.ps).status == "ok");
    CHECK(s.rms_path_distance_m < 2.0);

    // The NMPC on the same leg (a few seconds of it): at its 2 Hz, each solve a search.
    c.controller = ControllerKind::nmpc;
    c.duration_s = 3.0;
    const FlightOutcome n = fly(leg.sc, leg.r.path, c, fs, leg.ps);
    CHECK(n.log.summary.solves == 6);
    CHECK(n.log.summary.mean_evaluations > 48.0);

    // No sense & avoid behind the autopilot: an obstacle or a no-fly volume is refused, not flown
    // through.
    c.controller = ControllerKind::l1tecs;
    Scenario with_obstacle = leg.sc;
    with_obstacle.obstacles.push_back(default_obstacle(leg.r.path, fs));
    CHECK_THROWS_AS(fly(with_obstacle, leg.r.path, c, fs, leg.ps), mms::Error);
    FlightSettings no_fly = fs;
    no_fly.replan.no_fly.push_back({{Vec3(2000.0, 1500.0, 700.0), 200.0}, 20.0});
    CHECK_THROWS_AS(fly(leg.sc, leg.r.path, c, no_fly, leg.ps), mms::Error);
}
