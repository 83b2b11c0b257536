// Re-planning in flight (mission/replanning.hpp): a no-fly volume announced on
// the path makes the mission plan again from the aircraft's state, the new path passes the
// first plan's verifier and clears the volume, the closed loop flies it to the goal inside its
// corridor; without re-planning the same flight enters the volume (judged "no-fly violation");
// a volume that leaves no way to the goal gives a logged failure within the search bound; an
// intruder that lingers on the path ahead past the detour limit triggers an attempt. On the same
// leg, sense & avoid's vertical escape against an intruder overtaking from behind, the turn
// the safety cone asks flown, not cut short by the course term, and a static obstacle passed in a
// 12 m/s crosswind: the cone's bearing is from the ground course, the level camera's from the
// heading, ~37 deg apart there (held off the nose at the cone's bearing, the track pointed at the
// obstacle: the default mission in 12 m/s from north passed at 121 m of the 150 m promised); and
// the vertical escape from a descending intruder judged over the encounter the passing flies; and
// beside a ridge, the terrain ahead of the avoidance looked at at every solve (the other side
// taken before the ridge, in calm air and in a 5 m/s wind towards it with light turbulence).
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "mms/mission/mission_setup.hpp"
#include "mms/terrain.hpp"

using namespace mms;
using namespace mms::mission;

namespace {

/// Flat ground at 500 m, 6 km north x 3 km east (90 m grid, its own source); the leg runs north
/// along east 1500 m at 700 m for 4 km.
Scenario flat_leg()
{
    terrain::GridGeometry g{0.0, 0.0, 90.0, 90.0, 67, 34};
    Scenario sc;
    set_terrain(sc,
                terrain::planning_terrain_from_grid(
                    terrain::ElevationGrid(g, std::vector<float>(static_cast<std::size_t>(g.rows) * g.cols, 500.0f)),
                    "flat 500 m"));
    sc.start = Vec3(500.0, 1500.0, 700.0);
    sc.goal = Vec3(4500.0, 1500.0, 700.0);
    sc.start_heading = 0.0;
    return sc;
}

struct Planned {
    Scenario sc = flat_leg();
    PlanningSettings ps;
    PlanOutcome r;
    Planned() : r(plan(sc, ps)) {}
};

const Planned& planned()
{
    static const Planned p;
    return p;
}

/// The volume on the straight path half way, announced 20 s into the flight (~1 km before it).
NoFlyVolume volume_on_path() { return {{Vec3(2500.0, 1500.0, 700.0), 200.0}, 20.0}; }

FlightOutcome fly_leg(int max_replans, std::vector<NoFlyVolume> volumes, double duration_s = 0.0,
                      std::size_t max_expansions = 40000, FlightConditions c = {})
{
    const Planned& p = planned();
    FlightSettings fs;
    fs.replan.no_fly = std::move(volumes);
    fs.replan.max_replans = max_replans;
    fs.replan.max_attempts = std::max(1, 2 * max_replans);
    fs.replan.max_expansions = max_expansions;
    fs.replan_model = p.r.model;
    // Two threads: the path switch happens while the NMPC's pool rolls out against the reference,
    // which the TSan stage checks (results do not depend on the thread count).
    c.threads = 2;
    c.duration_s = duration_s;
    return fly(p.sc, p.r.path, c, fs, p.ps);
}

bool has_event(const FlightOutcome& f, const std::string& kind)
{
    for (const auto& e : f.log.events.events)
        if (e.kind == kind) return true;
    return false;
}

/// One thread (the flights compared bit for bit) for `duration_s`.
FlightConditions one_thread_for(double duration_s)
{
    FlightConditions c;
    c.threads = 1;
    c.duration_s = duration_s;
    return c;
}

/// Settings that leave an encounter to the local avoidance alone (no re-plan, no attempt).
FlightSettings local_avoidance_only()
{
    FlightSettings fs;
    fs.replan.max_replans = 0;
    fs.replan.max_attempts = 0;
    return fs;
}

} // namespace

TEST_CASE("replanning: a no-fly volume announced on the path is re-planned around and the goal reached",
          "[mission][replanning]")
{
    const Planned& p = planned();
    REQUIRE(p.r.status == planning::PlanStatus::found);
    // The first path runs through the volume (else nothing would need re-planning).
    const NoFlyVolume v = volume_on_path();
    double first_min = 1e9;
    for (const auto& w : p.r.path.dense()) first_min = std::min(first_min, (w.position - v.sphere.centre).norm());
    REQUIRE(first_min < v.sphere.radius_m);

    const FlightOutcome f = fly_leg(3, {v});
    REQUIRE(f.replan.enabled);
    REQUIRE(f.replan.replans == 1);
    const ReplanEvent& e = f.replan.events.front();
    CHECK(e.switched);
    CHECK(e.t_s == Approx(20.0).margin(0.5)); // at the announcement's solve
    CHECK(e.reason.find("no-fly volume 1") != std::string::npos);
    CHECK(e.feasible); // the first plan's verifier, on the source surface
    CHECK(e.violations.empty());
    CHECK(e.min_clearance_m >= p.ps.clearance_m - 1e-6);
    CHECK(e.no_fly_clearance_m > 0.0);
    CHECK(e.length_after_m > e.remaining_before_m); // around it, not through it
    CHECK(e.start.x() > p.sc.start.x() + 200.0);    // from where the aircraft was, not the start
    CHECK(has_event(f, "replan"));
    CHECK(has_event(f, "no-fly"));
    // The path in force is the new one: the flight ends at its end, in the goal region, and
    // never enters the volume; the corridor was judged against the new path and held.
    REQUIRE(f.replan.paths.size() == 1);
    CHECK(f.log.summary.stop == StopReason::path_end);
    CHECK(f.replan.no_fly.front().announced);
    CHECK(f.replan.no_fly.front().min_distance_m > 0.0);
    CHECK(f.log.summary.corridor.held());
    CHECK(judge(f, p.sc, p.ps).status == "ok");
}

TEST_CASE("replanning: in a 5 m/s crosswind with light turbulence the announced volume is re-planned around too",
          "[mission][replanning][wind]")
{
    FlightConditions c;
    c.wind_mps = 5.0;
    c.wind_from_deg = 90.0; // from the east, across the northbound leg
    c.turbulence = "light";
    const FlightOutcome f = fly_leg(3, {volume_on_path()}, 0.0, 40000, c);
    REQUIRE(f.replan.replans == 1);
    CHECK(f.replan.events.front().switched);
    CHECK(f.replan.events.front().feasible);
    REQUIRE(f.replan.paths.size() == 1);
    CHECK(f.log.summary.stop == StopReason::path_end);
    CHECK(f.replan.no_fly.front().min_distance_m > 0.0);
    CHECK(f.log.summary.corridor.held());
    CHECK(judge(f, planned().sc, planned().ps).status == "ok");
}

TEST_CASE("replanning: a detected obstacle too large for a local detour is re-planned around", "[mission][replanning]")
{
    const Planned& p = planned();
    Planned big = p; // the same plan, a 300 m obstacle on it half way (detected inside 2 km of its surface)
    big.sc.obstacles.push_back({1, Vec3(2500.0, 1500.0, 700.0), 300.0, Vec3::Zero()});
    FlightSettings fs;
    fs.replan_model = p.r.model;
    const FlightConditions c = one_thread_for(40.0);
    const FlightOutcome f = fly(big.sc, p.r.path, c, fs, p.ps);
    REQUIRE(f.replan.replans == 1);
    const ReplanEvent& e = f.replan.events.front();
    CHECK(e.reason.find("obstacle 1 blocks the path") != std::string::npos);
    CHECK(e.reason.find("a detour would pass 525.0 m") != std::string::npos); // 300 + 1.5 x 150 m
    CHECK(e.feasible);
    // The new path keeps the passing distance from its centre (sampled: a few metres of chord).
    double closest = 1e9;
    for (const auto& w : f.replan.paths.front().dense())
        closest = std::min(closest, (w.position - big.sc.obstacles.front().position_m).norm());
    CHECK(closest > 500.0);
    // The default obstacle's size (60 m) is left to the local detour.
    Planned small = p;
    small.sc.obstacles.push_back({1, Vec3(2500.0, 1500.0, 700.0), 60.0, Vec3::Zero()});
    CHECK(fly(small.sc, p.r.path, c, fs, p.ps).replan.attempts == 0);
}

TEST_CASE("replanning: without re-planning the same flight enters the announced volume", "[mission][replanning]")
{
    const Planned& p = planned();
    const FlightOutcome f = fly_leg(0, {volume_on_path()}, 120.0);
    CHECK_FALSE(f.replan.enabled);
    CHECK(f.replan.attempts == 0);
    CHECK(f.replan.no_fly.front().violated());
    CHECK(judge(f, p.sc, p.ps).status == "no-fly violation");
}

TEST_CASE("replanning: no way to the goal is a logged failure within the search bound, the flight goes on",
          "[mission][replanning]")
{
    const Planned& p = planned();
    // A volume across the whole map half way (east 0-3000 m, up to 2300 m): start and goal stay
    // outside it, no path between them does.
    const NoFlyVolume wall{{Vec3(2500.0, 1500.0, 700.0), 1600.0}, 10.0};
    const FlightOutcome f = fly_leg(1, {wall}, 30.0, 3000);
    REQUIRE(f.replan.attempts == 1); // max_attempts 2, min_interval_s 20: the second falls after 30 s
    CHECK(f.replan.replans == 0);
    const ReplanEvent& e = f.replan.events.front();
    CHECK_FALSE(e.switched);
    CHECK(e.outcome.rfind("no path: the search", 0) == 0);
    CHECK(e.expansions > 3000);      // it searched...
    CHECK(e.expansions <= 4 * 3000); // ...within the attempt's bound (probes, A* stages, last greedy)
    CHECK(f.log.summary.stop == StopReason::time_limit); // flown on, on the path in force
    // A volume over the goal is refused at once, naming it.
    const FlightOutcome g = fly_leg(1, {{{p.sc.goal, 600.0}, 10.0}}, 15.0, 3000);
    REQUIRE(g.replan.attempts == 1);
    CHECK(g.replan.events.front().outcome.find("goal") != std::string::npos);
    CHECK(g.replan.events.front().outcome.find("no-fly sphere") != std::string::npos);
}

TEST_CASE("replanning: bad settings and volumes are mms::Error", "[mission][replanning]")
{
    ReplanSettings s;
    s.no_fly = {{{Vec3(0.0, 0.0, 0.0), -5.0}, 0.0}};
    CHECK_THROWS_AS(s.validate(), Error);
    s.no_fly = {{{Vec3(std::nan(""), 0.0, 0.0), 5.0}, 0.0}};
    CHECK_THROWS_AS(s.validate(), Error);
    s.no_fly = {{{Vec3(0.0, 0.0, 0.0), 5.0}, -1.0}};
    CHECK_THROWS_AS(s.validate(), Error);
    s.no_fly.clear();
    s.max_replans = 4;
    s.max_attempts = 2;
    CHECK_THROWS_AS(s.validate(), Error);
    s.max_attempts = 8;
    s.detour_limit_s = std::nan("");
    CHECK_THROWS_AS(s.validate(), Error);
}

TEST_CASE("replanning: an intruder that lingers on the path ahead is re-planned once its detour runs past the "
          "limit",
          "[mission][replanning]")
{
    // An intruder 300 m ahead on the path, flying it at 15 m/s: closing at 5 m/s (the leg is
    // flown at 20 m/s), its CPA is predicted 60 s away when the avoidance starts; the cone's
    // heading (~16 deg off the path) slows the closing further, so it is still being avoided, on
    // the path ahead, after that.
    const Planned& p = planned();
    Planned pacing = p;
    pacing.sc.obstacles.push_back({1, p.sc.start + Vec3(300.0, 0.0, 0.0), 10.0, Vec3(15.0, 0.0, 0.0)});
    FlightSettings fs;
    fs.replan_model = p.r.model;
    fs.replan.detour_limit_s = 10.0;
    const FlightConditions c = one_thread_for(80.0);
    const FlightOutcome f = fly(pacing.sc, p.r.path, c, fs, p.ps);
    REQUIRE(f.replan.attempts >= 1);
    const ReplanEvent& e = f.replan.events.front();
    CHECK_THAT(e.reason, Catch::Contains("obstacle 1 blocks the path") && Catch::Contains("still avoided"));
    CHECK(e.reason.find("a detour would pass") == std::string::npos); // not the large-obstacle rule
    // At the first solve past the predicted CPA (60 s) plus the limit, not before.
    CHECK(e.t_s >= 60.0 + 10.0);
    CHECK(e.t_s <= 60.0 + 10.0 + 1.0);
    CHECK(has_event(f, "replan"));
    // (Its outcome is not judged here: this attempt fails, the aircraft being inside the first
    // sphere of the intruder's swept track, the passing distance about where it is now.)
    // With a limit beyond the flight the same detour stays local: the lingering rule made it.
    fs.replan.detour_limit_s = 1000.0;
    CHECK(fly(pacing.sc, p.r.path, c, fs, p.ps).replan.attempts == 0);
}

TEST_CASE("replanning: a static obstacle avoided past the limit in a headwind is not re-planned from inside the "
          "sphere a new path keeps out, only once outside it",
          "[mission][replanning][wind]")
{
    // The default obstacle's size (60 m) on the leg 1.2 km ahead, 12 m/s of headwind (8 m/s over
    // the ground): the avoidance outlasts its predicted CPA, and with a 10 s limit the lingering
    // rule fires while the aircraft flies round the cone's passing circle, at about the 285 m
    // (60 + 1.5 x 150 m) a new path keeps out. From inside it the planner refuses the start.
    const Planned& p = planned();
    Scenario sc = p.sc;
    sc.obstacles.push_back({1, p.sc.start + Vec3(1200.0, 0.0, 0.0), 60.0, Vec3::Zero()});
    FlightSettings fs;
    fs.replan_model = p.r.model;
    fs.replan.detour_limit_s = 10.0;
    FlightConditions c;
    c.wind_mps = 12.0;
    c.wind_from_deg = 0.0; // from the north, on the nose of the northbound leg
    c.threads = 1;
    c.duration_s = 200.0;
    const FlightOutcome f = fly(sc, p.r.path, c, fs, p.ps);
    const double keep = 60.0 + 1.5 * 150.0;
    int waits = 0;
    for (const auto& e : f.log.events.events)
        waits += e.kind == "replan" && e.detail.rfind("waiting: obstacle 1", 0) == 0;
    std::string attempts;
    for (const ReplanEvent& e : f.replan.events)
        attempts += mms::detail::concat(e.t_s, " s from ", (e.start - sc.obstacles.front().position_m).norm(),
                                        " m: ", e.outcome, "\n");
    INFO("waits logged " << waits << "; attempts:\n" << attempts);
    CHECK(waits >= 1); // the case this is about: the lingering rule fired inside the sphere
    for (const ReplanEvent& e : f.replan.events) {
        CHECK((e.start - sc.obstacles.front().position_m).norm() >= keep);
        CHECK(e.outcome.find("inside a no-fly sphere") == std::string::npos);
    }
    CHECK_FALSE(f.sa.collided);
    CHECK(f.sa.separation_kept());
    // Attempted from inside (as before), the re-plan fails on its start.
    fs.replan.wait_outside_static = false;
    const FlightOutcome g = fly(sc, p.r.path, c, fs, p.ps);
    REQUIRE(g.replan.attempts >= 1);
    CHECK((g.replan.events.front().start - sc.obstacles.front().position_m).norm() < keep);
    CHECK(g.replan.events.front().outcome.find("inside a no-fly sphere") != std::string::npos);
}

TEST_CASE(
    "sense & avoid on the same leg: an intruder overtaking from behind is no NMAC with the vertical escape "
    "(level without it), chosen again after a rejoin's glide at the path's altitude (the height weighed 20 per m^2)",
    "[mission][sense-and-avoid][traffic]")
{
    // The Aerosonde on the flat leg (flown at 20 m/s), re-planning off; an intruder from 170 deg
    // about the course at 28 m/s, level, meeting the path 60 s in with no miss: the encounter
    // campaign's commonest NMAC class (beam and aft quarters, docs/campaign.md). Turning alone the
    // slow overtake was passed 25.8 m centre to centre with the bank-led weights, and 152.05 m with
    // the course-led ones (0.3 m inside the NMAC's 500 ft); the escape climbs 60 m.
    const Planned& p = planned();
    const double tc = 60.0, from = deg_to_rad(170.0);
    const Vec3 vi(-28.0 * std::cos(from), -28.0 * std::sin(from), 0.0);
    Planned enc = p;
    enc.sc.obstacles.push_back({1, p.r.path.sample(tc).position - tc * vi, 5.0, vi});
    FlightSettings fs = local_avoidance_only();
    const FlightConditions c = one_thread_for(tc + 20.0);
    const FlightOutcome f = fly(enc.sc, p.r.path, c, fs, p.ps);
    const EncounterRecord& e = f.sa.encounters.front();
    CHECK_FALSE(e.nmac);
    CHECK_FALSE(f.sa.collided);
    CHECK(e.vertical_at_min_m > 50.0); // the separation is vertical: the horizontal one stays small
    bool climbed = false;
    for (const auto& ev : f.log.events.events)
        climbed = climbed || (ev.kind == "mode" && ev.detail.find("climb up to 60.0 m") != std::string::npos);
    CHECK(climbed);
    // The horizontal passing alone (the escape off) stays level: the vertical separation above is
    // the escape's (an NMAC needs under 100 ft, 30.5 m).
    fs.sense_and_avoid.vertical_escape_m = 0.0;
    const FlightOutcome g = fly(enc.sc, p.r.path, c, fs, p.ps);
    CHECK(g.sa.encounters.front().vertical_at_min_m < 30.5);
    bool escaped = false;
    for (const auto& ev : g.log.events.events)
        escaped = escaped || (ev.kind == "mode" && ev.detail.find("climb up to") != std::string::npos);
    CHECK_FALSE(escaped);

    // The same encounter with the height weighed 20 per m^2 (across 10): the first avoidance
    // climbs, is left for a rejoin at ~26 s (the ranges opening), and is entered again ~3 s later,
    // the aircraft ~48 m above the path and sinking at up to 7.5 m/s in the rejoin's glide.
    // Carried over the 13.5 s to the CPA that sink put it 45 m below the intruder: no escape was
    // chosen, the window stepped back to the path and the aircraft dived through the intruder's
    // altitude (5.5 m apart at the closest point, measured). Judged at the path's altitude it climbs.
    // The rejoin at ~26 s is one the collision course judged on the present course alone allows
    // (judge_along_plan off): along the planned path the intruder is still ahead (below).
    fs.sense_and_avoid.vertical_escape_m = FlightSettings{}.sense_and_avoid.vertical_escape_m;
    fs.tracking_weights = control::AerosondeTrackingWeights::for_solve_rate(fs.solve_hz);
    fs.tracking_weights->position_per_m2 = Vec3(1.0, 10.0, 20.0);
    fs.sense_and_avoid.judge_along_plan = false;
    const FlightOutcome h = fly(enc.sc, p.r.path, c, fs, p.ps);
    int climbs = 0;
    bool again = false;
    for (const auto& ev : h.log.events.events) {
        if (ev.kind != "mode") continue;
        again = again || ev.detail.find("rejoining -> avoiding") != std::string::npos;
        climbs += ev.detail.find("climb up to 60.0 m") != std::string::npos;
    }
    REQUIRE(again); // the re-entry this part is about
    CHECK(climbs == 2);
    CHECK_FALSE(h.sa.encounters.front().nmac);
    CHECK_FALSE(h.sa.collided);
    CHECK(h.sa.encounters.front().vertical_at_min_m > 50.0);

    // Judged along the planned path too (the default), the avoidance is not left before the
    // intruder has passed: one avoidance, one climb, the same vertical separation.
    fs.sense_and_avoid.judge_along_plan = true;
    const FlightOutcome k = fly(enc.sc, p.r.path, c, fs, p.ps);
    int avoidances = 0;
    climbs = 0;
    for (const auto& ev : k.log.events.events) {
        if (ev.kind != "mode") continue;
        avoidances += ev.detail.find("-> avoiding") != std::string::npos;
        climbs += ev.detail.find("climb up to 60.0 m") != std::string::npos;
    }
    INFO("min range " << k.sa.encounters.front().min_range_m << " m, vertical "
                      << k.sa.encounters.front().vertical_at_min_m << " m");
    CHECK(avoidances == 1);
    CHECK(climbs == 1);
    CHECK_FALSE(k.sa.encounters.front().nmac);
    CHECK_FALSE(k.sa.collided);
    CHECK(k.sa.encounters.front().vertical_at_min_m > 50.0);
}

TEST_CASE("sense & avoid on the same leg: the hard turn against a fast beam intruder passing below is not paid "
          "for with height (no NMAC the unmitigated flight does not have)",
          "[mission][sense-and-avoid][traffic]")
{
    // The encounter campaign's induced NMAC (mission 10): an intruder from 51 deg about the
    // course at 59 m/s, nearly level, on a course through the own track 46 m below it (no
    // manoeuvre: a vertical miss of 46 m, no NMAC), seen late (560 m, ~7 s before its CPA, as
    // from behind terrain). The avoidance turns hard; with every tracking weight scaled down the
    // NMPC paid for the bank with height, towards the intruder, inside 100 ft of it.
    const Planned& p = planned();
    const double tc = 60.0, from = deg_to_rad(51.0), below = 46.0;
    const Vec3 vi(-59.0 * std::cos(from), -59.0 * std::sin(from), 0.85);
    Planned enc = p;
    // The local frame: z up; the intruder is at its CPA `below` m under the path at tc.
    enc.sc.obstacles.push_back({1, p.r.path.sample(tc).position - Vec3(0, 0, below) - tc * vi, 5.0, vi});
    FlightSettings fs = local_avoidance_only();
    fs.sense_and_avoid.sensor.max_range_m = 560.0;
    // The far side, ahead of it (a ~150 deg turn), as the terrain test chose it there: the
    // behind side's heading ran into the valley wall.
    fs.sense_and_avoid.side = AvoidanceSide::fixed;
    const FlightConditions c = one_thread_for(tc + 15.0);
    const FlightOutcome f = fly(enc.sc, p.r.path, c, fs, p.ps);
    fs.sense_and_avoid.hold_height_avoiding = false;
    const FlightOutcome g = fly(enc.sc, p.r.path, c, fs, p.ps);
    const EncounterRecord& e = f.sa.encounters.front();
    const EncounterRecord& old = g.sa.encounters.front();
    // The height lost from the avoidance's start to the CPA (the lowest point on the way).
    const auto sink = [&](const FlightOutcome& o) {
        double start = std::numeric_limits<double>::quiet_NaN(), low = std::numeric_limits<double>::infinity();
        for (const auto& r : o.log.rows) {
            if (r.t_s < o.sa.avoid_start_t_s || r.t_s > tc) continue;
            if (std::isnan(start)) start = r.position.z();
            low = std::min(low, r.position.z());
        }
        return start - low;
    };
    INFO("held: " << e.min_range_m << " m (" << e.horizontal_at_min_m << " m horizontal, " << e.vertical_at_min_m
                  << " m vertical), sank " << sink(f) << " m; scaled: " << old.min_range_m << " m ("
                  << old.horizontal_at_min_m << " m, " << old.vertical_at_min_m << " m), sank " << sink(g) << " m");
    REQUIRE(std::isfinite(f.sa.avoid_start_t_s));
    CHECK(f.sa.avoid_start_t_s > tc - 10.0); // detected late, as drawn
    CHECK_FALSE(e.nmac);
    CHECK_FALSE(f.sa.collided);
    CHECK(std::abs(e.vertical_at_min_m) > 30.5);
    // Measured: 140.5 m (128.8 m horizontal, 56.2 m vertical), no height lost, held; 62.9 m
    // (26.8 m, 56.9 m), 8.7 m lost before the CPA, scaled.
    CHECK(e.min_range_m > 100.0);
    CHECK(old.min_range_m < 100.0);
    CHECK(sink(f) < sink(g));
}

namespace {

/// The smallest shortfall [rad] of the avoided obstacle's bearing from the cone's bound in force
/// (the zeta_rad and zeta_ref_rad columns, on the bound's side) over the rows from `from_s` to
/// `to_s` after the avoidance started: how close the turn came to the heading the cone asked.
double closest_to_cone(const FlightOutcome& f, double from_s, double to_s)
{
    const auto col = [&](const std::string& name) {
        const auto it = std::find(f.log.extra_columns.begin(), f.log.extra_columns.end(), name);
        REQUIRE(it != f.log.extra_columns.end());
        return static_cast<std::size_t>(it - f.log.extra_columns.begin());
    };
    const std::size_t zeta = col("zeta_rad"), bound = col("zeta_ref_rad"), n = f.log.extra_columns.size();
    double best = std::numeric_limits<double>::infinity();
    for (std::size_t k = 0; k < f.log.rows.size(); ++k) {
        const double t = f.log.rows[k].t_s - f.sa.avoid_start_t_s;
        if (f.log.rows[k].mode != 1 || t < from_s || t > to_s) continue;
        const double z = f.log.extra[k * n + zeta], b = f.log.extra[k * n + bound];
        best = std::min(best, (b >= 0.0 ? 1.0 : -1.0) * angle_diff(b, z));
    }
    return best;
}

} // namespace

TEST_CASE("sense & avoid on the same leg: the turn the cone asks is flown and not cut by the course term",
          "[mission][sense-and-avoid]")
{
    // A 60 m sphere on the path 900 m ahead (the default mission's obstacle, detected at once):
    // the cone asks asin(285 / R), 18.5 deg at first, growing as it nears. With the course term's
    // reference the path's course bent back towards the path (200 per rad^2 while avoiding,
    // against the feature term's 300) the two settled with the bearing short of the bound: the
    // encounter campaign's mission 11 turned 14 of the 23 deg asked (an NMAC), and this flight
    // came no closer than 8.4 deg to the bound 4-16 s into the avoidance. With the cone's course
    // as the reference (no bend) it comes within 1.4 deg (measured).
    const Planned& p = planned();
    Planned enc = p;
    enc.sc.obstacles.push_back({1, p.r.path.sample(900.0 / 20.0).position, 60.0, Vec3::Zero()});
    FlightSettings fs = local_avoidance_only();
    const FlightConditions c = one_thread_for(20.0);
    const FlightOutcome f = fly(enc.sc, p.r.path, c, fs, p.ps);
    REQUIRE(f.sa.avoid_start_t_s < 1.0);
    const double closest = closest_to_cone(f, 4.0, 16.0);
    INFO("closest to the cone's bound 4-16 s into the avoidance: " << rad_to_deg(closest) << " deg short");
    CHECK(closest < deg_to_rad(3.0));
}

TEST_CASE("sense & avoid on the same leg: in a 12 m/s crosswind the static obstacle is passed outside the "
          "safety radius",
          "[mission][sense-and-avoid][wind]")
{
    const Planned& p = planned();
    REQUIRE(p.r.status == planning::PlanStatus::found);
    Scenario sc = p.sc;
    sc.obstacles.push_back({1, Vec3(3000.0, 1500.0, 700.0), 60.0, Vec3::Zero()});
    const FlightSettings fs;
    // From the left and from the right of the northbound leg; the flight ends past the obstacle.
    for (const double from_deg : {270.0, 90.0}) {
        FlightConditions c;
        c.wind_mps = 12.0;
        c.wind_from_deg = from_deg;
        c.threads = 1;
        c.duration_s = 160.0;
        const FlightOutcome f = fly(sc, p.r.path, c, fs, p.ps);
        INFO("wind from " << from_deg << " deg: passed " << f.sa.min_separation_m << " m from the surface, "
                          << f.sa.promised_separation_m << " m promised");
        CHECK_FALSE(f.sa.collided);
        CHECK(std::isfinite(f.sa.avoid_start_t_s)); // it did avoid
        CHECK(f.sa.promised_separation_m == 150.0);
        CHECK(f.sa.separation_kept());
        CHECK(f.log.summary.min_clearance_m > 100.0);
    }
}

TEST_CASE("sense & avoid: on a path that weaves in a 12 m/s wind the static obstacle is avoided once, the rejoin "
          "waiting for its track to clear",
          "[mission][sense-and-avoid][wind]")
{
    // The default mission's plan in 12 m/s from 45 deg weaves: S-turns at a steady 20 m/s through
    // the air, the ground course swinging between ~20 and ~110 deg. This path is such a plan
    // (heading 55 +- 20 deg over 16 s periods, the same wind), on flat ground, a 60 m sphere on it
    // 100 s ahead. The path's course at the aircraft's point said "behind" while the aircraft was
    // still abeam along the path: each rejoin cut back towards the obstacle and was stopped by a
    // new avoidance (measured before: 6 avoidances, passed at 178 m; the default mission itself:
    // 145 m). With the rejoin judged on its predicted track: one avoidance, passed at 203 m.
    const double from_deg = 45.0, airspeed = 20.0;
    const Vec3 wind = local_from_ned(steady_wind(12.0, from_deg).steady_ned);
    std::vector<planning::Waypoint> w;
    Vec3 p(1000.0, 1000.0, 700.0);
    constexpr double dt = 0.25;
    for (double t = 0.0; t <= 260.0; t += dt) {
        const double psi = deg_to_rad(55.0 + 20.0 * std::sin(2.0 * pi * t / 16.0));
        const Vec3 g = airspeed * Vec3(std::cos(psi), std::sin(psi), 0.0) + wind;
        w.push_back({t, p, std::atan2(g.y(), g.x()), 0.0, g.norm(), wind});
        p += dt * g;
    }
    const planning::Path path(w, w);
    Scenario sc;
    const terrain::GridGeometry g{0.0, 0.0, 90.0, 90.0, 50, 50};
    set_terrain(sc, terrain::planning_terrain_from_grid(
                        terrain::ElevationGrid(g, std::vector<float>(50u * 50u, 500.0f)), "flat 500 m"));
    sc.obstacles.push_back({1, path.sample(100.0).position, 60.0, Vec3::Zero()});
    FlightSettings fs = local_avoidance_only();
    FlightConditions c;
    c.wind_mps = 12.0;
    c.wind_from_deg = from_deg;
    c.threads = 1;
    c.duration_s = 160.0;
    const FlightOutcome f = fly(sc, path, c, fs, PlanningSettings{});
    int avoidances = 0;
    std::string rejoin;
    for (const auto& e : f.log.events.events) {
        if (e.kind != "mode") continue;
        avoidances += e.detail.find("-> avoiding") != std::string::npos;
        if (e.detail.find("avoiding -> rejoining") != std::string::npos) rejoin = e.detail;
    }
    INFO("passed " << f.sa.min_separation_m << " m from the surface; " << avoidances << " avoidances; " << rejoin);
    CHECK_FALSE(f.sa.collided);
    CHECK(f.sa.separation_kept());
    CHECK(avoidances == 1); // no rejoin turned back into a collision course
    CHECK_THAT(rejoin, Catch::Contains("the rejoin passes"));
    CHECK(f.sa.tracking_again_t_s < 160.0); // and the path is rejoined
    // The rejoin's volume (1.25 safety radii) held with room for the aircraft's lag behind the glide.
    CHECK(f.sa.min_separation_m > 187.5);
}

TEST_CASE("sense & avoid on a flat leg: the vertical escape from a descending intruder is judged over the "
          "encounter the passing flies, not at the present course's CPA alone (no NMAC the unmitigated flight "
          "does not have)",
          "[mission][sense-and-avoid][traffic]")
{
    // As the encounter campaign's mission 219 (its geometry, not its terrain): a 40.8 m/s
    // intruder from 58 deg about the course, descending 4.8 m/s, on a course through the own
    // track 68 m above it at its CPA and 60 m beside, seen at 520 m, ~9 s before the CPA.
    const Planned& p = planned();
    const double tc = 60.0, from = deg_to_rad(58.0), speed = 40.8, sink_rate = 4.8, above = 68.0, beside = 60.0;
    const Vec3 vi(-speed * std::cos(from), -speed * std::sin(from), -sink_rate); // local frame: z up
    Planned enc = p;
    enc.sc.obstacles.push_back({1, p.r.path.sample(tc).position + Vec3(0.0, beside, above) - tc * vi, 5.0, vi});
    FlightSettings fs = local_avoidance_only();
    fs.sense_and_avoid.sensor.max_range_m = 520.0;
    // Ahead of it (starboard), as the terrain test chose it there: the intruder, faster, is put
    // astern and the closing slows.
    fs.sense_and_avoid.side = AvoidanceSide::fixed;
    fs.sense_and_avoid.vertical_over_encounter = true;
    const FlightConditions c = one_thread_for(tc + 30.0);
    const FlightOutcome f = fly(enc.sc, p.r.path, c, fs, p.ps);
    fs.sense_and_avoid.vertical_over_encounter = false;
    const FlightOutcome g = fly(enc.sc, p.r.path, c, fs, p.ps);
    fs.sense_and_avoid.steer = false;
    const FlightOutcome off = fly(enc.sc, p.r.path, c, fs, p.ps);
    const EncounterRecord& e = f.sa.encounters.front();
    const EncounterRecord& old = g.sa.encounters.front();
    const EncounterRecord& un = off.sa.encounters.front();
    INFO("over the encounter: " << e.min_range_m << " m (" << e.horizontal_at_min_m << " m horizontal, "
                                << e.vertical_at_min_m << " m vertical) at " << e.min_range_t_s
                                << " s; at the CPA: " << old.min_range_m << " m (" << old.horizontal_at_min_m << " m, "
                                << old.vertical_at_min_m << " m) at " << old.min_range_t_s << " s; unmitigated "
                                << un.min_range_m << " m (" << un.horizontal_at_min_m << " m, " << un.vertical_at_min_m
                                << " m)");
    REQUIRE(std::isfinite(f.sa.avoid_start_t_s));
    CHECK(f.sa.avoid_start_t_s > tc - 15.0); // seen late, as drawn
    CHECK_FALSE(un.nmac);                    // the unmitigated flight passes it above
    CHECK_FALSE(f.sa.collided);
    CHECK_FALSE(e.nmac);
    CHECK(old.nmac); // judged at the present course's CPA: the induced NMAC
    // Measured: 80.3 m (54.9 m horizontal, 58.7 m vertical) judged over the encounter; 50.0 m
    // (45.3 m, 21.2 m) at the present course's CPA alone; unmitigated 79.2 m (46.6 m, 64.0 m).
    CHECK(std::abs(e.vertical_at_min_m) > 30.5);
    // Predicted 60 m or more above at the CPA of the course at the start (no escape then), the
    // escape is taken when judged again as the passing moves the CPA; never without that.
    const auto escaped = [](const FlightOutcome& o) {
        for (const auto& ev : o.log.events.events)
            if (ev.kind == "mode" && (ev.detail.find("climb up to") != std::string::npos ||
                                      ev.detail.find("descend up to") != std::string::npos))
                return true;
        return false;
    };
    CHECK(escaped(f));
    CHECK_FALSE(escaped(g));
}

namespace {

/// The flat leg with a ridge 250 m west of it along its whole length: 900 m high (200 m above the
/// leg) west of east 1250 m (the 90 m grid ramps it up over one cell).
Scenario leg_beside_a_ridge()
{
    terrain::GridGeometry g{0.0, 0.0, 90.0, 90.0, 67, 34};
    std::vector<float> z(static_cast<std::size_t>(g.rows) * g.cols, 500.0f);
    for (int r = 0; r < g.rows; ++r)
        for (int c = 0; c < g.cols; ++c)
            if (c * g.spacing_east_m <= 1250.0) z[static_cast<std::size_t>(r) * g.cols + c] = 900.0f;
    Scenario sc = planned().sc;
    set_terrain(sc, terrain::planning_terrain_from_grid(terrain::ElevationGrid(g, std::move(z)), "flat leg, ridge"));
    return sc;
}

std::size_t count_events(const FlightOutcome& f, const std::string& kind, const std::string& has)
{
    return static_cast<std::size_t>(
        std::count_if(f.log.events.events.begin(), f.log.events.events.end(),
                      [&](const auto& e) { return e.kind == kind && e.detail.find(has) != std::string::npos; }));
}

} // namespace

TEST_CASE("sense & avoid beside a ridge: the terrain ahead of the avoidance being flown is looked at at every "
          "solve, and the passing changed before the ridge (the old avoidance flew into it)",
          "[mission][sense-and-avoid][terrain]")
{
    // The default obstacle's size (60 m) on the leg 1.2 km ahead, passed with it to starboard (the
    // configured side: no terrain test at the choice), so the cone turns the aircraft west, to
    // pass its centre at 285 m: into the ridge 250 m west of the leg. The look-ahead along the
    // cone's course finds the ridge within 1 km; a quarter turn further west does not clear it,
    // the other side does.
    const Planned& p = planned();
    const auto fly_by_ridge = [&](bool look_ahead, const FlightConditions& c) {
        Scenario sc = leg_beside_a_ridge();
        sc.obstacles.push_back({1, p.r.path.sample(1200.0 / 20.0).position, 60.0, Vec3::Zero()});
        FlightSettings fs = local_avoidance_only();
        fs.sense_and_avoid.side = AvoidanceSide::fixed;
        if (!look_ahead) fs.sense_and_avoid.terrain_side_look_ahead_m = 0.0; // no terrain test at all
        return fly(sc, p.r.path, c, fs, p.ps);
    };
    for (const bool windy : {false, true}) {
        FlightConditions c = one_thread_for(80.0);
        if (windy) {
            c.wind_mps = 5.0;
            c.wind_from_deg = 90.0; // from the east: towards the ridge
            c.turbulence = "light";
        }
        const FlightOutcome f = fly_by_ridge(true, c);
        const FlightOutcome old = fly_by_ridge(false, c);
        INFO((windy ? "5 m/s from the east + light turbulence" : "calm")
             << ": look-ahead min clearance " << f.log.summary.min_clearance_m << " m, separation "
             << f.sa.min_separation_m << " m, stop " << to_string(f.log.stop)
             << "; without: " << old.log.summary.min_clearance_m << " m, stop " << to_string(old.log.stop));
        REQUIRE(std::isfinite(f.sa.avoid_start_t_s));
        // Without the terrain test the avoidance meets the ridge (inside the 100 m margin at least;
        // measured: 40.6 m calm, 22.4 m in the wind, the NMPC's fallback firing for 2.5-3 s), with it
        // the cone's course is found 90-97 m clear 5.5-6 s in and the other side taken (199.7 and
        // 199.3 m, separation 200 m or more).
        CHECK(old.log.summary.min_clearance_m < 100.0);
        // With it: the change is logged with its reason, and the flight keeps the margin and the
        // obstacle's safety radius.
        CHECK(count_events(f, "terrain", "passed on the other side") == 1);
        CHECK(f.log.stop == StopReason::time_limit);
        CHECK(f.log.summary.min_clearance_m > 100.0);
        CHECK_FALSE(f.sa.collided);
        CHECK(f.sa.min_separation_m > 150.0);
    }
}

TEST_CASE("replanning: in 12 m/s from 8 directions the valley mission's first plan and re-plans from along it pass "
          "the verifier",
          "[mission][replanning]")
{
    // The mission program's default: the embedded valley, start at its head, goal ~10 km down the
    // centreline. Re-planned as a flight's attempt does (ReplanningSenseAndAvoid::attempt: the first
    // plan's model, validity, goal and anytime settings within the re-plan's expansion bound,
    // verified on the source with the first plan's limits) from four points along the first path,
    // on its course and turned about (an aircraft caught mid-avoidance). In 12 m/s the verifier
    // rejected re-plans of the tracked flights for a ground turn rate 1.0010-1.0012 times the limit
    // (from 180 deg at 81.5 and 101.5 s; from 45 deg with light turbulence at 212 s).
    auto v = terrain::make_synthetic_valley();
    Scenario sc;
    set_terrain(sc, terrain::planning_terrain_from_grid(std::move(v.grid), "embedded synthetic valley"));
    sc.start = v.start;
    const Vec3 mid = v.centreline[2];
    sc.goal =
        Vec3(mid.x(), mid.y(), sc.grid.elevation(mid.x(), mid.y()) + terrain::SyntheticValleyParams{}.start_agl_m);
    const Vec3 head = v.centreline[1] - v.centreline[0];
    sc.start_heading = std::atan2(head.y(), head.x());
    const ReplanSettings bounds;
    int replanned = 0;
    for (int i = 0; i < 8; ++i) {
        const double from_deg = 45.0 * i;
        INFO("wind 12 m/s from " << from_deg << " deg");
        PlanningSettings ps;
        ps.wind = forecast_wind(12.0, from_deg);
        const PlanOutcome first = plan(sc, ps);
        REQUIRE(first.status == planning::PlanStatus::found);
        const auto rep = verify_plan(sc, first, ps);
        for (const auto& m : rep.violations) UNSCOPED_INFO(m);
        CHECK(rep.feasible);

        const PlanningProblem pp = planning_problem(sc, ps);
        planning::Replanner planner(planning::KinematicModel(first.model),
                                    planning::TerrainValidity(sc.grid, pp.validity), bounds.bounded(pp.anytime));
        planner.set_goal(pp.goal);
        const planning::FeasibilityLimits lim = plan_limits(first, ps);
        // Most of the test's time is the eight first plans (release: 10.7 s user with two points
        // along, 11.9 s with these four; under ASan 69 s with two).
        for (int k = 1; k <= 4; ++k) {
            const planning::Waypoint at = first.path.sample(first.path.duration() * k / 5.0);
            for (const double turn : {0.0, pi}) {
                INFO("re-plan at " << at.t_s << " s, course turned by " << turn << " rad");
                const planning::KinematicModel::State s{at.position, wrap_pi(at.chi + turn), 0.0};
                const auto r = planner.replan(s, {});
                if (!r) continue; // no way on from there: the flight logs it and keeps its path
                ++replanned;
                const auto again = planning::verify_path(r.best.path, sc.surface, lim, at.position, pp.goal);
                for (const auto& m : again.violations) UNSCOPED_INFO(m);
                CHECK(again.feasible);
            }
        }
    }
    INFO("re-planned " << replanned << " of 64"); // turned about in the valley there may be no way on
    CHECK(replanned >= 56);
}
