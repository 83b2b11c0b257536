// Cost terms (paper eq. 10-11): closed-form values on hand-made stages, the inf-weight rule,
// typed access and extension of a CostSum, and bad weights as a clear mms::Error.
#include <catch2/catch.hpp>

#include <array>
#include <cmath>
#include <limits>
#include <utility>
#include <vector>

#include "mms/control/cost_terms.hpp"

using namespace mms;
using namespace mms::control;

namespace {

struct StageData {
    FlightSample f;
    control::ReferencePoint ref;
    std::array<double, 4> state{}, u{0.1, -0.2, 0.05, 0.6}, slope{0.5, 0.0, -0.25, 0.1};
    Stage stage() const { return Stage{1, 40, 0.025, 0.025, f, state, u, slope, ref}; }
};

/// A user's own term: no edit to the controller, only the concept.
struct AltitudeBand {
    double floor_m = 900.0, weight = 2.0;
    double stage(const Stage& s) const { return std::max(0.0, floor_m + s.flight.position_ned.z()) * weight; }
};

} // namespace

TEST_CASE("cost terms: PositionTracking in the path's axes weighs along and across the reference's course",
          "[control][cost]")
{
    StageData d;
    d.ref.position_ned = Vec3(100.0, 50.0, -1000.0);
    d.ref.course = pi / 2; // east
    // 1 m ahead (east), 2 m to the left (north) and 0.5 m low of the reference point.
    d.f.position_ned = d.ref.position_ned + Vec3(2.0, 1.0, 0.5);
    const Stage s = d.stage();
    const PositionTracking path{Vec3(1.0, 5.0, 3.0), PositionAxes::path};
    CHECK(path.stage(s) == Approx(1.0 * 1.0 + 5.0 * 4.0 + 3.0 * 0.25));
    // The same weights in NED put the across-track weight on the east (here along-track) error.
    CHECK(PositionTracking{Vec3(1.0, 5.0, 3.0)}.stage(s) == Approx(1.0 * 4.0 + 5.0 * 1.0 + 3.0 * 0.25));
    // A clock error alone (along the course) costs only the along-track weight, whatever the course.
    for (const double chi : {-2.5, 0.0, 0.7, pi}) {
        d.ref.course = chi;
        d.f.position_ned = d.ref.position_ned + 3.0 * Vec3(std::cos(chi), std::sin(chi), 0.0);
        CHECK(path.stage(d.stage()) == Approx(9.0));
    }
}

TEST_CASE("cost terms: closed-form values", "[control][cost]")
{
    StageData d;
    d.f.position_ned = Vec3(10.0, -3.0, -1002.0);
    d.ref.position_ned = Vec3(8.0, 1.0, -1000.0);
    d.f.velocity_ned = Vec3(20.0, 20.0, -2.0);
    d.ref.course = 0.0;
    d.ref.climb = 0.0;
    d.f.airspeed = 27.0;
    d.ref.airspeed = 25.0;
    d.f.beta = 0.02;
    d.f.rates_body = Vec3(1.5, -0.1, 0.8);
    d.f.phi = -0.9;
    d.f.theta = 0.1;
    const Stage s = d.stage();
    CHECK(PositionTracking{Vec3(1, 2, 3)}.stage(s) == Approx(4.0 + 2 * 16.0 + 3 * 4.0));
    const double course = pi / 4, climb = std::atan2(2.0, std::hypot(20.0, 20.0));
    CHECK(CourseClimbTracking{2.0, 3.0}.stage(s) == Approx(2 * course * course + 3 * climb * climb));
    // A sample that carries its course and climb (the NMPC's batch sampler) is scored by them,
    // not by its velocity: here deliberately different ones.
    StageData filled = d;
    filled.f.course = 0.5;
    filled.f.climb = -0.1;
    CHECK(CourseClimbTracking{2.0, 3.0}.stage(filled.stage()) == Approx(2 * 0.25 + 3 * 0.01));
    CHECK(ground_course_climb(d.f) == std::pair(std::atan2(20.0, 20.0), std::atan2(2.0, std::hypot(20.0, 20.0))));
    CHECK(AirspeedHold{0.5}.stage(s) == Approx(0.5 * 4.0));
    CHECK(SideslipPenalty{100.0}.stage(s) == Approx(100.0 * 0.0004));
    CHECK(RateLimits{Vec3(1.0, 0.5, 0.5), 10.0, false}.stage(s) == Approx(10.0 * (0.25 + 0.09)));
    CHECK(AttitudeLimits{0.7, 0.35, 5.0}.stage(s) == Approx(5.0 * 0.04));
    CommandEffort e{Eigen::Vector4d(1, 1, 1, 2), Eigen::Vector4d(0, 0, 0, 0.5)};
    CHECK(e.stage(s) == Approx(0.01 + 0.04 + 0.0025 + 2 * 0.01));
    CHECK(SlopeEffort{Eigen::Vector4d(1, 1, 1, 1)}.stage(s) == Approx(0.25 + 0.0625 + 0.01));
    // An infinite weight on a zero slope costs nothing; on a non-zero one, +inf.
    CHECK(SlopeEffort{Eigen::Vector4d(0, std::numeric_limits<double>::infinity(), 0, 0)}.stage(s) == 0.0);
    CHECK(std::isinf(SlopeEffort{Eigen::Vector4d::Constant(std::numeric_limits<double>::infinity())}.stage(s)));
}

TEST_CASE("cost terms: terrain clearance barrier", "[control][cost]")
{
    terrain::GridGeometry g;
    g.rows = g.cols = 2;
    g.origin_north_m = g.origin_east_m = 0.0;
    g.spacing_north_m = g.spacing_east_m = 1000.0;
    const terrain::ElevationGrid ground(g, std::vector<float>(4, 500.0f));
    const TerrainClearance tc{&ground, 60.0, 10.0, 2.0};
    StageData d;
    d.f.position_ned = Vec3(100.0, 100.0, -600.0); // 100 m clearance
    CHECK(tc.stage(d.stage()) == 0.0);
    d.f.position_ned.z() = -540.0; // 40 m: 20 m inside the margin
    CHECK(tc.stage(d.stage()) == Approx(2.0 * 400.0));
    d.f.position_ned.z() = -505.0; // below the hard limit
    CHECK(std::isinf(tc.stage(d.stage())));
    d.f.position_ned = Vec3(-100.0, 100.0, -505.0); // off the map: no information, no cost
    CHECK(tc.stage(d.stage()) == 0.0);
    CHECK(TerrainClearance{}.stage(d.stage()) == 0.0);
}

TEST_CASE("cost terms: a CostSum sums its terms, gives typed access and takes a user's term", "[control][cost]")
{
    StageData d;
    d.f.position_ned = Vec3(1.0, 0.0, -880.0);
    d.ref.position_ned = Vec3(0.0, 0.0, -880.0);
    d.f.airspeed = 24.0;
    d.ref.airspeed = 25.0;
    CostSum<PositionTracking, AirspeedHold> c(PositionTracking{Vec3(1, 1, 1)}, AirspeedHold{3.0});
    CHECK(c.stage(d.stage()) == Approx(1.0 + 3.0));
    c.get<AirspeedHold>().weight = 0.0; // changed between solves
    CHECK(c.stage(d.stage()) == Approx(1.0));
    c.get<0>().weight.x() = 5.0;
    CHECK(c.stage(d.stage()) == Approx(5.0));
    static_assert(CostTerm<AltitudeBand>);
    const auto c2 = with_term(c, AltitudeBand{});
    CHECK(c2.stage(d.stage()) == Approx(5.0 + 2.0 * 20.0));
    const auto parts = c2.breakdown(d.stage());
    CHECK(parts[0] == Approx(5.0));
    CHECK(parts[2] == Approx(40.0));
}

TEST_CASE("cost terms: negative or NaN weights are a clear mms::Error", "[control][cost][bad_input]")
{
    CHECK_THROWS_WITH(PositionTracking{Vec3(1, -1, 1)}.validate(),
                      Catch::Contains("PositionTracking: weight must be >= 0"));
    CHECK_THROWS_AS(AirspeedHold{std::nan("")}.validate(), Error);
    CHECK_THROWS_AS(SideslipPenalty{-2.0}.validate(), Error);
    CHECK_THROWS_AS((RateLimits{Vec3(1, 1, -1), 1.0, false}.validate()), Error);
    CHECK_THROWS_AS((CommandEffort{Eigen::Vector2d(1, 1), Eigen::Vector3d(0, 0, 0), false}.validate()), Error);
    CHECK_THROWS_AS((TerrainClearance{nullptr, 10.0, 20.0, 1.0}.validate()), Error);
    CostSum<PositionTracking, SlopeEffort> c;
    c.get<SlopeEffort>().weight = Eigen::Vector4d(1, 1, -1, 1);
    CHECK_THROWS_WITH(c.validate(), Catch::Contains("SlopeEffort"));
    StageData d;
    const CommandEffort three{Eigen::Vector3d(1, 1, 1), {}}; // 3 weights, 4 controls
    CHECK_THROWS_AS(three.stage(d.stage()), Error);
}

TEST_CASE("cost terms: a sample's own bank and pitch trigonometry is what the terms read", "[control][cost]")
{
    // A banked turn: the reference turn's body rates q = w sin(phi), r = w cos(phi) with
    // w = chi_dot cos(theta), and the re-centred pitch offset alpha cos(phi).
    StageData d;
    d.ref.course_rate = 0.2;
    d.f.phi = 0.5, d.f.theta = 0.1, d.f.alpha = 0.08;
    const double w = 0.2 * std::cos(0.1);
    d.f.rates_body = Vec3(0.0, w * std::sin(0.5), w * std::cos(0.5));
    const RateLimits turn{Vec3(0.0, 0.0, 0.0), 10.0, true};
    CHECK(bank_sin_cos(d.f) == std::pair(std::sin(0.5), std::cos(0.5))); // not filled: libm's
    CHECK(pitch_cos(d.f) == std::cos(0.1));
    CHECK(turn.stage(d.stage()) == Approx(0.0).margin(1e-24));
    // The NMPC's batch sampler fills them from the lanes; here deliberately other values, which
    // the terms must read instead of taking sin and cos of phi and theta.
    StageData filled = d;
    filled.f.sin_phi = 0.0, filled.f.cos_phi = 1.0, filled.f.cos_theta = 0.5; // a wings-level turn at half the rate
    CHECK(bank_sin_cos(filled.f) == std::pair(0.0, 1.0));
    CHECK(pitch_cos(filled.f) == 0.5);
    const Vec3 e = d.f.rates_body - Vec3(0.0, 0.0, 0.2 * 0.5);
    CHECK(turn.stage(filled.stage()) == Approx(10.0 * (e.y() * e.y() + e.z() * e.z())));
    AttitudeTracking pitch{0.0, 100.0, 0.0, 9.81, true};
    pitch.begin_solve(SolveStart{0.0, d.f, d.u});
    d.ref.climb = 0.0;
    filled.ref.climb = 0.0;
    const double off = d.f.theta - 0.08 * std::cos(0.5), off_filled = d.f.theta - 0.08 * 1.0;
    CHECK(pitch.stage(d.stage()) == Approx(100.0 * off * off));
    CHECK(pitch.stage(filled.stage()) == Approx(100.0 * off_filled * off_filled));
}

TEST_CASE("cost terms: begin_solve re-centres the pitch offset and the effort nominal", "[control][cost]")
{
    StageData d;
    d.f.alpha = 0.11;
    d.f.theta = 0.02 + 0.11; // steady flight on a 0.02 rad climb at alpha 0.11
    d.ref.climb = 0.02;
    AttitudeTracking fixed{0.0, 100.0, 0.13, 9.81, false}; // offset from a trim elsewhere (a turn)
    AttitudeTracking measured = fixed;
    measured.offset_from_measured_alpha = true;
    const std::array<double, 4> applied = d.u;
    const SolveStart start{0.0, d.f, applied};
    fixed.begin_solve(start);
    measured.begin_solve(start);
    CHECK(fixed.stage(d.stage()) == Approx(100.0 * 0.02 * 0.02));
    CHECK(measured.stage(d.stage()) == Approx(0.0).margin(1e-15));

    CommandEffort effort{Eigen::Vector4d(0.5, 0.5, 0.5, 0.05), Eigen::Vector4d(-0.3, 0.0, 0.0, 0.4), true};
    effort.begin_solve(start);
    CHECK(effort.stage(d.stage()) == Approx(0.0).margin(1e-15)); // holding the applied command is free
    StageData moved = d;
    moved.u[3] += 0.2;
    CHECK(effort.stage(moved.stage()) == Approx(0.05 * 0.2 * 0.2));
    const std::array<double, 2> short_cmd{0.0, 0.0};
    CHECK_THROWS_AS(effort.begin_solve(SolveStart{0.0, d.f, short_cmd}), Error);

    // A CostSum forwards begin_solve to the terms that have one.
    CostSum<PositionTracking, AttitudeTracking> sum;
    sum.get<PositionTracking>().weight = Vec3::Zero();
    sum.get<AttitudeTracking>() = {0.0, 100.0, 0.0, 9.81, true};
    sum.begin_solve(start);
    CHECK(sum.get<AttitudeTracking>().pitch_offset_rad == 0.11);
}

TEST_CASE("cost terms: AttitudeTracking's bank references from begin_solve are the ones it would compute",
          "[control][cost]")
{
    // The window's coordinated banks atan(V chi_dot / g), cached at begin_solve, score every
    // stage exactly as the uncached term does: at the cached point, at a point the cache does
    // not hold (another turn rate at the same step, a step past the window) and after gravity
    // changed. Exact equalities: a cached bank that is not the computed one fails.
    StageData d;
    d.f.phi = 0.3;
    d.f.theta = 0.05;
    d.ref.airspeed = 20.0;
    std::vector<mms::control::ReferencePoint> window(41, d.ref);
    for (std::size_t k = 0; k < window.size(); ++k) window[k].course_rate = 0.004 * static_cast<double>(k) - 0.05;
    AttitudeTracking cached{300.0, 100.0, 0.1, 9.81, false}, plain = cached;
    const std::array<double, 4> applied = d.u;
    cached.begin_solve(SolveStart{0.0, d.f, applied, window});
    REQUIRE(cached.bank_refs.size() == window.size());
    const auto score = [&](const AttitudeTracking& t, int k, const mms::control::ReferencePoint& r) {
        return t.stage(Stage{k, 40, 0.025 * k, 0.025, d.f, d.state, d.u, d.slope, r});
    };
    for (int k = 1; k <= 40; ++k) {
        const auto& r = window[static_cast<std::size_t>(k)];
        CHECK(cached.bank_refs[static_cast<std::size_t>(k)].bank == std::atan(20.0 * r.course_rate / 9.81));
        CHECK(score(cached, k, r) == score(plain, k, r));
        CHECK(cached.reference_bank(Stage{k, 40, 0.0, 0.025, d.f, d.state, d.u, d.slope, r}) ==
              std::atan(20.0 * r.course_rate / 9.81));
        auto other = r;
        other.course_rate += 0.01;
        CHECK(score(cached, k, other) == score(plain, k, other));
    }
    CHECK(score(cached, 45, window[3]) == score(plain, 45, window[3]));
    cached.gravity = plain.gravity = 9.7;
    CHECK(score(cached, 7, window[7]) == score(plain, 7, window[7]));
    CHECK(score(cached, 7, window[7]) != score(AttitudeTracking{300.0, 100.0, 0.1, 9.81, false}, 7, window[7]));
}

TEST_CASE("cost terms: the pitch reference is the air-relative climb of the path's vertical speed", "[control][cost]")
{
    // Pitch minus alpha is the climb through the air mass. The path climbs 0.05 rad over the
    // ground; at 28 m/s ground speed and 20 m/s airspeed (an 8 m/s tailwind) its vertical speed
    // is flown 0.07 rad up through the air, at 12 m/s (a headwind) 0.03 rad. A term that took
    // the ground climb for the air one would score the flyable pitch and miss the other.
    StageData d;
    d.ref.climb = 0.05;
    d.ref.airspeed = 20.0;
    d.f.phi = 0.0;
    const AttitudeTracking pitch{0.0, 100.0, 0.1, 9.81, false};
    const auto cost_at = [&](double ground_speed, double air_climb) {
        d.ref.ground_speed = ground_speed;
        d.f.theta = 0.1 + air_climb;
        return pitch.stage(d.stage());
    };
    for (const double vg : {28.0, 12.0, 20.0}) {
        const double air_climb = 0.05 * vg / 20.0;
        CHECK(cost_at(vg, air_climb) == Approx(0.0).margin(1e-15));
        if (vg != 20.0) CHECK(cost_at(vg, 0.05) == Approx(100.0 * (air_climb - 0.05) * (air_climb - 0.05)));
    }
    // Within 0.2 % of the exact asin(V_g sin(gamma) / V_a) at 6 deg in the 40 % tailwind.
    const double gamma = 6.0 * pi / 180.0, exact = std::asin(28.0 * std::sin(gamma) / 20.0);
    CHECK(gamma * 28.0 / 20.0 == Approx(exact).epsilon(2e-3));
    // Still air (no ground speed given: the airspeed) is the ground climb itself.
    d.ref.ground_speed = 0.0;
    d.f.theta = 0.15;
    CHECK(pitch.stage(d.stage()) == Approx(0.0).margin(1e-15));
}

TEST_CASE("cost terms: course and climb references converge on the reference point", "[control][cost]")
{
    StageData d;
    d.ref.course = 0.0; // north
    d.ref.climb = 0.0;
    d.ref.airspeed = 20.0;
    d.ref.position_ned = Vec3(0.0, 0.0, -1000.0);
    d.f.position_ned = Vec3(0.0, 5.0, -995.0); // 5 m right of the course and 5 m below
    const double a = std::atan(5.0 / (20.0 * 5.0));
    CourseClimbTracking plain{2.0, 3.0, 0.0}, converging{2.0, 3.0, 5.0};
    d.f.velocity_ned = Vec3(20.0, 0.0, 0.0); // parallel to the path
    CHECK(plain.stage(d.stage()) == Approx(0.0).margin(1e-15));
    CHECK(converging.stage(d.stage()) == Approx(2.0 * a * a + 3.0 * a * a));
    // Heading back left and climbing, each at atan(offset / (V tau)), is what it asks for.
    d.f.velocity_ned = 20.0 * Vec3(std::cos(a) * std::cos(-a), std::cos(a) * std::sin(-a), -std::sin(a));
    CHECK(converging.stage(d.stage()) == Approx(0.0).margin(1e-12));
    // The pitch term follows the same converging climb.
    d.f.theta = a + 0.1;
    d.f.phi = 0.0;
    CHECK(AttitudeTracking{0.0, 100.0, 0.1, 9.81, false, 5.0}.stage(d.stage()) == Approx(0.0).margin(1e-12));
    CHECK_THROWS_AS((CourseClimbTracking{1.0, 1.0, -1.0}.validate()), Error);
}

TEST_CASE("cost terms: the airspeed reference converges on the reference point along the track", "[control][cost]")
{
    StageData d;
    d.ref.course = pi / 2; // east
    d.ref.airspeed = 20.0;
    d.ref.position_ned = Vec3(0.0, 0.0, -1000.0);
    d.f.position_ned = Vec3(4.0, -3.0, -1000.0); // 3 m behind along the course, 4 m to its left
    d.f.airspeed = 20.0;
    AirspeedHold plain{2.0, 0.0}, converging{2.0, 3.0};
    CHECK(plain.stage(d.stage()) == Approx(0.0).margin(1e-15));
    // Closing 3 m in 3 s asks for 1 m/s more; the cross-track part asks for nothing.
    CHECK(converging.stage(d.stage()) == Approx(2.0 * 1.0));
    d.f.airspeed = 21.0;
    CHECK(converging.stage(d.stage()) == Approx(0.0).margin(1e-12));
    // Ahead of the point: slower. A large lag (an avoidance detour) asks for at most 2 m/s.
    d.f.position_ned = Vec3(0.0, 6.0, -1000.0);
    d.f.airspeed = 18.0;
    CHECK(converging.stage(d.stage()) == Approx(0.0).margin(1e-12));
    d.f.position_ned = Vec3(0.0, -300.0, -1000.0);
    d.f.airspeed = 22.0;
    CHECK(converging.stage(d.stage()) == Approx(0.0).margin(1e-12));
    CHECK_THROWS_AS((AirspeedHold{1.0, -1.0}.validate()), Error);
}

TEST_CASE("cost terms: the energy weight weighs height plus V^2/2g against the reference's, not each alone",
          "[control][cost]")
{
    StageData d;
    d.ref.course = 0.0;
    d.ref.airspeed = 20.0;
    d.ref.position_ned = Vec3(0.0, 0.0, -1000.0);
    d.f.position_ned = d.ref.position_ned;
    d.f.airspeed = 20.0;
    const double g = AirspeedHold::gravity;
    const AirspeedHold energy{0.0, 0.0, 3.0};
    CHECK(energy.stage(d.stage()) == Approx(0.0).margin(1e-15));
    // 10 m low at the reference speed: 10 m of energy missing.
    d.f.position_ned.z() += 10.0;
    CHECK(energy.stage(d.stage()) == Approx(3.0 * 100.0));
    // The same 10 m low but as fast as that height is worth: the energy is the reference's (the
    // position and airspeed terms share it out; this one only asks for thrust when it is short).
    d.f.airspeed = std::sqrt(20.0 * 20.0 + 2.0 * g * 10.0);
    CHECK(energy.stage(d.stage()) == Approx(0.0).margin(1e-9));
    // Low and slow add up: 10 m and (400 - 324) / 2g m.
    d.f.airspeed = 18.0;
    const double e = 10.0 + (400.0 - 324.0) / (2.0 * g);
    CHECK(energy.stage(d.stage()) == Approx(3.0 * e * e));
    // Beside the airspeed weight: the two add.
    CHECK(AirspeedHold{2.0, 0.0, 3.0}.stage(d.stage()) == Approx(2.0 * 4.0 + 3.0 * e * e));
    CHECK_THROWS_AS((AirspeedHold{1.0, 0.0, -1.0}.validate()), Error);
}

TEST_CASE("cost terms: the airspeed bend stops at its floor, never above the reference's own speed", "[control][cost]")
{
    StageData d;
    d.ref.course = pi / 2; // east
    d.ref.airspeed = 20.0;
    d.ref.position_ned = Vec3(0.0, 0.0, -1000.0);
    d.f.position_ned = Vec3(0.0, 6.0, -1000.0); // 6 m ahead: the 3 s bend asks for 18 m/s
    d.f.airspeed = 18.0;
    const AirspeedHold free{2.0, 3.0}, floored{2.0, 3.0, 0.0, 19.5};
    CHECK(free.stage(d.stage()) == Approx(0.0).margin(1e-12));
    // Floored at 19.5 m/s: 1.5 m/s short of it.
    CHECK(floored.stage(d.stage()) == Approx(2.0 * 1.5 * 1.5));
    d.f.airspeed = 19.5;
    CHECK(floored.stage(d.stage()) == Approx(0.0).margin(1e-12));
    // Behind the point the bend still asks for more (3 m in 3 s: 1 m/s).
    d.f.position_ned = Vec3(0.0, -3.0, -1000.0);
    d.f.airspeed = 21.0;
    CHECK(floored.stage(d.stage()) == Approx(0.0).margin(1e-12));
    // A path slower than the floor keeps its own speed: the floor never raises the reference.
    d.ref.airspeed = 18.0;
    d.f.position_ned = d.ref.position_ned;
    d.f.airspeed = 18.0;
    CHECK(floored.stage(d.stage()) == Approx(0.0).margin(1e-12));
    CHECK_THROWS_AS((AirspeedHold{1.0, 0.0, 0.0, -1.0}.validate()), Error);
    CHECK_THROWS_AS((AirspeedHold{1.0, 0.0, 0.0, std::nan("")}.validate()), Error);
}
