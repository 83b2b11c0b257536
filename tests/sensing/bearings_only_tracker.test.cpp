// The bearings-only tracker (sensing/bearings_only_tracker.hpp) fed by the noisy camera
// (sensing/camera_measurement.hpp): it must find the range of a constant-velocity intruder when the
// own ship manoeuvres, keep the range uncertain when it does not (the range is unobservable then),
// be deterministic for a seed, and refuse bad input with mms::Error.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "mms/core/angles.hpp"
#include "mms/sensing/bearings_only_tracker.hpp"
#include "mms/sensing/camera_measurement.hpp"
#include "mms/sensing/cooperative_source.hpp"

using mms::Vec3;
using namespace mms::sensing;

namespace {

struct TrackRun {
    std::vector<TrackEstimate> history; ///< one per second
    std::vector<double> true_range;
    int detections = 0, frames = 0;
};

/// The default camera's noise (3 mrad bearing, 1 mrad angular radius) with every frame detected.
CameraSettings every_frame_camera()
{
    CameraSettings c;
    c.p_max = 1.0;
    c.frame_drop_probability = 0.0;
    c.range_50_m = 1e6;
    return c;
}

/// The intruder of a run: start (NED), velocity, radius, and whether the tracker fuses its angular
/// size (the looming cue). By default a point crossing: 1500 m ahead and 600 m to the right,
/// flying west at 20 m/s (it would pass ~400 m ahead).
struct TrackedIntruder {
    Vec3 start_ned{1500.0, 600.0, -1000.0};
    Vec3 velocity_ned{0.0, -20.0, 0.0};
    double radius_m = 0.0;
    bool looming = false;
};

/// A collision course: from the right flying west at 20 m/s, it would hit the own ship (north at
/// 25 m/s, never manoeuvring) at 60 s: a constant bearing, 1921 m away at the start.
TrackedIntruder collision_course(double radius_m, bool looming)
{
    return {Vec3(1500.0, 1200.0, -1000.0), Vec3(0.0, -20.0, 0.0), radius_m, looming};
}

/// Own ship at 25 m/s from the origin, 1000 m up, heading north; with `weave` it turns +-45 deg
/// (a 60 s period S-weave: the manoeuvre that gives range observability), else flies straight.
/// The camera at 10 Hz, 3 mrad, every frame detected unless `camera` says otherwise.
TrackRun run_track(bool weave, std::uint64_t seed, double seconds = 90.0, CameraSettings camera = every_frame_camera(),
                   const TrackedIntruder& in = {})
{
    TrackRun out;
    BearingsOnlyTracker tracker;
    Vec3 own(0.0, 0.0, -1000.0);
    const double dt = 1.0 / camera.frame_rate_hz;
    for (int k = 0; k <= static_cast<int>(seconds * camera.frame_rate_hz); ++k) {
        const double t = k * dt;
        const double psi = weave ? mms::deg_to_rad(45.0) * std::sin(2.0 * mms::pi * t / 60.0) : 0.0;
        if (k > 0) own += 25.0 * dt * Vec3(std::cos(psi), std::sin(psi), 0.0);
        OwnShip o;
        o.position_ned = own;
        o.psi = psi;
        o.velocity_body = Vec3(25.0, 0.0, 0.0);
        Detection d;
        d.obstacle_id = 7;
        d.visibility = Visibility::detected;
        d.true_relative_ned = in.start_ned + t * in.velocity_ned - own;
        d.true_range_m = d.true_relative_ned.norm();
        d.true_separation_m = d.true_range_m - in.radius_m;
        const BearingMeasurement m = measure_bearing(d, o, k, camera, seed);
        ++out.frames;
        if (m.detected) {
            ++out.detections;
            if (!tracker.initialised()) {
                tracker.initialise(t, m.unit_ned, own);
            } else {
                tracker.predict(t, own);
                tracker.update(m.unit_ned);
            }
            if (in.looming) tracker.update_size(m.angular_radius_rad, in.radius_m);
        } else if (tracker.initialised()) {
            tracker.predict(t, own);
        }
        if (k % static_cast<int>(camera.frame_rate_hz) == 0 && tracker.initialised()) {
            out.history.push_back(tracker.estimate());
            out.true_range.push_back(d.true_range_m);
        }
    }
    return out;
}

} // namespace

TEST_CASE("tracker with the looming cue: the range of a collision course is found and bounded without a manoeuvre",
          "[sensing][tracker][looming]")
{
    // On a constant bearing the bearings alone leave the range at the prior's (1-sigma above 25 %
    // of it throughout); the angular size of a 5 m intruder with 1 mrad of noise per frame gives it.
    // Stated bound, for each of 5 seeds, from 10 s on (range <= 1600 m): the range within 15 % of
    // the truth and within 3 of its own sigmas, the sigma under 10 % of the range (half the mode
    // logic's observable bound), the velocity within 5 m/s from 40 s on. Measured over the seeds:
    // at most 9.2 %, 2.2 sigmas, a sigma of 7.2 %; velocity 1.9 m/s (6.9 m/s at 30 s).
    for (std::uint64_t seed = 1; seed <= 5; ++seed) {
        const TrackRun with = run_track(false, seed, 55.0, every_frame_camera(), collision_course(5.0, true));
        const TrackRun without = run_track(false, seed, 55.0, every_frame_camera(), collision_course(5.0, false));
        REQUIRE(with.history.size() == 56);
        for (std::size_t s = 10; s < with.history.size(); ++s) {
            const TrackEstimate& e = with.history[s];
            const double err = e.range_m - with.true_range[s];
            INFO("seed " << seed << ", t " << s << " s: range " << e.range_m << " m, true " << with.true_range[s]
                         << " m, sigma " << e.range_sigma_m << " m, velocity " << e.velocity_ned.transpose()
                         << "; bearings only: " << without.history[s].range_m << " m, sigma "
                         << without.history[s].range_sigma_m << " m");
            CHECK(std::abs(err) < 0.15 * with.true_range[s]);
            CHECK(std::abs(err) < 3.0 * e.range_sigma_m + 1.0);
            CHECK(e.range_sigma_m < 0.1 * e.range_m);
            if (s >= 40) CHECK((e.velocity_ned - Vec3(0.0, -20.0, 0.0)).norm() < 5.0);
            CHECK(without.history[s].range_sigma_m > 0.25 * without.true_range[s]);
        }
    }
}

namespace {

/// The nearest range among a fresh bank's hypotheses of weight >= `credible` after its first
/// `frames` camera frames (10 Hz, every frame detected) of a 5 m intruder on the collision course
/// above, first seen 1921 m away, fusing bearing and angular size with `s`.
double nearest_credible_range(std::uint64_t seed, int frames, double credible, TrackerSettings s = {})
{
    const TrackedIntruder in = collision_course(5.0, true);
    const CameraSettings camera = every_frame_camera();
    BearingsOnlyTracker tracker(s);
    double nearest = std::numeric_limits<double>::infinity();
    for (int k = 0; k < frames; ++k) {
        const double t = k / camera.frame_rate_hz;
        const Vec3 own(25.0 * t, 0.0, -1000.0);
        OwnShip o;
        o.position_ned = own;
        o.velocity_body = Vec3(25.0, 0.0, 0.0);
        Detection d;
        d.visibility = Visibility::detected;
        d.true_relative_ned = in.start_ned + t * in.velocity_ned - own;
        d.true_range_m = d.true_relative_ned.norm();
        d.true_separation_m = d.true_range_m - in.radius_m;
        const BearingMeasurement m = measure_bearing(d, o, k, camera, seed);
        REQUIRE(m.detected);
        if (k == 0) {
            tracker.initialise(t, m.unit_ned, own);
        } else {
            tracker.predict(t, own);
            tracker.update(m.unit_ned);
        }
        tracker.update_size(m.angular_radius_rad, in.radius_m);
        nearest = std::numeric_limits<double>::infinity();
        for (const TrackHypothesis& h : tracker.hypotheses_at(t, own))
            if (h.weight >= credible) nearest = std::min(nearest, h.relative_ned.norm());
    }
    return nearest;
}

} // namespace

TEST_CASE("tracker with the looming cue: a fresh bank's first frames rule out the ranges the size contradicts",
          "[sensing][tracker][looming]")
{
    // At 1921 m a 5 m sphere measures 2.6 +- 1 mrad; the bank's hypotheses at 138, 243 and 430 m
    // predict 36, 21 and 12 mrad. Those (and any the size contradicts) must not stay credible
    // (weight 0.05, SenseAndAvoidSettings::credible_weight): from the first frame to the tenth no
    // credible hypothesis nearer than 40 % of the true range (3 sigmas of a single frame's size
    // put it beyond ~900 m), for each of 20 seeds.
    for (std::uint64_t seed = 1; seed <= 20; ++seed)
        for (int frames = 1; frames <= 10; ++frames) {
            INFO("seed " << seed << ", " << frames << " frames");
            CHECK(nearest_credible_range(seed, frames, 0.05) > 0.4 * 1921.0);
        }
    // At the bearings' power (0.1) the size's likelihood leaves them credible: the first frame kept
    // a hypothesis within 40 % of the true range for most seeds (each EKF update moves it outwards
    // rather than down-weighting it).
    TrackerSettings tempered;
    tempered.size_weight_exponent = 0.1;
    int near_kept = 0;
    for (std::uint64_t seed = 1; seed <= 20; ++seed)
        if (nearest_credible_range(seed, 1, 0.05, tempered) < 0.4 * 1921.0) ++near_kept;
    CHECK(near_kept >= 15);
}

TEST_CASE("camera: the angular size is the disc's with the stated noise, within [0, pi/2]",
          "[sensing][camera][looming]")
{
    CHECK(angular_radius(5.0, 1000.0) == Approx(std::asin(0.005)));
    CHECK(angular_radius(60.0, 60.0) == Approx(0.5 * mms::pi));
    CHECK(angular_radius(0.0, 10.0) == 0.0);
    const CameraSettings c = every_frame_camera();
    OwnShip o;
    o.velocity_body = Vec3(25.0, 0.0, 0.0);
    Detection d;
    d.visibility = Visibility::detected;
    d.true_relative_ned = Vec3(500.0, 0.0, 0.0);
    d.true_range_m = 500.0;
    d.true_separation_m = 490.0; // a 10 m sphere: 20 mrad
    double sum = 0.0, sq = 0.0;
    const int n = 4000;
    for (int k = 0; k < n; ++k) {
        const BearingMeasurement m = measure_bearing(d, o, k, c, 5);
        REQUIRE(m.detected);
        CHECK(m.angular_radius_rad >= 0.0);
        const double e = m.angular_radius_rad - std::asin(10.0 / 500.0);
        sum += e;
        sq += e * e;
    }
    CHECK(std::abs(sum / n) < 1e-4);
    CHECK(std::sqrt(sq / n) == Approx(c.size_sigma_rad).epsilon(0.05));
    // Far off the disc shrinks under the noise: the measurement is cut at 0, never negative.
    d.true_relative_ned = Vec3(20000.0, 0.0, 0.0);
    d.true_range_m = 20000.0;
    d.true_separation_m = 19999.0;
    for (int k = 0; k < 200; ++k) CHECK(measure_bearing(d, o, k, c, 5).angular_radius_rad >= 0.0);
    // From inside the sphere (the step a collision ends the flight) it is cut at pi/2: a tracker
    // fed with it refuses nothing (measured: pi/2 + noise was an mms::Error in a collision).
    d.true_relative_ned = Vec3(5.0, 0.0, 0.0);
    d.true_range_m = 5.0;
    d.true_separation_m = -5.0;
    BearingsOnlyTracker t;
    t.initialise(0.0, Vec3::UnitX(), Vec3::Zero());
    for (int k = 0; k < 200; ++k) {
        const BearingMeasurement m = measure_bearing(d, o, k, c, 5);
        CHECK(m.angular_radius_rad <= 0.5 * mms::pi);
        CHECK_NOTHROW(t.update_size(m.angular_radius_rad, 10.0));
    }
}

TEST_CASE("tracker: converges on a constant-velocity intruder when the own ship manoeuvres", "[sensing][tracker]")
{
    // Stated bound: after 60 s of the weave, the range within 10 % of the truth and the velocity
    // within 5 m/s, for each of 5 seeds; the covariance says the range is known (1-sigma < 15 %).
    for (std::uint64_t seed = 1; seed <= 5; ++seed) {
        const TrackRun r = run_track(true, seed);
        REQUIRE(r.history.size() == 91);
        for (std::size_t s = 60; s < r.history.size(); ++s) {
            INFO("seed " << seed << ", t " << s << " s: range " << r.history[s].range_m << " m, true "
                         << r.true_range[s] << " m, sigma " << r.history[s].range_sigma_m << " m");
            CHECK(std::abs(r.history[s].range_m - r.true_range[s]) < 0.10 * r.true_range[s]);
            CHECK(r.history[s].range_sigma_m < 0.15 * r.true_range[s]);
            CHECK((r.history[s].velocity_ned - Vec3(0.0, -20.0, 0.0)).norm() < 5.0);
        }
    }
}

TEST_CASE("tracker: without a manoeuvre the range stays uncertain", "[sensing][tracker]")
{
    // Own ship and intruder at constant velocity: bearings fit a family of ranges. The 1-sigma
    // range stays above 25 % of the range after 60 s, several times the manoeuvring case's.
    for (std::uint64_t seed = 1; seed <= 3; ++seed) {
        const TrackRun straight = run_track(false, seed, 60.0), weave = run_track(true, seed, 60.0);
        const TrackEstimate& s = straight.history.back();
        const TrackEstimate& w = weave.history.back();
        INFO("seed " << seed << ": straight sigma " << s.range_sigma_m << " m of " << straight.true_range.back()
                     << " m; weave sigma " << w.range_sigma_m << " m of " << weave.true_range.back() << " m");
        CHECK(s.range_sigma_m > 0.25 * straight.true_range.back());
        CHECK(s.range_sigma_m > 3.0 * w.range_sigma_m);
        // And it never shrank below that bound on the way: no false confidence.
        for (std::size_t k = 0; k < straight.history.size(); ++k)
            CHECK(straight.history[k].range_sigma_m > 0.25 * straight.true_range[k]);
    }
}

TEST_CASE("tracker and camera: deterministic for a seed, different across seeds", "[sensing][tracker]")
{
    CameraSettings c; // the default model: detection falls with range, frames drop
    const TrackRun a = run_track(true, 11, 60.0, c), b = run_track(true, 11, 60.0, c), x = run_track(true, 12, 60.0, c);
    REQUIRE(a.history.size() == b.history.size());
    for (std::size_t k = 0; k < a.history.size(); ++k) {
        CHECK(a.history[k].relative_ned == b.history[k].relative_ned);
        CHECK(a.history[k].covariance == b.history[k].covariance);
    }
    CHECK(a.detections == b.detections);
    CHECK(a.history.back().relative_ned != x.history.back().relative_ned);
    // The default camera misses frames: at ~1.6 km about half of them (p_d 0.5 at range_50_m).
    CHECK(a.detections < a.frames);
}

TEST_CASE("camera: detection probability falls with range as stated, bearing noise as stated", "[sensing][camera]")
{
    CameraSettings c;
    CHECK(c.detection_probability(0.0) == Approx(0.99).epsilon(1e-4));
    CHECK(c.detection_probability(c.range_50_m) == Approx(0.495));
    CHECK(c.detection_probability(2000.0) < 0.07);
    CHECK(c.detection_probability(1000.0) > c.detection_probability(1500.0));
    // Empirical: the detected fraction at 1600 m and the angular error's RMS over 4000 frames.
    c.frame_drop_probability = 0.0;
    OwnShip o;
    o.velocity_body = Vec3(25.0, 0.0, 0.0);
    Detection d;
    d.visibility = Visibility::detected;
    d.true_relative_ned = Vec3(1600.0, 0.0, 0.0);
    d.true_range_m = d.true_separation_m = 1600.0;
    int hits = 0;
    double sq = 0.0;
    for (int k = 0; k < 4000; ++k) {
        const BearingMeasurement m = measure_bearing(d, o, k, c, 3);
        if (!m.detected) continue;
        ++hits;
        sq += std::pow(std::acos(std::clamp(m.unit_ned.x(), -1.0, 1.0)), 2);
        CHECK(m.unit_ned.norm() == Approx(1.0));
    }
    CHECK(hits / 4000.0 == Approx(0.495).margin(0.03));
    // Two axes of sigma each: the angle's RMS is sqrt(2) sigma.
    CHECK(std::sqrt(sq / hits) == Approx(std::sqrt(2.0) * c.bearing_sigma_rad).epsilon(0.05));
}

TEST_CASE("cooperative source: reports with the stated noise, at the rate, within range", "[sensing][cooperative]")
{
    Obstacle ob;
    ob.id = 3;
    ob.position_m = Vec3(2000.0, 0.0, 1000.0);
    ob.velocity_mps = Vec3(-30.0, 0.0, 0.0);
    ob.cooperative = true;
    const CooperativeSettings c;
    double sq_h = 0.0, sq_v = 0.0;
    const int n = 300; // 300 s: the obstacle stays within the 10 km reception range
    for (int k = 0; k < n; ++k) {
        const auto r = cooperative_report(ob, k, Vec3(0.0, 0.0, -1000.0), c, 9);
        REQUIRE(r.has_value());
        CHECK(r->t_s == Approx(k / c.update_hz));
        const Vec3 err = r->position_ned - mms::ned_from_local(ob.position_at(r->t_s));
        sq_h += 0.5 * (err.x() * err.x() + err.y() * err.y());
        sq_v += err.z() * err.z();
    }
    CHECK(std::sqrt(sq_h / n) == Approx(c.position_sigma_h_m).epsilon(0.1));
    CHECK(std::sqrt(sq_v / n) == Approx(c.position_sigma_v_m).epsilon(0.12));
    CHECK_FALSE(cooperative_report(ob, 0, Vec3(0.0, 20000.0, -1000.0), c, 9).has_value()); // out of range
}

TEST_CASE("tracker, camera and cooperative source: bad input is an mms::Error naming it", "[sensing][tracker]")
{
    using Catch::Contains;
    const double nan = std::numeric_limits<double>::quiet_NaN();
    BearingsOnlyTracker t;
    CHECK_THROWS_WITH(t.update(Vec3::UnitX()), Contains("no track yet"));
    CHECK_THROWS_WITH(t.initialise(0.0, Vec3(nan, 0.0, 0.0), Vec3::Zero()), Contains("line of sight must be finite"));
    CHECK_THROWS_WITH(t.initialise(0.0, Vec3(2.0, 0.0, 0.0), Vec3::Zero()), Contains("unit vector"));
    t.initialise(1.0, Vec3::UnitX(), Vec3::Zero());
    CHECK_THROWS_WITH(t.predict(0.5, Vec3::Zero()), Contains("backwards"));
    CHECK_THROWS_WITH(t.predict(2.0, Vec3(0.0, nan, 0.0)), Contains("own-ship position"));
    TrackerSettings ts;
    ts.bearing_sigma_rad = -1e-3;
    CHECK_THROWS_WITH(BearingsOnlyTracker(ts), Contains("bearing_sigma_rad"));
    ts = TrackerSettings{};
    ts.size_sigma_rad = -1e-3;
    CHECK_THROWS_WITH(BearingsOnlyTracker(ts), Contains("size_sigma_rad"));
    ts = TrackerSettings{};
    ts.size_weight_exponent = 0.0;
    CHECK_THROWS_WITH(BearingsOnlyTracker(ts), Contains("size_weight_exponent must be in (0, 1], got 0"));
    // The looming cue: a negative or NaN size, a negative or NaN physical radius.
    CHECK_THROWS_WITH(t.update_size(-0.01, 5.0), Contains("angular radius must be in [0, pi/2] rad, got -0.01"));
    CHECK_THROWS_WITH(t.update_size(nan, 5.0), Contains("angular radius"));
    CHECK_THROWS_WITH(t.update_size(0.01, -5.0), Contains("obstacle radius"));
    CHECK_THROWS_WITH(t.update_size(0.01, nan), Contains("obstacle radius"));
    CHECK_THROWS_WITH(angular_radius(-1.0, 100.0), Contains("radius must be finite and >= 0 m, got -1"));
    CHECK_THROWS_WITH(angular_radius(1.0, nan), Contains("range must be finite"));

    CameraSettings c;
    c.bearing_sigma_rad = -0.001;
    CHECK_THROWS_WITH(c.validate(), Contains("bearing_sigma_rad must be in [0, 0.5] rad, got -0.001"));
    c = CameraSettings{};
    c.p_max = 1.5;
    CHECK_THROWS_WITH(c.validate(), Contains("p_max must be a probability in [0, 1], got 1.5"));
    c.p_max = nan;
    CHECK_THROWS_WITH(c.validate(), Contains("p_max"));
    c = CameraSettings{};
    c.frame_drop_probability = -0.1;
    CHECK_THROWS_WITH(c.validate(), Contains("frame_drop_probability"));
    c = CameraSettings{};
    c.size_sigma_rad = -0.002;
    CHECK_THROWS_WITH(c.validate(), Contains("size_sigma_rad must be in [0, 0.5] rad, got -0.002"));
    c.size_sigma_rad = nan;
    CHECK_THROWS_WITH(c.validate(), Contains("size_sigma_rad"));
    // The intruder at the camera centre: no bearing.
    Detection d;
    d.visibility = Visibility::detected;
    CHECK_THROWS_WITH(measure_bearing(d, OwnShip{}, 0, CameraSettings{}, 1), Contains("camera centre"));
    d.true_relative_ned = Vec3(nan, 0.0, 0.0);
    CHECK_THROWS_WITH(measure_bearing(d, OwnShip{}, 0, CameraSettings{}, 1), Contains("must be finite"));

    Obstacle ob;
    ob.velocity_mps = Vec3(nan, 0.0, 0.0);
    CHECK_THROWS_WITH(cooperative_report(ob, 0, Vec3::Zero(), CooperativeSettings{}, 1), Contains("obstacle velocity"));
    CooperativeSettings cs;
    cs.position_sigma_h_m = -1.0;
    CHECK_THROWS_WITH(cs.validate(), Contains("position_sigma_h_m must be finite and >= 0, got -1"));
}
