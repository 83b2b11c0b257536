#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "control/fixtures.hpp"
#include "mms/control/feature_term.hpp"
#include "mms/mission/closed_loop.hpp"
#include "mms/mission/sense_and_avoid.hpp"

using mms::Vec3;
using namespace mms;

// The supervisor in THE closed loop (mission::ClosedLoop), on the point mass: cheap enough for a
// test (a 90 s flight with a small GA runs in about a second). The Aerosonde runs are in
// examples/collision_avoidance.cpp.

namespace {

using PointMassSaaCost = control::CostSum<control::PositionTracking, control::AirspeedHold, control::AttitudeLimits,
                                          control::SlopeEffort, control::FeatureTerm>;

PointMassSaaCost point_mass_saa_cost()
{
    PointMassSaaCost c;
    c.get<control::PositionTracking>().weight = Vec3(1.0, 1.0, 1.0);
    c.get<control::AirspeedHold>().weight = 30.0;
    c.get<control::AttitudeLimits>().weight = 1e5; // keeps the point mass out of steep climbs
    c.get<control::AttitudeLimits>().max_pitch_rad = 0.2;
    c.get<control::SlopeEffort>().weight = Eigen::Vector3d::Constant(1e-2);
    return c;
}

mission::SenseAndAvoidSettings point_mass_sas()
{
    mission::SenseAndAvoidSettings s;
    s.sigma_weight = 1e4;
    s.zeta_weight = 1e4;
    s.tracking_scale_avoiding = 0.05;
    s.reference_policy = mission::FeatureReferencePolicy::safety_cone;
    return s;
}

struct Flight {
    mission::FlightLog log;
    mission::SenseAndAvoidSummary summary;
    std::vector<guidance::ModeTransition> transitions;
};

/// A point mass flying north at 25 m/s along y = 0 at 1000 m for `duration` s.
Flight fly(const std::vector<sensing::Obstacle>& obstacles, const mission::SenseAndAvoidSettings& sas, double duration)
{
    const planning::Path path = test::straight_path(Vec3(0, 0, 1000), 0.0, 0.0, 25.0, duration + 30.0);
    dynamics::PointMass pm;
    control::Nmpc nmpc(pm, test::small_ga(24, 3), point_mass_saa_cost(), test::point_mass_settings(20));
    mission::ClosedLoopSettings cl;
    cl.duration_s = duration;
    cl.log_every = 4;
    mission::ClosedLoop loop(pm, nmpc, path, cl, mission::SenseAndAvoid(obstacles, sas));
    const double thr = test::point_mass_level_throttle(pm, 25.0, 1000.0);
    Flight f;
    f.log = loop.run(test::point_mass_state(Vec3(0, 0, 1000), 25.0, 0.0), dynamics::PointMass::Control(0.0, 1.0, thr));
    f.summary = loop.supervisor().summary();
    f.transitions = loop.supervisor().logic().transitions();
    return f;
}

sensing::Obstacle sphere(const Vec3& p, double r, const Vec3& v = Vec3::Zero())
{
    sensing::Obstacle o;
    o.id = 1;
    o.position_m = p;
    o.radius_m = r;
    o.velocity_mps = v;
    return o;
}

std::size_t column(const mission::FlightLog& log, const std::string& name)
{
    for (std::size_t i = 0; i < log.extra_columns.size(); ++i)
        if (log.extra_columns[i] == name) return i;
    FAIL("no column " << name);
    return 0;
}

} // namespace

TEST_CASE("sense & avoid in the closed loop: a static obstacle on the path is passed outside the safety radius "
          "and the path rejoined",
          "[sensing][sense-and-avoid]")
{
    const Flight f = fly({sphere(Vec3(800, 0, 1000), 20.0)}, point_mass_sas(), 80.0);
    CHECK(f.log.stop == mission::StopReason::time_limit);
    CHECK_FALSE(f.summary.collided);
    CHECK(f.summary.first_detection_t_s == 0.0);
    CHECK(f.summary.avoid_start_t_s == 0.0);
    CHECK(f.summary.min_separation_m >= 150.0);
    REQUIRE(f.transitions.size() >= 3);
    CHECK(f.transitions.front().to == guidance::AvoidanceMode::avoiding);
    CHECK(f.transitions.back().to == guidance::AvoidanceMode::tracking);
    // The mode column follows the logic and the feature columns are filled while the obstacle is seen.
    const std::size_t sig = column(f.log, "sigma_rad"), err = column(f.log, "feature_err_rad"),
                      rng = column(f.log, "obstacle_range_m");
    CHECK(f.log.extra_columns.size() == 6);
    CHECK(f.log.rows.front().mode == 1);
    CHECK(f.log.rows.back().mode == 0);
    CHECK(std::isfinite(f.log.extra[sig]));
    CHECK(f.log.extra[rng] == Approx(800.0));
    CHECK(std::isfinite(f.log.extra[err]));
    // Mode and detection events are in the flight's event log.
    int modes = 0, detections = 0;
    for (const auto& e : f.log.events.events) {
        modes += e.kind == "mode";
        detections += e.kind == "detection";
    }
    CHECK(modes == static_cast<int>(f.transitions.size()));
    CHECK(detections >= 1);
    // The feature error shrinks from its first value while avoiding (the paper's Fig. 10).
    REQUIRE(f.summary.avoiding_feature_error.size() > 5);
    CHECK(f.summary.avoiding_feature_error[5].second < f.summary.avoiding_feature_error.front().second);
}

TEST_CASE("sense & avoid in the closed loop: without the feature term the aircraft hits the obstacle and the "
          "collision stop ends the flight",
          "[sensing][sense-and-avoid]")
{
    mission::SenseAndAvoidSettings sas = point_mass_sas();
    sas.steer = false; // detect and log only: the path goes straight through the obstacle
    const Flight f = fly({sphere(Vec3(400, 0, 1000), 30.0)}, sas, 40.0);
    CHECK(f.log.stop == mission::StopReason::supervisor);
    CHECK_THAT(f.log.stop_detail, Catch::Contains("collision with obstacle 1"));
    CHECK(f.summary.collided);
    CHECK(f.summary.min_separation_m < 0.0);
    CHECK(f.log.summary.flown_s == Approx((400.0 - 30.0) / 25.0).margin(1.5));
}

TEST_CASE("sense & avoid in the closed loop: a head-on intruder closing at 45 m/s is avoided",
          "[sensing][sense-and-avoid]")
{
    const Flight f = fly({sphere(Vec3(1800, 0, 1000), 10.0, Vec3(-20, 0, 0))}, point_mass_sas(), 40.0);
    CHECK_FALSE(f.summary.collided);
    CHECK(f.summary.avoid_start_t_s == 0.0);
    CHECK(f.summary.min_separation_m >= 150.0);
}

TEST_CASE("sense & avoid in the closed loop: an intruder crossing from the right is passed behind",
          "[sensing][sense-and-avoid]")
{
    // 90-degree crossing from the east at 35 m/s (43 m/s closing) that meets the path 1000 m away.
    // The fixed starboard side turned left, ahead of it (the Aerosonde: a collision); behind it is
    // the turn right.
    const double tm = 1000.0 / std::hypot(25.0, 35.0);
    const Flight f = fly({sphere(Vec3(25.0 * tm, 35.0 * tm, 1000), 10.0, Vec3(0, -35, 0))}, point_mass_sas(), 40.0);
    REQUIRE_FALSE(f.transitions.empty());
    CHECK(f.transitions.front().to == guidance::AvoidanceMode::avoiding);
    // The side is decided once, at the avoid transition, and logged in that mode event's reason.
    const auto mode_event = std::find_if(f.log.events.events.begin(), f.log.events.events.end(),
                                         [](const auto& e) { return e.kind == "mode"; });
    REQUIRE(mode_event != f.log.events.events.end());
    CHECK_THAT(mode_event->detail,
               Catch::Contains("-> avoiding") && Catch::Contains("to port") && Catch::Contains("behind it"));
    CHECK_FALSE(f.summary.collided);
    CHECK(f.summary.min_separation_m >= 150.0);
    // It turned right (east, towards where the intruder came from) before the encounter.
    double max_east = 0.0;
    for (const auto& r : f.log.rows)
        if (r.t_s < tm) max_east = std::max(max_east, r.position.y());
    CHECK(max_east > 50.0);
}

TEST_CASE("sense & avoid with the tracked source: a head-on intruder is avoided from the camera's noisy bearings",
          "[sensing][sense-and-avoid][tracker]")
{
    // The same head-on encounter as above, the range and velocity now from the bearings-only
    // tracker fed at 10 Hz with 3 mrad noise, detections falling with range (1800 m: p_d ~0.2).
    mission::SenseAndAvoidSettings sas = point_mass_sas();
    sas.range.source = sensing::RangeSource::tracked;
    const Flight f = fly({sphere(Vec3(1800, 0, 1000), 10.0, Vec3(-20, 0, 0))}, sas, 40.0);
    REQUIRE(f.summary.sensing.size() == 1);
    const mission::SensingRecord& r = f.summary.sensing.front();
    CHECK(r.source == sensing::RangeSource::tracked);
    CHECK(r.frames == 400); // 40 s at 10 Hz: frames 0 to 399 (the flight stops before the step at 40 s)
    CHECK(r.detections > 50);
    CHECK(r.detections < r.frames); // missed frames
    CHECK(r.solves > 10);
    CHECK_FALSE(f.summary.collided);
    CHECK(f.summary.avoid_start_t_s < 10.0);
    CHECK(f.summary.min_separation_m >= 100.0);
    // Deterministic for a seed: the same flight twice is the same flight; another seed differs.
    const Flight g = fly({sphere(Vec3(1800, 0, 1000), 10.0, Vec3(-20, 0, 0))}, sas, 40.0);
    REQUIRE(g.log.rows.size() == f.log.rows.size());
    for (std::size_t k = 0; k < f.log.rows.size(); ++k) CHECK(g.log.rows[k].position == f.log.rows[k].position);
    CHECK(g.summary.sensing.front().detections == r.detections);
    sas.sensing_seed = 2;
    const Flight h = fly({sphere(Vec3(1800, 0, 1000), 10.0, Vec3(-20, 0, 0))}, sas, 40.0);
    CHECK(h.summary.sensing.front().range_error_sq_sum_m2 != r.range_error_sq_sum_m2);
}

namespace {
bool has_mode_event(const Flight& f, const std::string& text)
{
    return std::any_of(f.log.events.events.begin(), f.log.events.events.end(),
                       [&](const auto& e) { return e.kind == "mode" && e.detail.find(text) != std::string::npos; });
}
} // namespace

TEST_CASE("sense & avoid with the tracked source: the vertical escape from a young track waits for what the "
          "track supports and does not descend into an intruder that passes below",
          "[sensing][sense-and-avoid][tracker]")
{
    // A beam intruder from the right at 37 m/s, descending at 4.9 m/s, meeting the path at 30 s
    // with no horizontal miss, 33 m below the own track: the encounter campaign's mission whose
    // tracker descended into it. The camera sees it only inside 450 m (as from behind terrain),
    // ~10 s before its CPA, when it is still ~16 m above: a fresh track, its vertical velocity
    // the prior's 0, predicts it passing above.
    const double tc = 30.0;
    const Vec3 vi(0.0, -37.0, -4.9);
    const sensing::Obstacle intruder = sphere(Vec3(25.0 * tc, 0.0, 1000.0 - 33.0) - tc * vi, 5.0, vi);
    mission::SenseAndAvoidSettings sas = point_mass_sas();
    sas.range.source = sensing::RangeSource::tracked;
    sas.sensor.max_range_m = 450.0;
    // The direction chosen once from the young track's credible estimate (the former rule).
    mission::SenseAndAvoidSettings before = sas;
    before.vertical_support_sigmas = 0.0;
    const Flight old_rule = fly({intruder}, before, 40.0);
    CHECK(has_mode_event(old_rule, "descend up to"));
    // By the worst case over the track's uncertainty, chosen again while the track is young: no
    // descent, and it climbs once the track shows the intruder passing below.
    const Flight f = fly({intruder}, sas, 40.0);
    CHECK_FALSE(has_mode_event(f, "descend up to"));
    CHECK(has_mode_event(f, "climb up to"));
    REQUIRE(f.summary.encounters.size() == 1);
    REQUIRE(old_rule.summary.encounters.size() == 1);
    CHECK_FALSE(f.summary.collided);
    CHECK(std::abs(f.summary.encounters.front().vertical_at_min_m) >
          std::abs(old_rule.summary.encounters.front().vertical_at_min_m));
    // The escape only for an estimate that moves beyond doubt: not at the first frame, but the
    // young track is judged again and shows the intruder's motion in time to climb (measured:
    // 24.0 m at the closest point, 25.0 m without the condition, 16.9 m by the former rule).
    sas.vertical_escape_credible_only = true;
    const Flight credible = fly({intruder}, sas, 40.0);
    CHECK_FALSE(has_mode_event(credible, "descend up to"));
    CHECK(has_mode_event(credible, "climb up to"));
    CHECK_FALSE(credible.summary.collided);
    CHECK(std::abs(credible.summary.encounters.front().vertical_at_min_m) >
          std::abs(old_rule.summary.encounters.front().vertical_at_min_m));
}

TEST_CASE("sense & avoid with the tracked source: a static obstacle's young noisy track is passed horizontally, "
          "with no vertical escape",
          "[sensing][sense-and-avoid][tracker]")
{
    // A static sphere on the path 1.5 km ahead, seen by the camera only: its young bearings-only
    // track shows a velocity of a few m/s, noise above the 0.5 m/s a bare speed test takes for a
    // moving obstacle (the default mission's valley obstacle, --range-source tracked: -2.3 m/s
    // across the line of sight, and the aircraft climbed 60 m). Only an obstacle that moves beyond
    // doubt (credibly_moving) is escaped vertically: the cone passes this one, level.
    mission::SenseAndAvoidSettings sas = point_mass_sas();
    sas.range.source = sensing::RangeSource::tracked;
    const auto off_height = [](const Flight& x) {
        double most = 0.0;
        for (const auto& r : x.log.rows) most = std::max(most, std::abs(r.position.z() - 1000.0));
        return most;
    };
    for (std::uint64_t seed = 1; seed <= 3; ++seed) {
        sas.sensing_seed = seed;
        sas.vertical_escape_credible_only = true;
        const Flight f = fly({sphere(Vec3(1500, 0, 1000), 20.0)}, sas, 80.0);
        sas.vertical_escape_credible_only = false; // the bare speed test (as before)
        const Flight bare = fly({sphere(Vec3(1500, 0, 1000), 20.0)}, sas, 80.0);
        INFO("seed " << seed << ": avoiding from " << f.summary.avoid_start_t_s << " s, " << off_height(f)
                     << " m off the path's height at most (the bare speed test: " << off_height(bare) << " m), "
                     << f.summary.min_separation_m << " m from the surface");
        REQUIRE(std::isfinite(f.summary.avoid_start_t_s)); // the avoidance this case is about
        CHECK_FALSE(has_mode_event(f, "climb up to"));
        CHECK_FALSE(has_mode_event(f, "descend up to"));
        // Measured: 15.5-20.6 m off the path's height at most (the point mass's turn, tracking
        // weights scaled to 0.05); with the bare speed test it escaped, 65.6-74.5 m.
        CHECK(off_height(f) < 0.5 * sas.vertical_escape_m);
        CHECK(has_mode_event(bare, "climb up to"));
        CHECK(off_height(bare) > 0.8 * sas.vertical_escape_m);
        CHECK_FALSE(f.summary.collided);
        CHECK(f.summary.min_separation_m >= 100.0);
    }
}

TEST_CASE("sense & avoid with the tracked source: an intruder closing on a constant bearing is avoided within a "
          "second of its first detection, before its range is observable",
          "[sensing][sense-and-avoid][tracker]")
{
    // An intruder at 20 m/s heading 140 deg (south-east), meeting the own track 45 s ahead: seen
    // 18 deg left of the nose at 1.9 km, closing at 42 m/s on a constant bearing. The bearings fit
    // one pacing the own ship as well, and from the velocity prior's mean (0) every EKF took that
    // one: the avoidance waited for the looming cue.
    const double tc = 45.0, off = deg_to_rad(-40.0);
    const Vec3 meet(25.0 * tc, 0.0, 1000.0);
    const Vec3 vi(-20.0 * std::cos(off), -20.0 * std::sin(off), 0.0);
    const Vec3 start = meet - tc * vi;
    const sensing::Obstacle intruder = sphere(start, 5.0, vi);
    mission::SenseAndAvoidSettings sas = point_mass_sas();
    sas.range.source = sensing::RangeSource::tracked;
    mission::SenseAndAvoidSettings means_only = sas;
    means_only.young_track_sigmas = 0.0;
    const Flight late = fly({intruder}, means_only, 40.0);
    const Flight f = fly({intruder}, sas, 40.0);
    INFO("first detection " << f.summary.first_detection_t_s << " s; avoiding from " << f.summary.avoid_start_t_s
                            << " s (the EKFs' means only: " << late.summary.avoid_start_t_s << " s)");
    REQUIRE(std::isfinite(f.summary.first_detection_t_s));
    CHECK(f.summary.avoid_start_t_s <= f.summary.first_detection_t_s + 1.0);
    // Measured: detected at 1 s, avoided from 1 s (2 s with young_track_after_s = 1 s); from the
    // EKFs' means only, from 4 s.
    CHECK(!(late.summary.avoid_start_t_s <= late.summary.first_detection_t_s + 2.0));
    CHECK_FALSE(f.summary.collided);
}

TEST_CASE("sense & avoid: past its CPA an intruder avoided alone is held at its bearing, not turned further aft",
          "[sensing][sense-and-avoid]")
{
    // A 40 m/s intruder from 45 deg right of the nose, seen late (350 m, ~6 s before its CPA),
    // through the own track 40 m below it: the passing turn cannot reach the cone in time and
    // the CPA falls inside the passing distance. Past it the cone asked the obstacle aft of
    // abeam (passing_bearing inside pass_m), a second hard turn with the range already
    // opening: on the Aerosonde it sank 25 m into the intruder's 100 ft (the encounter
    // campaign's mission 10).
    const double tc = 20.0, from = deg_to_rad(45.0);
    const Vec3 vi(-40.0 * std::cos(from), -40.0 * std::sin(from), 0.0);
    const sensing::Obstacle intruder = sphere(Vec3(25.0 * tc, 0.0, 1000.0 - 40.0) - tc * vi, 5.0, vi);
    mission::SenseAndAvoidSettings sas = point_mass_sas();
    sas.sensor.max_range_m = 350.0;
    sas.vertical_escape_m = 0.0; // the horizontal passing alone
    const Flight f = fly({intruder}, sas, tc + 10.0);
    sas.hold_course_past_cpa = false;
    const Flight g = fly({intruder}, sas, tc + 10.0);
    // The heading turned from the CPA of the flight to 5 s after it while still avoiding [rad].
    const auto turned_after_cpa = [](const Flight& x) {
        const double t0 = x.summary.encounters.front().min_range_t_s;
        double psi0 = std::numeric_limits<double>::quiet_NaN(), most = 0.0;
        for (const auto& r : x.log.rows) {
            if (r.t_s < t0 || r.t_s > t0 + 5.0 || r.mode != 1) continue; // avoiding, not the rejoin
            if (std::isnan(psi0)) psi0 = r.euler.z();
            most = std::max(most, std::abs(wrap_pi(r.euler.z() - psi0)));
        }
        return most;
    };
    INFO("after the CPA: held " << rad_to_deg(turned_after_cpa(f)) << " deg, the cone's bound "
                                << rad_to_deg(turned_after_cpa(g)) << " deg; min range "
                                << f.summary.encounters.front().min_range_m << " / "
                                << g.summary.encounters.front().min_range_m << " m");
    REQUIRE(std::isfinite(f.summary.avoid_start_t_s));
    CHECK(f.summary.encounters.front().min_range_m < 230.0); // inside the passing distance, as set up
    CHECK_FALSE(f.summary.collided);
    // Measured: 42 deg held (the turn under way), 111 deg with the cone's bound.
    CHECK(turned_after_cpa(f) < 0.5 * turned_after_cpa(g));
    CHECK(turned_after_cpa(g) > deg_to_rad(10.0));
}

TEST_CASE("sense & avoid: a cooperative intruder is known from its reports, not the camera",
          "[sensing][sense-and-avoid][cooperative]")
{
    mission::SenseAndAvoidSettings sas = point_mass_sas();
    sas.range.source = sensing::RangeSource::tracked;
    sensing::Obstacle o = sphere(Vec3(1800, 0, 1000), 10.0, Vec3(-20, 0, 0));
    o.cooperative = true;
    const Flight f = fly({o}, sas, 40.0);
    const mission::SensingRecord& r = f.summary.sensing.front();
    CHECK(r.source == sensing::RangeSource::cooperative);
    CHECK(r.frames == 0);
    CHECK(r.reports == 40); // 1 Hz over 40 s: reports 0 to 39
    // Reports of 15 m horizontal / 10 m vertical noise: the range the solves used is close.
    CHECK(r.rms_range_error_m() < 40.0);
    CHECK_FALSE(f.summary.collided);
    CHECK(f.summary.min_separation_m >= 150.0);
    // Under the oracle the cooperative flag changes nothing: the truth for every obstacle.
    sas.range.source = sensing::RangeSource::true_range;
    CHECK(fly({o}, sas, 5.0).summary.sensing.front().source == sensing::RangeSource::true_range);
}

TEST_CASE("sense & avoid settings: bad input throws mms::Error", "[sensing][sense-and-avoid][bad-input]")
{
    mission::SenseAndAvoidSettings s;
    s.tracking_scale_avoiding = -1.0;
    CHECK_THROWS_AS(mission::SenseAndAvoid({}, s), Error);
    s = {};
    s.sigma_weight = -2.0;
    CHECK_THROWS_AS(mission::SenseAndAvoid({}, s), Error);
    s = {};
    s.cone_margin = 0.5;
    CHECK_THROWS_AS(mission::SenseAndAvoid({}, s), Error);
    s = {};
    s.vertical_escape_m = -1.0;
    CHECK_THROWS_WITH(mission::SenseAndAvoid({}, s), Catch::Contains("vertical_escape_m must be finite and >= 0"));
    s = {};
    s.vertical_escape_rate_mps = 0.0;
    CHECK_THROWS_AS(mission::SenseAndAvoid({}, s), Error);
    s = {};
    s.terrain_descent_margin_m = std::nan("");
    CHECK_THROWS_WITH(mission::SenseAndAvoid({}, s), Catch::Contains("terrain_descent_margin_m must be finite"));
    s = {};
    s.back_to_path_min_cpa_s = -1.0;
    CHECK_THROWS_WITH(mission::SenseAndAvoid({}, s), Catch::Contains("back_to_path_min_cpa_s must be finite"));
    s = {};
    s.young_track_sigmas = -1.0;
    CHECK_THROWS_WITH(mission::SenseAndAvoid({}, s), Catch::Contains("young_track_sigmas"));
    s = {};
    s.young_track_max_speed_mps = std::nan("");
    CHECK_THROWS_AS(mission::SenseAndAvoid({}, s), Error);
    s = {};
    s.vertical_support_sigmas = -0.5;
    CHECK_THROWS_AS(mission::SenseAndAvoid({}, s), Error);
    s = {};
    s.sensor.max_range_m = 0.0;
    CHECK_THROWS_AS(mission::SenseAndAvoid({}, s), Error);
    CHECK_THROWS_AS(mission::SenseAndAvoid({sphere(Vec3(1, 2, 3), -4.0)}, {}), Error);
    s = {};
    s.camera.bearing_sigma_rad = -1e-3; // a negative noise level
    CHECK_THROWS_WITH(mission::SenseAndAvoid({}, s),
                      Catch::Contains("bearing_sigma_rad must be in [0, 0.5] rad, got -0.001"));
    s = {};
    s.camera.p_max = 2.0;
    CHECK_THROWS_WITH(mission::SenseAndAvoid({}, s), Catch::Contains("p_max must be a probability in [0, 1], got 2"));
    s = {};
    s.range.source = sensing::RangeSource::cooperative; // per obstacle, not a policy
    CHECK_THROWS_WITH(mission::SenseAndAvoid({}, s), Catch::Contains("cannot be 'cooperative'"));
    // An intruder with NaN velocities.
    CHECK_THROWS_WITH(mission::SenseAndAvoid({sphere(Vec3(1, 2, 3), 4.0, Vec3(std::nan(""), 0, 0))}, {}),
                      Catch::Contains("obstacle velocity [m/s] must be finite"));
    CHECK_THROWS_WITH(mission::range_source_from_string("truth"), Catch::Contains("tracked or oracle, got 'truth'"));
}
