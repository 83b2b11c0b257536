// Closed loop with the AeroSim Aerosonde as plant and prediction model at the paper's NMPC
// settings (T_p = T_c = 1 s, 1 Hz, 40 Hz, slopes +-1): a straight level path flown from trim stays
// within 1 m for 30 s, the flight log is bit-identical with 1 and 2 threads, at 10 Hz the
// receding weight set flies a turn reversal far closer than the damped 1 Hz set, in a 5 m/s
// crosswind the default rate's preset holds that reversal (docs/wind_matrix.md), in 8 m/s its course-led
// weights hold it closer than the bank-led ones, an aircraft that reaches the path's end ahead of
// its reference keeps its corridor, one ahead of its clock meets a downdraft with the airspeed
// it needs to hold its height, in a steady downdraft it climbs through the air at the
// airframe's best; in moderate turbulence the preset's height weight (20) holds a level leg's
// height closer than 5.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <initializer_list>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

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

struct Trimmed {
    explicit Trimmed(double airspeed = 25.0) : trim(dynamics::trim(model, dynamics::TrimTarget{airspeed, 1000.0})) {}
    dynamics::Aerosonde model = dynamics::make_aerosonde();
    dynamics::TrimResult<dynamics::Aerosonde> trim;
};

/// A level path of constant-curvature pieces {duration s, turn rate rad/s (> 0: right)} at speed v
/// from `start` heading north; positions integrated with the exact arc chord per 0.01 s.
planning::Path piecewise_path(const Vec3& start, double v, std::initializer_list<std::pair<double, double>> pieces)
{
    constexpr double dt = 0.01, every_s = 0.25;
    std::vector<planning::Waypoint> w{{0.0, start, 0.0, 0.0, v}};
    Vec3 p = start;
    double chi = 0.0, t = 0.0;
    for (const auto& [duration, rate] : pieces)
        for (int k = 0; k < static_cast<int>(std::lround(duration / dt)); ++k) {
            const double mid = chi + 0.5 * rate * dt;
            p += v * dt * Vec3(std::cos(mid), std::sin(mid), 0.0);
            chi += rate * dt;
            t += dt;
            if (std::abs(std::remainder(t, every_s)) < 0.5 * dt) w.push_back({t, p, wrap_pi(chi), 0.0, v});
        }
    return planning::Path(w, w);
}

FlightLog fly_s_turn(const Trimmed& tr, const AerosondeTrackingWeights& w, double solve_hz,
                     const Vec3& wind_ned = Vec3::Zero())
{
    REQUIRE(static_cast<bool>(tr.trim));
    // The curvature reversal a KA* path's zigzag of arcs asks for, at the Aerosonde's cruise
    // (20 m/s) and the planner's envelope turn radius (103 m): straight, right, left, straight.
    const double rate = 20.0 / 103.0;
    const auto path = piecewise_path(Vec3(0, 0, 1000), 20.0, {{2.0, 0.0}, {5.0, rate}, {5.0, -rate}, {1.5, 0.0}});
    // In wind, the flight kit's start: trimmed crabbed in the air mass, its ground track on the path.
    auto x0 = tr.trim.state;
    auto u0 = tr.trim.control;
    double alpha = tr.trim.alpha;
    if (!wind_ned.isZero()) {
        const StartOnPath st = start_on_path(tr.model, path, wind_ned);
        x0 = st.x0, u0 = st.trim.control, alpha = st.trim.alpha;
    }
    optim::GeneticAlgorithmSettings ga; // the paper's: 48 individuals, tolerance 1e-3
    ga.population = 48;
    ga.tolerance = 1e-3;
    ga.seed = 5;
    Nmpc ctl(tr.model, optim::GeneticAlgorithm<>(ga), aerosonde_tracking_cost(u0, nullptr, 0.0, w, alpha),
             paper_nmpc_settings(), nullptr);
    ClosedLoopSettings cs;
    cs.duration_s = 13.0; // inside the 13.5 s path: the flight ends on the time limit
    cs.settle_s = 2.0;    // from the first turn on
    cs.solve_hz = solve_hz;
    cs.wind.steady_ned = wind_ned; // the controller's: the estimate (the default source)
    ClosedLoop loop(tr.model, ctl, path, cs);
    return loop.run(x0, u0);
}

template <class Opt>
FlightLog fly_level(const Trimmed& tr, Opt opt, double duration, ThreadPool* pool, double altitude_offset = 0.0)
{
    REQUIRE(static_cast<bool>(tr.trim));
    auto st = paper_nmpc_settings(30);
    Nmpc ctl(tr.model, std::move(opt), aerosonde_tracking_cost(tr.trim.control, nullptr, 0.0, {}, tr.trim.alpha), st,
             pool);
    const auto path = t::straight_path(Vec3(0, 0, 1000), 0.0, 0.0, 25.0, duration + 5.0);
    ClosedLoopSettings cs;
    cs.duration_s = duration;
    cs.settle_s = 0.0;
    ClosedLoop loop(tr.model, ctl, path, cs);
    auto x0 = tr.trim.state;
    x0[dynamics::idx::z] += altitude_offset; // NED down: + is lower
    return loop.run(x0, tr.trim.control);
}

/// A level northbound leg at 20 m/s from trim, started `ahead_m` ahead of its clock (a dispersed
/// start, or a gust that carried the aircraft forward), into a 2.5 m/s downdraft 200-600 m north
/// (~20 s), the reference re-synced from `resync_m` off its point.
struct DowndraftFlight {
    double lost_m = 0.0;         ///< the height below the path at its worst
    double sink_mps = 0.0;       ///< the net sink over 21-31 s, the column's second half (it is left at ~33 s)
    double throttle_full = 0.0;  ///< the fraction of 21-31 s at full throttle
};
DowndraftFlight fly_into_downdraft(const AerosondeTrackingWeights& w, double ahead_m, double resync_m)
{
    const Trimmed tr(20.0);
    REQUIRE(static_cast<bool>(tr.trim));
    const double hz = default_solve_hz;
    Nmpc ctl(tr.model, make_optimizer("ga", 1),
             aerosonde_tracking_cost(tr.trim.control, nullptr, 0.0, w, tr.trim.alpha), paper_nmpc_settings(), nullptr);
    const auto path = t::straight_path(Vec3(0, 0, 1000), 0.0, 0.0, 20.0, 60.0);
    ClosedLoopSettings cs;
    cs.duration_s = 32.0;
    cs.settle_s = 0.0;
    cs.solve_hz = hz;
    cs.reference.resync_distance_m = resync_m;
    t::VerticalAirColumn plant{tr.model};
    plant.north_begin_m = 200.0;
    plant.north_end_m = 600.0;
    plant.down_mps = 2.5;
    ClosedLoop loop(plant, ctl, path, cs);
    auto x0 = tr.trim.state;
    x0[dynamics::idx::x] += ahead_m;
    const auto log = loop.run(x0, tr.trim.control);
    REQUIRE(log.stop == StopReason::time_limit);
    DowndraftFlight f;
    double z_begin = 0.0, z_end = 0.0;
    int n = 0, full = 0;
    for (const auto& r : log.rows) {
        f.lost_m = std::max(f.lost_m, r.reference.z() - r.position.z()); // local z up
        if (r.t_s < 21.0 || r.t_s > 31.0) continue;
        if (n++ == 0) z_begin = r.position.z();
        z_end = r.position.z();
        full += r.command[dynamics::idx::throttle] > 0.99;
    }
    REQUIRE(n > 0);
    f.sink_mps = (z_begin - z_end) / 10.0;
    f.throttle_full = static_cast<double>(full) / n;
    return f;
}

} // namespace

TEST_CASE("closed loop (Aerosonde): a straight level path flown from trim stays within 1 m for 30 s",
          "[mission][closed_loop][aerosonde]")
{
    const Trimmed tr;
    const auto log = fly_level(tr, t::small_ga(32), 30.0, nullptr);
    REQUIRE(log.stop == StopReason::time_limit);
    CHECK(log.summary.max_3d_m < 1.0);
    CHECK(log.summary.mean_abs_beta_rad < deg_to_rad(0.5));
    CHECK(log.summary.solves == 30);
}

TEST_CASE("closed loop (Aerosonde): the paper's 2 m altitude offset is recovered", "[mission][closed_loop][aerosonde]")
{
    const Trimmed tr;
    const auto log = fly_level(tr, t::small_ga(32), 15.0, nullptr, 2.0);
    REQUIRE(log.stop == StopReason::time_limit);
    CHECK(std::abs(log.rows.front().error().z() + 2.0) < 1e-9);
    CHECK(std::abs(log.rows.back().error().z()) < 0.5);
    CHECK(log.summary.max_3d_m < 2.5);
}

TEST_CASE("closed loop (Aerosonde): the same seed gives the same flight with 1 and 2 threads",
          "[mission][closed_loop][aerosonde][determinism]")
{
    const Trimmed tr;
    ThreadPool one(1), two(2);
    const auto a = fly_level(tr, t::small_ga(32, 11), 4.0, &one, 2.0);
    const auto b = fly_level(tr, t::small_ga(32, 11), 4.0, &two, 2.0);
    REQUIRE(a.rows.size() == b.rows.size());
    for (std::size_t i = 0; i < a.rows.size(); ++i) {
        const auto &ra = a.rows[i], &rb = b.rows[i];
        REQUIRE(ra.position == rb.position);
        REQUIRE(ra.velocity_body == rb.velocity_body);
        REQUIRE(ra.rates_body == rb.rates_body);
        REQUIRE(ra.euler == rb.euler);
        REQUIRE(ra.command == rb.command);
        REQUIRE(ra.cost == rb.cost);
        REQUIRE(ra.evaluations == rb.evaluations);
    }
}

TEST_CASE("closed loop (Aerosonde): at 10 Hz the receding preset flies a turn reversal closer than the damped one",
          "[mission][closed_loop][aerosonde]")
{
    const Trimmed tr(20.0);
    const auto damped = fly_s_turn(tr, AerosondeTrackingWeights::for_solve_rate(1.0), 10.0);
    const auto receding = fly_s_turn(tr, AerosondeTrackingWeights::for_solve_rate(10.0), 10.0);
    REQUIRE(receding.stop == StopReason::time_limit);
    INFO("RMS 3-D damped " << damped.summary.rms_3d_m << " m, receding " << receding.summary.rms_3d_m << " m");
    // The damped set holds the roll rate near zero, so it rolls into the reversal late.
    CHECK(receding.summary.rms_3d_m < 0.5 * damped.summary.rms_3d_m);
    // measured: 0.51 m (damped: 5.63 m; 0.88 m before the course-led weights, 1.37 m before the receding set)
    CHECK(receding.summary.rms_3d_m < 2.5);
    CHECK(receding.summary.mean_abs_beta_rad < deg_to_rad(0.5));
}

TEST_CASE("closed loop (Aerosonde): in a 5 m/s crosswind the default rate's preset holds a straight leg and a turn "
          "reversal closer than the paper's rate and the earlier receding set",
          "[mission][closed_loop][aerosonde][wind]")
{
    const Trimmed tr(20.0);
    // From the west: across the northbound leg, a tailwind through the right turn (the ground turn
    // then asks for ~30 deg of bank), a headwind component back through the left one.
    const Vec3 wind = steady_wind(5.0, 270.0).steady_ned;
    const double hz = default_solve_hz;
    REQUIRE(hz >= AerosondeTrackingWeights::receding_solve_hz);
    const auto now = fly_s_turn(tr, AerosondeTrackingWeights::for_solve_rate(hz), hz, wind);
    // What the default flew before the receding set (docs/wind_matrix.md): the paper's 1 Hz with the damped set.
    const auto paper = fly_s_turn(tr, AerosondeTrackingWeights::for_solve_rate(paper_solve_hz), paper_solve_hz, wind);
    // The earlier receding set at the same rate: roll rate free to 0.3 rad/s only, NED weights.
    auto earlier = AerosondeTrackingWeights::for_solve_rate(hz);
    earlier.rate_limit_radps = Vec3(0.3, 0.0, 0.0);
    earlier.position_axes = PositionAxes::ned;
    earlier.position_per_m2 = Vec3(1.0, 1.0, 1.0);
    const auto before = fly_s_turn(tr, earlier, hz, wind);
    // The reference is re-timed in the wind: faster through the tailwind, so the path may end first.
    REQUIRE((now.stop == StopReason::time_limit || now.stop == StopReason::path_end));
    INFO("RMS distance to the path: now "
         << now.summary.rms_path_distance_m << " m, max " << now.summary.max_path_distance_m << " m; paper's 1 Hz "
         << paper.summary.rms_path_distance_m << " m; earlier receding set " << before.summary.rms_path_distance_m
         << " m");
    // measured: 0.57 m (1.16 m before the course-led weights; paper's 1 Hz 3.81 m, earlier set 2.35 m)
    CHECK(now.summary.rms_path_distance_m < 1.8);
    CHECK(now.summary.max_path_distance_m < 3.5); // measured: 1.11 m (2.39 m before the course-led weights)
    CHECK(paper.summary.rms_path_distance_m > 1.8);
    CHECK(before.summary.rms_path_distance_m > 1.8);
    CHECK(now.summary.wind_error_max_mps < 0.5);
}

TEST_CASE("closed loop (Aerosonde): in an 8 m/s wind the default rate's preset, the course leading and the bank "
          "following, holds the turn reversal closer than the bank-led weights",
          "[mission][closed_loop][aerosonde][wind]")
{
    const Trimmed tr(20.0);
    const double hz = default_solve_hz;
    // The same set with the damped set's course and bank weights (1000 and 300 per rad^2): what
    // the receding set weighed before (docs/wind_matrix.md: 1.01-1.09 m RMS to the path at 8 m/s
    // from 0 and 225 deg on the tracking task, against L1/TECS's 0.20-0.39 m).
    auto bank_led = AerosondeTrackingWeights::for_solve_rate(hz);
    bank_led.course_per_rad2 = 1000.0;
    bank_led.bank_per_rad2 = 300.0;
    // Both weight sets in the same wind, and what they flew (for the failure message).
    struct Pair {
        TrackingSummary now, before;
        std::string text;
    };
    auto fly = [&](double from_deg) {
        Pair r;
        const auto preset = AerosondeTrackingWeights::for_solve_rate(hz);
        for (auto [w, out] : {std::pair{preset, &r.now}, std::pair{bank_led, &r.before}}) {
            const auto log = fly_s_turn(tr, w, hz, steady_wind(8.0, from_deg).steady_ned);
            REQUIRE((log.stop == StopReason::time_limit || log.stop == StopReason::path_end));
            *out = log.summary;
        }
        std::ostringstream os;
        os << "from " << from_deg << " deg: RMS distance to the path now " << r.now.rms_path_distance_m << " m, max "
           << r.now.max_path_distance_m << " m; bank-led " << r.before.rms_path_distance_m << " m, max "
           << r.before.max_path_distance_m << " m";
        r.text = os.str();
        return r;
    };
    // From the east: across the legs. Measured: 0.23 m RMS, max 0.40 m; bank-led 1.20 m, max 2.21 m.
    const Pair cross = fly(90.0);
    INFO(cross.text);
    CHECK(cross.now.rms_path_distance_m < 0.6);
    CHECK(cross.before.rms_path_distance_m > 0.6);
    CHECK(cross.now.max_path_distance_m < 1.0);
    // From the south-west: a tailwind through the right turn (the closest of the two). Measured:
    // 1.67 m RMS, max 2.97 m; bank-led 1.69 m, max 3.01 m (the height weighed 20 and across 10:
    // the preset 1.54 / 2.62 m and the bank-led 1.77 / 3.24 m at 5 and 5).
    const Pair tail = fly(225.0);
    INFO(tail.text);
    CHECK(tail.now.rms_path_distance_m < tail.before.rms_path_distance_m);
    CHECK(tail.now.max_path_distance_m < tail.before.max_path_distance_m);
    CHECK(tail.now.max_path_distance_m < 3.0);
}

TEST_CASE("mission setup: the default time limit is the path's duration at the ground speed a full headwind leaves",
          "[mission][time_limit]")
{
    // 25 m/s for 100 s (2.5 km): in still air 100 s; into 5 m/s, 2.5 km at 20 m/s = 125 s; into
    // 15 m/s (the strong campaign's 12 at 20 m/s), 2.5 km at 10 m/s; a wind above four fifths of
    // the airspeed is capped there (5x), so the limit stays bounded.
    const auto path = t::straight_path(Vec3(0, 0, 1000), 0.3, 0.0, 25.0, 100.0);
    REQUIRE(path.duration() == Approx(100.0));
    CHECK(mission::default_time_limit_s(path, 0.0, 30.0) == Approx(130.0));
    CHECK(mission::default_time_limit_s(path, 5.0, 30.0) == Approx(155.0));
    CHECK(mission::default_time_limit_s(path, -5.0, 30.0) == Approx(155.0)); // a speed, whatever its sign
    CHECK(mission::default_time_limit_s(path, 15.0, 0.0) == Approx(250.0));
    CHECK(mission::default_time_limit_s(path, 20.0, 0.0) == Approx(500.0));
    CHECK(mission::default_time_limit_s(path, 24.0, 0.0) == Approx(500.0));
    // No NaN limit from a path that cannot be timed, nor from a NaN wind.
    CHECK_THROWS_WITH(mission::default_time_limit_s(planning::Path{}, 0.0, 30.0), Catch::Contains("the path is empty"));
    auto dense = path.dense();
    dense[3].speed = 0.0;
    const planning::Path resting(path.waypoints(), dense);
    CHECK_THROWS_WITH(mission::default_time_limit_s(resting, 0.0, 30.0), Catch::Contains("slowest speed must be > 0"));
    CHECK_THROWS_WITH(mission::default_time_limit_s(path, std::nan(""), 30.0), Catch::Contains("must be finite"));
    CHECK_THROWS_WITH(mission::default_time_limit_s(path, 0.0, -1.0), Catch::Contains("the margin >= 0"));
}

TEST_CASE("closed loop (Aerosonde): an aircraft that reaches the path's end ahead of its reference keeps its corridor "
          "(its lead past the end is not an offset from the path)",
          "[mission][closed_loop][aerosonde][corridor]")
{
    const Trimmed tr(20.0);
    REQUIRE(static_cast<bool>(tr.trim));
    // 6 s north at 20 m/s; the aircraft starts on the path 35 m ahead of the reference's point,
    // inside a 40 m re-sync distance (the default's 4 m would re-sync it): the reference keeps its clock. The airspeed
    // bend closes at most 2 m/s of it, so the reference reaches the end with the aircraft past it on the path's line
    // (measured: 28.5 m past, 0.09 m across at most). The default mission in light turbulence from 45 and 135 deg ended
    // like this, 30 and 49 m past its end, and was judged corridor_violation.
    const auto path = t::straight_path(Vec3(0, 0, 1000), 0.0, 0.0, 20.0, 6.0);
    InitialOffset ahead;
    ahead.position_m = Vec3(35.0, 0.0, 0.0); // local x north: along the path
    const StartOnPath st = start_on_path(tr.model, path, Vec3::Zero(), ahead);
    optim::GeneticAlgorithmSettings ga;
    ga.population = 48;
    ga.tolerance = 1e-3;
    ga.seed = 5;
    const auto w = AerosondeTrackingWeights::for_solve_rate(default_solve_hz);
    Nmpc ctl(tr.model, optim::GeneticAlgorithm<>(ga),
             aerosonde_tracking_cost(st.trim.control, nullptr, 0.0, w, st.trim.alpha), paper_nmpc_settings(), nullptr);
    ClosedLoopSettings cs;
    cs.duration_s = 20.0;
    cs.settle_s = 0.0;
    cs.solve_hz = default_solve_hz;
    cs.corridor.horizontal_m = 15.0; // tighter than the lead, far wider than the aircraft's offset across
    cs.reference.resync_distance_m = 40.0;
    ClosedLoop loop(tr.model, ctl, path, cs);
    const auto log = loop.run(st.x0, st.trim.control);
    REQUIRE(log.stop == StopReason::path_end);
    const Vec3 lead = log.rows.back().position - path.dense().back().position; // both local, z up
    INFO("past the end by " << lead.x() << " m; corridor max " << log.summary.corridor.max_horizontal_m << " m across, "
                            << log.summary.corridor.max_vertical_m << " m vertically");
    REQUIRE(lead.x() > cs.corridor.horizontal_m); // the situation the test is about
    CHECK(log.summary.corridor.held());
    CHECK(log.summary.corridor.max_horizontal_m < 3.0);
}

TEST_CASE("closed loop (Aerosonde): ahead of its clock, the default rate's preset meets a 2.5 m/s downdraft with "
          "the airspeed it needs, and loses less height than without the bend's floor",
          "[mission][closed_loop][aerosonde][wind]")
{
    // 30 m ahead the along-track bend asked for 18 m/s: the aircraft idled down to the best-climb
    // band before the downdraft, and then had no kinetic energy left to trade for height (the
    // moderate campaign's missions 15, 44 and 57, docs/campaign.md).
    const auto preset = AerosondeTrackingWeights::for_solve_rate(default_solve_hz);
    REQUIRE(preset.airspeed_bend_floor_mps > 0.0);
    auto unfloored = preset;
    unfloored.airspeed_bend_floor_mps = 0.0;
    // The reference keeps its clock here (re-synced from 40 m): the floor is what holds the
    // airspeed. With the default 4 m re-sync the reference jumps to the aircraft at the first
    // solve, no bend asks for less speed, and the floor is not needed (checked last).
    const double now = fly_into_downdraft(preset, 30.0, 40.0).lost_m;
    const double before = fly_into_downdraft(unfloored, 30.0, 40.0).lost_m;
    INFO("height lost below the path: " << now << " m with the floor, " << before << " m without");
    // Measured: 19.9 m, and 24.7 m without the floor. 50 m of sinking air against the steady
    // climb's 1.68 m/s x 20 s and the 20 -> 17.5 m/s of kinetic energy (4.8 m): ~12 m at best.
    CHECK(now < 21.0);
    CHECK(before > 21.0);
    // Measured: 16.8 m without the floor.
    const double resynced = fly_into_downdraft(unfloored, 30.0, guidance::ReferenceSettings{}.resync_distance_m).lost_m;
    INFO("re-synced from the default distance, without the floor: " << resynced << " m");
    CHECK(resynced < 21.0);
}

TEST_CASE("closed loop (Aerosonde): in a 2.5 m/s downdraft the default rate's preset climbs through the air at the "
          "airframe's best at full throttle",
          "[mission][closed_loop][aerosonde][wind]")
{
    // The moderate campaign's NMPC failures hold the elevator at its stop for tens of seconds in
    // downdrafts (docs/campaign.md): on the Aerosonde the stop is where the steadiest climb is
    // (1.68 m/s at 18 m/s, 900 m; below ~17.5 m/s the elevator holds no level flight), so the
    // net sink in 2.5 m/s of sinking air can be no less than ~0.82 m/s. A controller that pitched
    // into a phugoid, or held its cruise speed, would sink faster.
    const auto f = fly_into_downdraft(AerosondeTrackingWeights::for_solve_rate(default_solve_hz), 0.0,
                                      guidance::ReferenceSettings{}.resync_distance_m);
    INFO("net sink " << f.sink_mps << " m/s at full throttle " << 100.0 * f.throttle_full << " % of the time; "
                     << f.lost_m << " m lost");
    // Measured: 0.80 m/s, full throttle all the time (16.2 m lost by 32 s).
    CHECK(f.throttle_full > 0.95);
    CHECK(f.sink_mps < 0.9);
    CHECK(f.sink_mps > 0.7); // the airframe's limit: a faster climb would be a modelling error
}

TEST_CASE("closed loop (Aerosonde): in an 8 m/s wind with moderate turbulence the default rate's preset (height 20 "
          "per m^2) holds a level leg's height closer than the height weighed 5, as the across-track error",
          "[mission][closed_loop][aerosonde][wind][turbulence]")
{
    // The tracking task in 8 m/s and moderate turbulence (docs/wind_matrix.md, section 4, wind7):
    // the NMPC's error is its height (RMS height 1.8-3.9 m of a 1.9-4.0 m RMS distance to the
    // path). Weighed 5 per m^2 like the across-track error, a metre of height costs little over
    // the 1 s prediction against the pitch and airspeed it takes to win it back from a gust; 20
    // holds it (the matrix there), and the preset weighs it so (with the across-track error 10).
    // The height weighed 5 again, the other weights the preset's: what the preset's height buys.
    const Trimmed tr(20.0);
    REQUIRE(static_cast<bool>(tr.trim));
    const double hz = default_solve_hz;
    const auto height_held = AerosondeTrackingWeights::for_solve_rate(hz);
    REQUIRE(height_held.position_axes == PositionAxes::path);
    REQUIRE(height_held.position_per_m2.z() == 20.0);
    auto weighed_5 = height_held;
    weighed_5.position_per_m2.z() = 5.0;
    // 90 s north at 20 m/s, 150 m up (no terrain: the turbulence is taken at the local altitude,
    // MIL-F-8785C's low-altitude model, sigma_w 1.5 m/s over 150 m), the wind across the leg.
    const auto path = t::straight_path(Vec3(0, 0, 150), 0.0, 0.0, 20.0, 100.0);
    const Vec3 wind = steady_wind(8.0, 90.0).steady_ned;
    auto fly = [&](const AerosondeTrackingWeights& w) {
        const StartOnPath st = start_on_path(tr.model, path, wind);
        Nmpc ctl(tr.model, make_optimizer("ga", 1),
                 aerosonde_tracking_cost(st.trim.control, nullptr, 0.0, w, st.trim.alpha), paper_nmpc_settings(),
                 nullptr);
        ClosedLoopSettings cs;
        cs.duration_s = 90.0;
        cs.settle_s = 5.0;
        cs.solve_hz = hz;
        cs.wind.steady_ned = wind;
        cs.turbulence = dynamics::turbulence_from_name("moderate");
        cs.seed = 1;
        ClosedLoop loop(tr.model, ctl, path, cs);
        const auto log = loop.run(st.x0, st.trim.control);
        REQUIRE(log.stop == StopReason::time_limit);
        return log.summary;
    };
    const auto held = fly(height_held);
    const auto light = fly(weighed_5);
    INFO("RMS height offset weighed 20: "
         << held.corridor.rms_vertical_m << " m (max " << held.corridor.max_vertical_m << " m), RMS to the path "
         << held.rms_path_distance_m << " m; weighed 5 " << light.corridor.rms_vertical_m << " m (max "
         << light.corridor.max_vertical_m << " m), " << light.rms_path_distance_m << " m");
    // Measured (the preset's across-track 10 in both): weighed 20, 0.55 m RMS height (max 1.71 m),
    // 0.67 m to the path; weighed 5, 0.97 m (2.35 m), 1.03 m.
    CHECK(held.corridor.rms_vertical_m < 0.8 * light.corridor.rms_vertical_m);
    CHECK(held.rms_path_distance_m < light.rms_path_distance_m);
    CHECK(held.corridor.max_vertical_m < light.corridor.max_vertical_m);
}
