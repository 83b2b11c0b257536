#include <catch2/catch.hpp>

#include <cmath>
#include <limits>
#include <span>
#include <vector>

#include "mms/guidance/avoidance_modes.hpp"

using mms::Vec3;
using namespace mms::guidance;

namespace {

/// A scripted encounter in NED: own ship at `own` with velocity `vown`, a sphere of `radius` at
/// `obs` moving at `vobs`; the threat as the supervisor would build it (true range).
Threat threat(const Vec3& own, const Vec3& vown, const Vec3& obs, const Vec3& vobs, double radius, int id = 1)
{
    return assess_threat(id, obs - own, vobs, vown, radius);
}

} // namespace

TEST_CASE("static obstacle on the path: avoid at detection, rejoin once behind, track when back",
          "[guidance][avoidance]")
{
    // Path: north along y = 0 at 25 m/s. Obstacle (radius 20 m) on the path 1500 m ahead. The
    // script flies the avoidance as a 300 m lateral offset (y = -300 from t = 20 s), then returns.
    AvoidanceModeLogic logic;
    const Vec3 obs(1500.0, 0.0, -1000.0), v(25.0, 0.0, 0.0);
    double rejoin_t = -1.0, track_t = -1.0;
    for (double t = 0.0; t <= 120.0; t += 0.5) {
        const double y = t < 20.0 ? -15.0 * t : (t < 80.0 ? -300.0 : std::min(0.0, -300.0 + 15.0 * (t - 80.0)));
        const Vec3 own(25.0 * t, y, -1000.0);
        const std::vector<Threat> th{threat(own, v, obs, Vec3::Zero(), 20.0)};
        const AvoidanceMode before = logic.mode();
        const AvoidanceMode m = logic.update(t, th, std::abs(y));
        if (t == 0.0) {
            CHECK(m == AvoidanceMode::avoiding);
            CHECK(logic.active_obstacle() == 1);
        }
        if (before == AvoidanceMode::avoiding && m == AvoidanceMode::rejoining) rejoin_t = t;
        if (before == AvoidanceMode::rejoining && m == AvoidanceMode::tracking) track_t = t;
    }
    // Behind = 150 m past the CPA (behind_distance_m): x = 1650 at t = 66 s (0.5 s steps).
    CHECK(rejoin_t == Approx(66.0));
    // Back on the path: |y| < 10 m first at t = 80 + 290/15 = 99.33 -> the 99.5 update.
    CHECK(track_t == Approx(99.5));
    const auto& log = logic.transitions();
    REQUIRE(log.size() == 3);
    CHECK(log[0].t_s == 0.0);
    CHECK(log[0].from == AvoidanceMode::tracking);
    CHECK(log[0].to == AvoidanceMode::avoiding);
    CHECK_THAT(log[0].reason, Catch::Contains("collision course") && Catch::Contains("in 60.0 s"));
    CHECK_THAT(log[1].reason, Catch::Contains("behind") && Catch::Contains("clear"));
    CHECK_THAT(log[2].reason, Catch::Contains("cross-track"));
    CHECK(log[2].to == AvoidanceMode::tracking);
    CHECK_FALSE(logic.active_obstacle());
}

TEST_CASE("obstacles that are not a collision course leave the aircraft tracking", "[guidance][avoidance]")
{
    AvoidanceModeLogic logic;
    const Vec3 own(0, 0, -1000), v(25, 0, 0);
    // 200 m to the side of the path (surface 180 m > 150 m).
    CHECK(logic.update(0.0, std::vector<Threat>{threat(own, v, {1500, 200, -1000}, Vec3::Zero(), 20)}, 0.0) ==
          AvoidanceMode::tracking);
    // On the path but its CPA is beyond the 90 s look-ahead (2500 m at 25 m/s = 100 s).
    CHECK(logic.update(1.0, std::vector<Threat>{threat(own, v, {2500, 0, -1000}, Vec3::Zero(), 20)}, 0.0) ==
          AvoidanceMode::tracking);
    // Behind the aircraft on the path line: opening, never a threat.
    CHECK(logic.update(2.0, std::vector<Threat>{threat(own, v, {-300, 0, -1000}, Vec3::Zero(), 20)}, 0.0) ==
          AvoidanceMode::tracking);
    CHECK(logic.transitions().empty());
    // The boundary is the safety radius from the SURFACE: a 60 m sphere 200 m to the side passes
    // 140 m from its surface: a threat.
    CHECK(logic.update(3.0, std::vector<Threat>{threat(own, v, {1500, 200, -1000}, Vec3::Zero(), 60)}, 0.0) ==
          AvoidanceMode::avoiding);
}

TEST_CASE("moving intruders: head-on, crossing and overtaken are judged by their CPA", "[guidance][avoidance]")
{
    const Vec3 own(0, 0, -1000), v(25, 0, 0);
    const auto first_mode = [&](const Vec3& obs, const Vec3& vobs) {
        AvoidanceModeLogic logic;
        return logic.update(0.0, std::vector<Threat>{threat(own, v, obs, vobs, 0.0)}, 0.0);
    };
    // Head-on at 60 m/s closing, 1800 m: CPA in 30 s at 0 m.
    CHECK(first_mode({1800, 0, -1000}, {-35, 0, 0}) == AvoidanceMode::avoiding);
    // Head-on but offset 400 m: no threat.
    CHECK(first_mode({1800, 400, -1000}, {-35, 0, 0}) == AvoidanceMode::tracking);
    // 90-degree crossing from the right that meets us at (1000, 0) after 40 s.
    CHECK(first_mode({1000, 1000, -1000}, {0, -25, 0}) == AvoidanceMode::avoiding);
    // The same crossing 20 s early: it passes 500 m ahead of us.
    CHECK(first_mode({1000, 500, -1000}, {0, -25, 0}) == AvoidanceMode::tracking);
    // Overtaking a 15 m/s intruder 400 m ahead on the path: CPA in 40 s at 0 m.
    CHECK(first_mode({400, 0, -1000}, {15, 0, 0}) == AvoidanceMode::avoiding);
    // The same intruder flying faster than us: never closes.
    CHECK(first_mode({400, 0, -1000}, {30, 0, 0}) == AvoidanceMode::tracking);
}

TEST_CASE("a lost obstacle ends the avoidance, a new threat interrupts the rejoin", "[guidance][avoidance]")
{
    AvoidanceModeLogic logic;
    const Vec3 own(0, 0, -1000), v(25, 0, 0);
    const std::vector<Threat> a{threat(own, v, {1000, 0, -1000}, Vec3::Zero(), 10, 7)};
    REQUIRE(logic.update(0.0, a, 0.0) == AvoidanceMode::avoiding);
    CHECK(logic.active_obstacle() == 7);
    // Still ahead and closing (though diverted: CPA now outside the radius): keep avoiding.
    const std::vector<Threat> diverted{threat({500, -300, -1000}, v, {1000, 0, -1000}, Vec3::Zero(), 10, 7)};
    CHECK(logic.update(20.0, diverted, 300.0) == AvoidanceMode::avoiding);
    // Occluded / out of range: no detections.
    CHECK(logic.update(21.0, std::span<const Threat>{}, 300.0) == AvoidanceMode::rejoining);
    CHECK_THAT(logic.transitions().back().reason, Catch::Contains("no longer detected"));
    // A second obstacle appears on a collision course while rejoining.
    const std::vector<Threat> b{threat({600, -300, -1000}, v, {1400, -300, -1000}, Vec3::Zero(), 10, 8)};
    CHECK(logic.update(22.0, b, 300.0) == AvoidanceMode::avoiding);
    CHECK(logic.active_obstacle() == 8);
    CHECK(logic.transitions().size() == 3);
    // Several threats: the earliest CPA is the active one.
    AvoidanceModeLogic two;
    const std::vector<Threat> both{threat(own, v, {1500, 0, -1000}, Vec3::Zero(), 10, 1),
                                   threat(own, v, {800, 50, -1000}, Vec3::Zero(), 10, 2)};
    two.update(0.0, both, 0.0);
    CHECK(two.active_obstacle() == 2);
}

TEST_CASE("an unobservable track is never judged clear or behind: the avoidance goes on until it is observable",
          "[guidance][avoidance][observable]")
{
    // The tracker's failure this guards against: a static obstacle 1000 m ahead whose estimate,
    // with the range unobservable, swung to an intruder pacing away at 40 m/s. Taken at its word
    // it is clear (ranges opening, no collision course) and the aircraft rejoins into it.
    const Vec3 own(0, 0, -1000), v(25, 0, 0);
    const std::vector<Threat> ahead{threat(own, v, {1000, 0, -1000}, Vec3::Zero(), 10, 3)};
    Threat swung = threat(own, v, {1000, 0, -1000}, Vec3(40, 0, 0), 10, 3);
    for (const bool observable : {true, false}) {
        AvoidanceModeLogic logic;
        REQUIRE(logic.update(0.0, ahead, 0.0) == AvoidanceMode::avoiding);
        swung.observable = observable;
        const std::vector<Threat> th{swung};
        CHECK(logic.is_clear(swung) == observable);
        const AvoidanceMode m = logic.update(1.0, th, 50.0);
        CHECK(m == (observable ? AvoidanceMode::rejoining : AvoidanceMode::avoiding));
    }
    // The first test's script (static obstacle 1500 m ahead, passed 300 m aside) with its track
    // unobservable from 40 s to 90 s: no rejoin at 66 s (behind), only once it is observable again.
    AvoidanceModeLogic logic;
    const Vec3 obs(1500.0, 0.0, -1000.0);
    double rejoin_t = -1.0;
    for (double t = 0.0; t <= 120.0; t += 0.5) {
        const double y = t < 20.0 ? -15.0 * t : -300.0;
        std::vector<Threat> th{threat(Vec3(25.0 * t, y, -1000.0), v, obs, Vec3::Zero(), 20.0)};
        th[0].observable = t < 40.0 || t >= 90.0;
        const AvoidanceMode before = logic.mode();
        if (logic.update(t, th, std::abs(y)) == AvoidanceMode::rejoining && before == AvoidanceMode::avoiding)
            rejoin_t = t;
    }
    CHECK(rejoin_t == Approx(90.0));
}

TEST_CASE("a rejoin whose predicted track re-enters the protected volume is not started: the avoidance goes on",
          "[guidance][avoidance][rejoin]")
{
    // The first test's script (static obstacle 1500 m ahead, passed 300 m aside), with the
    // supervisor's verdict on the rejoin it would start: its track predicted to pass 170 m from
    // the surface (inside 1.25 safety radii) until 80 s, 200 m after. Behind at 66 s by the
    // path's course, but the rejoin waits for its track to clear; the reason says by how much.
    AvoidanceModeLogic logic;
    const Vec3 obs(1500.0, 0.0, -1000.0), v(25.0, 0.0, 0.0);
    double rejoin_t = -1.0;
    for (double t = 0.0; t <= 120.0; t += 0.5) {
        const double y = t < 20.0 ? -15.0 * t : -300.0;
        std::vector<Threat> th{threat(Vec3(25.0 * t, y, -1000.0), v, obs, Vec3::Zero(), 20.0)};
        th[0].rejoin_miss_m = t < 80.0 ? 170.0 : 200.0;
        th[0].rejoin_clear = t >= 80.0;
        if (t >= 66.0 && t < 80.0) CHECK_FALSE(logic.is_clear(th[0]));
        const AvoidanceMode before = logic.mode();
        if (logic.update(t, th, std::abs(y)) == AvoidanceMode::rejoining && before == AvoidanceMode::avoiding)
            rejoin_t = t;
    }
    CHECK(rejoin_t == Approx(80.0));
    REQUIRE(logic.transitions().size() >= 2);
    CHECK_THAT(logic.transitions()[1].reason,
               Catch::Contains("behind") && Catch::Contains("the rejoin passes 200.0 m"));
    // The volume a point of the track must stay out of: rejoin_clear_factor (1.25) safety radii.
    const Threat t0 = threat(Vec3::Zero(), v, obs, Vec3::Zero(), 20.0);
    CHECK(logic.rejoin_point_clear(t0, Vec3(20.0 + 188.0, 0.0, 0.0)));
    CHECK_FALSE(logic.rejoin_point_clear(t0, Vec3(20.0 + 187.0, 0.0, 0.0)));
}

TEST_CASE("avoidance logic bad input throws mms::Error", "[guidance][avoidance][bad-input]")
{
    AvoidanceSettings s;
    s.safety_radius_m = -150.0;
    CHECK_THROWS_AS(AvoidanceModeLogic(s), mms::Error);
    s = AvoidanceSettings{};
    s.look_ahead_s = std::numeric_limits<double>::quiet_NaN();
    CHECK_THROWS_AS(AvoidanceModeLogic(s), mms::Error);
    s = AvoidanceSettings{};
    s.rejoin_clear_factor = 0.5;
    CHECK_THROWS_WITH(AvoidanceModeLogic(s), Catch::Contains("rejoin_clear_factor"));
    AvoidanceModeLogic logic;
    CHECK_THROWS_AS(logic.update(std::numeric_limits<double>::quiet_NaN(), {}, 0.0), mms::Error);
    CHECK_THROWS_AS(logic.update(0.0, {}, std::numeric_limits<double>::infinity()), mms::Error);
    logic.update(5.0, {}, 0.0);
    CHECK_THROWS_WITH(logic.update(4.0, {}, 0.0), Catch::Contains("backwards"));
}

TEST_CASE("passing bearing: the collision-cone edge for static obstacles, the velocity-obstacle edge for intruders",
          "[guidance][avoidance]")
{
    const Vec3 v(25, 0, 0);
    // Static, 800 m ahead, pass at 200 m: asin(200 / 800) either side.
    CHECK(passing_bearing(Vec3(800, 0, 0), Vec3::Zero(), v, 200.0, 1.0) == Approx(std::asin(0.25)).margin(1e-5));
    CHECK(passing_bearing(Vec3(800, 0, 0), Vec3::Zero(), v, 200.0, -1.0) == Approx(-std::asin(0.25)).margin(1e-5));
    // The bearing is relative to the line of sight, whatever the own heading: obstacle 800 m east.
    CHECK(passing_bearing(Vec3(0, 800, 0), Vec3::Zero(), v, 200.0, 1.0) == Approx(std::asin(0.25)).margin(1e-5));
    // Already passing (offset 45 deg > asin(1/4)): the bearing is still the cone edge (the nearest
    // heading), not the current one.
    CHECK(passing_bearing(Vec3(600, 600, 0), Vec3::Zero(), v, 200.0, 1.0) ==
          Approx(std::asin(200.0 / std::hypot(600.0, 600.0))).margin(1e-5));
    // Inside the passing distance: aft of abeam.
    CHECK(passing_bearing(Vec3(100, 0, 0), Vec3::Zero(), v, 200.0, 1.0) ==
          Approx(mms::pi / 2 + std::acos(0.5)).margin(1e-12));
    // Head-on intruder at 20 m/s: the heading offset must exceed the static cone, and flying it
    // passes the intruder at 200 m.
    const Vec3 r(1800, 0, 0), vo(-20, 0, 0);
    const double b = passing_bearing(r, vo, v, 200.0, 1.0);
    CHECK(b > std::asin(200.0 / 1800.0) * 1.5);
    const Vec3 vown = 25.0 * Vec3(std::cos(-b), std::sin(-b), 0.0); // obstacle to the right at bearing b
    CHECK(mms::sensing::closest_approach(r, vo - vown).distance_m == Approx(200.0).margin(0.01));
    CHECK_THROWS_AS(passing_bearing(r, vo, v, -1.0, 1.0), mms::Error);
}

namespace {
/// The example's 90-degree crossing: own ship at the origin flying north at 25 m/s, an intruder at
/// `speed` from the east (`from_right` = +1) or west (-1) that would meet it on the path after
/// `range / closing` s.
struct Crossing {
    Vec3 relative, velocity;
};
Crossing crossing(double speed, double from_right, double range = 1900.0)
{
    const double tm = range / std::hypot(25.0, speed);
    return {Vec3(25.0 * tm, from_right * speed * tm, 0.0), Vec3(0.0, -from_right * speed, 0.0)};
}
} // namespace

TEST_CASE("passing side and bearing: behind a crossing intruder from either side, the velocity-obstacle edge "
          "on both sides, starboard otherwise",
          "[guidance][avoidance]")
{
    const Vec3 v(25, 0, 0);
    const double pass = 245.0; // radius 20 m + 1.5 x 150 m, the supervisor's cone
    for (const double speed : {20.0, 35.0, 54.5}) {       // closing 32, 43, 60 m/s
        for (const double from_right : {1.0, -1.0}) {
            CAPTURE(speed, from_right);
            const Crossing c = crossing(speed, from_right);
            const PassingSide p = choose_passing_side(c.relative, c.velocity, v, pass);
            // Behind it: from the right keep it to port and turn right (towards where it came from).
            CHECK(p.side == -from_right);
            CHECK(p.across_mps == Approx(-from_right * speed * c.relative.x() / c.relative.norm()));
            CHECK(p.bearing_rad == Approx(passing_bearing(c.relative, c.velocity, v, pass, p.side)));
            // Both edges are real turns away from the (constant-bearing) collision course: flying
            // either heading straight passes at the passing distance, on the side asked for. (The
            // bearing of the line of sight was returned as 0 for both: no turn at all.)
            for (const double side : {1.0, -1.0}) {
                const double turn = side > 0 ? p.turn_starboard_rad : p.turn_port_rad;
                CHECK(turn * side < -0.05); // starboard side: turn left; port: right
                const Vec3 vown = 25.0 * Vec3(std::cos(turn), std::sin(turn), 0.0);
                const auto cpa = mms::sensing::closest_approach(c.relative, c.velocity - vown);
                CHECK(cpa.distance_m == Approx(pass).margin(0.5));
                // It passes on that side: at the CPA it is to the right (side +1) of the own track.
                const Vec3 at = c.relative + cpa.time_s * (c.velocity - vown);
                CHECK((vown.x() * at.y() - vown.y() * at.x()) * side > 0.0);
            }
            // The chosen heading crosses the intruder's track after the intruder went by (behind it).
            const double h = from_right > 0 ? p.turn_port_rad : p.turn_starboard_rad;
            const Vec3 vown = 25.0 * Vec3(std::cos(h), std::sin(h), 0.0);
            const double t_cross = c.relative.x() / vown.x();
            const double intruder_y = c.relative.y() + c.velocity.y() * t_cross;
            CHECK((vown.y() * t_cross - intruder_y) * from_right > 0.0);
        }
    }
    // Static obstacle dead ahead or off the path, head-on and overtaken intruders: nothing crosses
    // the line of sight: starboard, the paper's side.
    CHECK(choose_passing_side(Vec3(1000, 0, 0), Vec3::Zero(), v, pass).side == 1.0);
    CHECK(choose_passing_side(Vec3(1900, 0, 0), Vec3(-20, 0, 0), v, pass).side == 1.0);
    CHECK(choose_passing_side(Vec3(1900, 0, 0), Vec3(10, 0, 0), v, pass).side == 1.0);
    const Vec3 left(std::sqrt(1000.0 * 1000.0 - 50.0 * 50.0), -50.0, 0.0);
    const PassingSide pl = choose_passing_side(left, Vec3::Zero(), v, pass);
    CHECK(pl.side == 1.0);
    CHECK(pl.turn_port_rad == Approx(std::asin(pass / 1000.0) - std::asin(0.05)).margin(1e-5));
    CHECK(pl.turn_starboard_rad == Approx(-std::asin(pass / 1000.0) - std::asin(0.05)).margin(1e-5));
    CHECK_THROWS_AS(choose_passing_side(Vec3(std::numeric_limits<double>::quiet_NaN(), 0, 0), Vec3::Zero(), v, pass),
                    mms::Error);
    CHECK_THROWS_AS(choose_passing_side(Vec3(1000, 0, 0), Vec3::Zero(), v, -1.0), mms::Error);
}

TEST_CASE("crab angle: the heading course - crab flies the ground course in any wind", "[guidance][avoidance][wind]")
{
    const double va = 20.0;
    // Every course and every wind direction at 5 and 12 m/s: the air velocity along the heading plus
    // the wind points along the course (what the cone's bearing is measured from), ahead of it.
    for (const double w : {5.0, 12.0})
        for (int c = 0; c < 16; ++c)
            for (int d = 0; d < 16; ++d) {
                const double course = mms::wrap_pi(c * mms::pi / 8.0), from = d * mms::pi / 8.0;
                const Vec3 wind = mms::wind_from(w, mms::rad_to_deg(from));
                const double heading = course - crab_angle(course, va, wind);
                const Vec3 ground = va * Vec3(std::cos(heading), std::sin(heading), 0.0) + wind;
                INFO("course " << course << " wind from " << from << " at " << w);
                CHECK(mms::angle_diff(std::atan2(ground.y(), ground.x()), course) == Approx(0.0).margin(1e-9));
            }
    // The default mission's case: 12 m/s from north, course 74.6 deg: 35.3 deg, the heading left of the
    // course (the wind from the left pushes the track right of the nose).
    const double course = 74.6 * mms::pi / 180.0;
    CHECK(crab_angle(course, va, Vec3(-12.0, 0.0, 0.0)) == Approx(std::asin(12.0 * std::sin(course) / va)));
    CHECK(crab_angle(course, va, Vec3(-12.0, 0.0, 0.0)) * 180.0 / mms::pi == Approx(35.3).margin(0.1));
    // Head and tail winds need none; no airspeed, none; a crosswind beyond the airspeed is held short of 90 deg.
    CHECK(crab_angle(0.0, va, Vec3(-8.0, 0.0, 0.0)) == Approx(0.0).margin(1e-12));
    CHECK(crab_angle(0.0, va, Vec3(8.0, 0.0, 0.0)) == Approx(0.0).margin(1e-12));
    CHECK(crab_angle(0.3, 0.5, Vec3(0.0, 10.0, 0.0)) == 0.0);
    CHECK(crab_angle(0.0, va, Vec3(0.0, 30.0, 0.0)) == Approx(std::asin(0.95)));
    CHECK(crab_angle(0.0, va, Vec3(0.0, -30.0, 0.0)) == Approx(-std::asin(0.95)));
}

TEST_CASE("closest approach along the planned path: the straight CPA on a straight path, the turn's where it turns",
          "[guidance][avoidance]")
{
    // A straight path at 25 m/s north: the same CPA as the straight-line formula.
    const Vec3 rel(1200.0, 300.0, -20.0), vobs(-20.0, -5.0, 0.5), vown(25.0, 0.0, 0.0);
    std::vector<Vec3> straight;
    for (int k = 0; k <= 90; ++k) straight.push_back(static_cast<double>(k) * vown);
    Vec3 at = Vec3::Zero();
    const auto along = closest_approach_along(rel, vobs, straight, 1.0, at);
    const auto line = mms::sensing::closest_approach(rel, vobs - vown);
    CHECK(along.time_s == Approx(line.time_s).epsilon(1e-9));
    CHECK(along.distance_m == Approx(line.distance_m).epsilon(1e-9));
    CHECK(at.norm() == Approx(along.distance_m));
    // The path turns east after 20 s (a 90 deg corner) towards an intruder flying north on
    // y = 800 m: the present course passes it 800 m off, the path meets it.
    const Vec3 r2(700.0, 800.0, 0.0), v2(-5.0, 0.0, 0.0);
    std::vector<Vec3> corner;
    for (int k = 0; k <= 90; ++k)
        corner.push_back(k <= 20 ? Vec3(25.0 * k, 0.0, 0.0) : Vec3(500.0, 25.0 * (k - 20), 0.0));
    const auto turn = closest_approach_along(r2, v2, corner, 1.0, at);
    CHECK(mms::sensing::closest_approach(r2, v2 - vown).distance_m > 700.0);
    CHECK(turn.distance_m < 110.0);
    CHECK(turn.time_s > 20.0);
    CHECK(turn.time_s < 60.0);
    CHECK_THROWS_AS(closest_approach_along(r2, v2, std::span<const Vec3>(corner.data(), 1), 1.0, at), mms::Error);
    CHECK_THROWS_AS(closest_approach_along(r2, v2, corner, 0.0, at), mms::Error);
}

TEST_CASE("a collision course along the planned path starts the avoidance the present course does not, and keeps "
          "it from ending",
          "[guidance][avoidance]")
{
    AvoidanceModeLogic logic;
    // On the present course the intruder passes 400 m off: not a threat.
    Threat t = threat(Vec3::Zero(), Vec3(25.0, 0.0, 0.0), Vec3(1500.0, 400.0, 0.0), Vec3(-20.0, 0.0, 0.0), 5.0);
    REQUIRE_FALSE(logic.on_collision_course(t));
    // The planned path meets it 40 m off in 30 s.
    t.intent_cpa = mms::sensing::ClosestApproach{30.0, 40.0};
    t.relative_at_intent_cpa = Vec3(0.0, 40.0, 0.0);
    CHECK(logic.on_collision_course(t));
    CHECK(logic.update(0.0, std::vector<Threat>{t}, 0.0) == AvoidanceMode::avoiding);
    CHECK_THAT(logic.transitions().back().reason, Catch::Contains("along the planned path: CPA 35.0 m"));
    CHECK_FALSE(logic.is_clear(t));
    // A nearest point at the end of the look-ahead is not a CPA within it.
    t.intent_cpa->time_s = AvoidanceSettings{}.look_ahead_s;
    CHECK_FALSE(logic.on_collision_course(t));
    // The planned path passes it outside: clear by the same test as before.
    t.intent_cpa = mms::sensing::ClosestApproach{30.0, 900.0};
    t.relative_at_intent_cpa = Vec3(0.0, 900.0, 0.0);
    CHECK_FALSE(logic.on_collision_course(t));
}

TEST_CASE("while avoiding, the most urgent obstacle is judged on the course flown, not on the plan left",
          "[guidance][avoidance]")
{
    AvoidanceModeLogic logic;
    // Obstacle 1 is a collision course only along the plan (its CPA there in 5 s); obstacle 2 on
    // the course flown (in 30 s).
    Threat plan_only =
        threat(Vec3::Zero(), Vec3(25.0, 0.0, 0.0), Vec3(1500.0, 600.0, 0.0), Vec3(-20.0, 0.0, 0.0), 5.0, 1);
    plan_only.intent_cpa = mms::sensing::ClosestApproach{5.0, 40.0};
    plan_only.relative_at_intent_cpa = Vec3(0.0, 40.0, 0.0);
    const Threat flown = threat(Vec3::Zero(), Vec3(25.0, 0.0, 0.0), Vec3(600.0, 0.0, 0.0), Vec3(5.0, 0.0, 0.0), 5.0, 2);
    REQUIRE(logic.on_collision_course_now(flown));
    REQUIRE_FALSE(logic.on_collision_course_now(plan_only));
    // Tracking, the plan's earlier CPA is the most urgent.
    const std::vector<Threat> both{plan_only, flown};
    REQUIRE(logic.update(0.0, both, 0.0) == AvoidanceMode::avoiding);
    CHECK(logic.active_obstacle() == 1);
    // Avoiding, the one on the course flown is steered on.
    CHECK(logic.update(0.5, both, 50.0) == AvoidanceMode::avoiding);
    CHECK(logic.active_obstacle() == 2);
}
