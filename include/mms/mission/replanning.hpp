// mms/mission/replanning.hpp — re-planning in flight (the paper's motivation, section 1: obstacles
// not on the map are met in flight; README, "Re-planning"): a supervisor around sense & avoid that, when
// the path in force is blocked beyond what the local detour resolves, plans again from the
// aircraft's current state with planning::Replanner, checks the new path with the verifier the
// first plan passed (the same limits, clearance on the source terrain, the goal region) and clear
// of every no-fly volume known, and switches the closed loop to it (PathReference::switch_path),
// logging every attempt ("no-fly" and "replan" events, ReplanSummary).
//
// Blocked means (each judged on the remaining part of the path in force, from the aircraft's
// path time on):
//  - a no-fly volume announced during the flight (NoFlyVolume: a sphere and the time it becomes
//    known) that the remaining path enters: re-planned at once (the new path keeps no_fly_margin_m
//    more);
//  - a detected obstacle (the range source's estimate, as the mode logic sees it) whose
//    protected sphere (radius + safety radius, or well-clear radius) the remaining path enters,
//    where either the local detour would stray more than max_detour_offset_m from the path (radius
//    + the cone's 1.5 safety radii: a large obstacle), or it is still avoided detour_limit_s after
//    the closest approach predicted when its avoidance started (a lingering obstacle or intruder
//    that stays on the path). A static obstacle (not credibly moving) is not re-planned around
//    while the aircraft is inside the sphere the new path would keep out (a start inside it
//    cannot be planned from): the attempt waits until the aircraft is outside, logged once.
// Bounded and deterministic: at most max_replans switches and max_attempts attempts, min_interval_s
// apart, each search part within max_expansions (no time budget); a failed attempt (no path, the
// goal or the aircraft inside a volume, a path the verifier rejects) is logged with its reason and the flight
// goes on with the path in force and the local avoidance. A switch moves the flight's time limit
// to the new path's end plus the margin the first limit had (unless the limit was given).
#pragma once

#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>
#include <deque>
#include <limits>
#include <optional>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "mms/core/error.hpp"
#include "mms/core/frames.hpp"
#include "mms/guidance/avoidance_modes.hpp"
#include "mms/mission/flight_setup.hpp"
#include "mms/mission/sense_and_avoid.hpp"
#include "mms/planning/anytime_kastar.hpp"
#include "mms/planning/feasibility.hpp"
#include "mms/planning/kinematic_model.hpp"
#include "mms/planning/replanning.hpp"
#include "mms/planning/terrain_validity.hpp"
#include "mms/terrain/elevation_grid.hpp"
#include "mms/terrain/source_surface.hpp"

namespace mms::mission {

/// A volume the aircraft must not enter from the time it is announced (local frame, metres).
struct NoFlyVolume {
    planning::NoFlySphere sphere;
    double announced_t_s = 0.0; ///< flight time at which it becomes known (0: from the start)

    void validate() const
    {
        MMS_CHECK(sphere.centre.allFinite() && std::isfinite(sphere.radius_m) && sphere.radius_m > 0.0,
                  "no-fly volume needs a finite centre and a radius > 0, got radius ", sphere.radius_m, " m");
        MMS_CHECK(std::isfinite(announced_t_s) && announced_t_s >= 0.0,
                  "no-fly volume: the announcement time must be finite and >= 0, got ", announced_t_s, " s");
    }
};

struct ReplanSettings {
    int max_replans = 3;   ///< switches to a new path (0: never re-plan)
    int max_attempts = 6;  ///< attempts, failed ones included
    double min_interval_s = 20.0; ///< between two attempts
    /// A detour that would take the aircraft farther than this from the path (obstacle radius +
    /// the cone's passing margin) is re-planned instead [m]. 400 m: the default obstacle's detour
    /// (60 + 225 m) stays local; a wider one leaves a valley floor a few hundred metres wide.
    double max_detour_offset_m = 400.0;
    /// Avoiding one obstacle this long past the time its closest approach was predicted when the
    /// avoidance started, while it still blocks the path: re-planned [s]. A static obstacle is
    /// passed by then (the default mission's: avoided 34-138 s, predicted abeam at ~120 s); one
    /// that keeps to the path ahead (an intruder pacing along it) is not.
    double detour_limit_s = 30.0;
    /// The planner keeps this much more than an announced volume's radius [m]: the corridor's
    /// 30 m half-width plus 20 m, so the tracked flight stays out.
    double no_fly_margin_m = 50.0;
    /// A moving obstacle's track over this long is kept out of the new path (spheres along it) [s].
    double sweep_s = 60.0;
    /// Search bound of one attempt: each of its four parts (the two greedy probes, the A* stages,
    /// the last greedy search) stops within this many expansions, so an attempt within 4 times it.
    std::size_t max_expansions = 40000;
    std::vector<NoFlyVolume> no_fly; ///< announced during the flight (or at its start)
    /// A static obstacle's re-plan waits while the aircraft is inside the sphere the new path
    /// would keep out (see blocking_obstacles). false: attempted from inside too (as before).
    bool wait_outside_static = true;

    void validate() const
    {
        MMS_CHECK(max_replans >= 0 && max_attempts >= max_replans,
                  "re-planning: max_replans must be >= 0 and max_attempts >= max_replans, got ", max_replans, " and ",
                  max_attempts);
        for (const double v : {min_interval_s, max_detour_offset_m, detour_limit_s, no_fly_margin_m, sweep_s})
            MMS_CHECK(std::isfinite(v) && v >= 0.0,
                      "re-planning: intervals, offsets and margins must be finite and >= 0, got ", v);
        MMS_CHECK(max_expansions >= 1, "re-planning: max_expansions must be >= 1");
        for (const NoFlyVolume& v : no_fly) v.validate();
    }

    /// The first plan's anytime settings `as` with each of an attempt's search parts held to
    /// max_expansions (what an attempt searches with).
    [[nodiscard]] planning::AnytimeSettings bounded(planning::AnytimeSettings as) const noexcept
    {
        as.greedy_probe_expansions = std::min(as.greedy_probe_expansions, max_expansions);
        as.plain_greedy_probe_expansions = std::min(as.plain_greedy_probe_expansions, max_expansions);
        as.total_expansions = std::min(as.total_expansions, max_expansions);
        as.first_path_expansions = std::min(as.first_path_expansions, max_expansions);
        as.search.max_expansions = std::min(as.search.max_expansions, max_expansions);
        return as;
    }
};

/// What a re-plan needs of the mission's first plan: the planner (model, validity, goal, stages)
/// and the verifier's limits and surface. mission::replan_problem builds it from a PlanOutcome.
struct ReplanProblem {
    planning::KinematicModelSettings model;
    planning::TerrainValiditySettings validity;
    planning::GoalRegion goal;
    planning::AnytimeSettings anytime;
    planning::FeasibilityLimits limits;
    const terrain::ElevationGrid* grid = nullptr;     ///< what the planner searches
    const terrain::SourceSurface* surface = nullptr;  ///< what the verifier measures clearance on
    /// The new time limit: default_time_limit_s of the new path in this wind with this margin
    /// (false: the flight's limit stands, e.g. one the user gave).
    bool extend_time_limit = true;
    double wind_speed_mps = 0.0, time_margin_s = 30.0;
};

/// One attempt to re-plan.
struct ReplanEvent {
    double t_s = 0.0;
    std::string reason;   ///< what blocked the path
    bool switched = false;
    std::string outcome;  ///< "switched", or why not ("no path: ...", "rejected by the verifier: ...")
    double remaining_before_m = 0.0; ///< the path in force from the aircraft's path time to its end
    double length_after_m = std::numeric_limits<double>::quiet_NaN(); ///< the new path
    double duration_after_s = std::numeric_limits<double>::quiet_NaN();
    double cpu_s = 0.0, wall_s = 0.0; ///< the search and the checks (thread CPU time, wall time)
    std::size_t expansions = 0;
    double min_clearance_m = std::numeric_limits<double>::quiet_NaN(); ///< the verifier's, on the source surface
    bool feasible = false;
    std::vector<std::string> violations; ///< the verifier's
    /// Least distance of the new path from a known no-fly volume's surface (announced ones as
    /// announced, no margin) [m]; infinity when none is known.
    double no_fly_clearance_m = std::numeric_limits<double>::infinity();
    Vec3 start = Vec3::Zero();
    double time_limit_s = std::numeric_limits<double>::quiet_NaN(); ///< after a switch
};

/// One announced volume over the flight.
struct NoFlyRecord {
    NoFlyVolume volume;
    bool announced = false;
    /// Least distance of the aircraft from its surface after the announcement [m] (< 0: inside).
    double min_distance_m = std::numeric_limits<double>::infinity();
    double min_distance_t_s = std::numeric_limits<double>::quiet_NaN();
    [[nodiscard]] bool violated() const noexcept { return min_distance_m < 0.0; }
};

struct ReplanSummary {
    bool enabled = false; ///< a ReplanProblem was given and max_replans > 0
    int attempts = 0, replans = 0;
    std::vector<ReplanEvent> events;
    std::vector<NoFlyRecord> no_fly;
    std::vector<planning::Path> paths; ///< the paths switched to, in order
    [[nodiscard]] bool no_fly_ok() const noexcept
    {
        return std::none_of(no_fly.begin(), no_fly.end(), [](const NoFlyRecord& r) { return r.violated(); });
    }
};

/// The thread's CPU time [s] (the search runs on the calling thread).
inline double thread_cpu_s() noexcept
{
    timespec ts{};
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

/// Sense & avoid plus re-planning: the ClosedLoop supervisor of a mission (mission::fly).
class ReplanningSenseAndAvoid {
public:
    ReplanningSenseAndAvoid(SenseAndAvoid sense_and_avoid, ReplanSettings settings,
                            std::optional<ReplanProblem> problem = std::nullopt)
        : sa_(std::move(sense_and_avoid)), s_(std::move(settings)), problem_(std::move(problem))
    {
        s_.validate();
        if (problem_)
            MMS_CHECK(problem_->grid != nullptr && problem_->surface != nullptr,
                      "re-planning: the problem needs the planning grid and the source surface");
        sum_.enabled = problem_.has_value() && s_.max_replans > 0;
        for (const NoFlyVolume& v : s_.no_fly) sum_.no_fly.push_back({v});
    }

    [[nodiscard]] const SenseAndAvoid& sense_and_avoid() const noexcept { return sa_; }
    [[nodiscard]] const ReplanSummary& summary() const noexcept { return sum_; }
    [[nodiscard]] guidance::AvoidanceMode mode() const noexcept { return sa_.mode(); }
    [[nodiscard]] std::vector<std::string> columns() const { return sa_.columns(); }
    template <class View>
    void log(const View& v, std::span<double> out)
    {
        sa_.log(v, out);
    }

    /// Every step: sense & avoid's sensing and collision stop, and each announced volume's distance.
    template <class View>
    std::optional<std::string> stop(const View& v)
    {
        const Vec3 p = local_from_ned(v.flight.position_ned);
        for (NoFlyRecord& r : sum_.no_fly) {
            if (v.t_s < r.volume.announced_t_s) continue;
            const double d = (p - r.volume.sphere.centre).norm() - r.volume.sphere.radius_m;
            if (d < r.min_distance_m) {
                r.min_distance_m = d;
                r.min_distance_t_s = v.t_s;
            }
        }
        return sa_.stop(v);
    }

    template <class Ctx>
    void before_solve(Ctx& ctx)
    {
        sa_.before_solve(ctx);
        track_avoidance(ctx.t_s);
        std::vector<std::string> reasons;
        std::vector<planning::NoFlySphere> obstacle_spheres;
        announce(ctx, reasons);
        if (!sum_.enabled) return; // the volumes are still announced and judged
        blocking_obstacles(ctx, reasons, obstacle_spheres);
        if (reasons.empty()) return;
        if (sum_.replans >= s_.max_replans || sum_.attempts >= s_.max_attempts) return;
        if (ctx.t_s - last_attempt_t_ < s_.min_interval_s) return;
        // The obstacles as seen now (the announced volumes are pending since their announcement).
        pending_.insert(pending_.end(), obstacle_spheres.begin(), obstacle_spheres.end());
        attempt(ctx, join(reasons));
    }

private:
    /// The obstacle avoided and when its closest approach was predicted as its avoidance started
    /// (the lingering test).
    void track_avoidance(double t)
    {
        const auto id = sa_.logic().active_obstacle();
        if (sa_.mode() != guidance::AvoidanceMode::avoiding || !id) {
            avoiding_id_.reset();
            return;
        }
        if (avoiding_id_ == id) return;
        avoiding_id_ = id;
        expected_pass_t_ = t;
        for (const guidance::Threat& th : sa_.threats())
            if (th.obstacle_id == *id) expected_pass_t_ = t + std::max(0.0, th.cpa.time_s);
    }

    /// Volumes announced by now: logged once; those the remaining path enters block it.
    template <class Ctx>
    void announce(Ctx& ctx, std::vector<std::string>& reasons)
    {
        for (std::size_t i = 0; i < sum_.no_fly.size(); ++i) {
            NoFlyRecord& r = sum_.no_fly[i];
            if (ctx.t_s < r.volume.announced_t_s) continue;
            const planning::NoFlySphere& v = r.volume.sphere;
            const double d = remaining_distance(ctx, v.centre, Vec3::Zero()) - v.radius_m;
            const bool on_path = d < 0.0;
            if (on_path)
                reasons.push_back(mms::detail::concat(
                    "no-fly volume ", i + 1, " announced at ", guidance::detail::one_decimal(r.volume.announced_t_s),
                    " s on the path (", guidance::detail::one_decimal(-d), " m inside it)"));
            if (r.announced) continue;
            r.announced = true;
            pending_.push_back({v.centre, v.radius_m + s_.no_fly_margin_m});
            known_.push_back(v);
            ctx.events.add(ctx.t_s, "no-fly",
                           mms::detail::concat(
                               "volume ", i + 1, " announced: radius ", guidance::detail::one_decimal(v.radius_m),
                               " m at (", guidance::detail::one_decimal(v.centre.x()), ", ",
                               guidance::detail::one_decimal(v.centre.y()), ", ",
                               guidance::detail::one_decimal(v.centre.z()), "); ",
                               on_path ? mms::detail::concat("the path in force enters it by ",
                                                             guidance::detail::one_decimal(-d), " m (blocked)")
                                       : mms::detail::concat("the path in force passes ",
                                                             guidance::detail::one_decimal(d), " m from its surface")));
        }
    }

    /// Detected obstacles that block the remaining path beyond a local detour.
    template <class Ctx>
    void blocking_obstacles(Ctx& ctx, std::vector<std::string>& reasons, std::vector<planning::NoFlySphere>& spheres)
    {
        const SenseAndAvoidSettings& ss = sa_.settings();
        const Vec3 own_ned = ctx.flight.position_ned, own_v = ctx.flight.velocity_ned;
        for (const guidance::Threat& th : sa_.threats()) {
            const Vec3 centre = local_from_ned(own_ned + th.relative_ned);
            const Vec3 vel = local_from_ned(th.relative_velocity_ned + own_v);
            const double protect = th.radius_m + (ss.modes.protection == guidance::Protection::well_clear
                                                      ? ss.modes.well_clear.horizontal_m
                                                      : ss.modes.safety_radius_m);
            const double d = remaining_distance(ctx, centre, vel);
            if (d >= protect) continue;
            // The obstacle's own size decides, not the protection's: under well clear every
            // intruder's passing distance (745 m) would count as large.
            const double pass = th.radius_m + ss.cone_margin * ss.modes.safety_radius_m;
            const bool large = pass > s_.max_detour_offset_m;
            const bool lingering = avoiding_id_ == th.obstacle_id && ctx.t_s - expected_pass_t_ >= s_.detour_limit_s;
            if (!large && !lingering) continue;
            // Kept out at the protection's passing distance (as the cone passes it).
            const double keep = th.radius_m + ss.modes.passing_margin_m(ss.cone_margin);
            // Inside a static obstacle's kept-out sphere the planner refuses the start ("inside a
            // no-fly sphere"): wait until outside. Not a plan from the predicted exit point: the
            // switch starts the new path at the aircraft, and the local avoidance is flying it out
            // (the cone passes at about that distance). Why: in a headwind the default mission's
            // obstacle, avoided past the limit, was re-planned from 280-285 m of its centre and
            // failed (7 of 34 windy flights, docs/wind_matrix.md section 4c).
            if (s_.wait_outside_static && !th.moving && th.relative_ned.norm() < keep) {
                if (waiting_id_ != th.obstacle_id)
                    ctx.events.add(ctx.t_s, "replan",
                                   mms::detail::concat(
                                       "waiting: obstacle ", th.obstacle_id, " blocks the path (",
                                       large ? "too large for a local detour" : "still avoided",
                                       "), but the aircraft is ", guidance::detail::one_decimal(th.relative_ned.norm()),
                                       " m from its centre, inside the ", guidance::detail::one_decimal(keep),
                                       " m a new path keeps out: re-planned once outside"));
                waiting_id_ = th.obstacle_id;
                continue;
            }
            if (waiting_id_ == th.obstacle_id) waiting_id_.reset();
            reasons.push_back(mms::detail::concat(
                "obstacle ", th.obstacle_id, " blocks the path (", guidance::detail::one_decimal(d),
                " m from its centre, protected radius ", guidance::detail::one_decimal(protect), " m): ",
                large ? mms::detail::concat("a detour would pass ", guidance::detail::one_decimal(pass),
                                            " m from its centre, beyond ", s_.max_detour_offset_m, " m")
                      : mms::detail::concat("still avoided ", guidance::detail::one_decimal(ctx.t_s - expected_pass_t_),
                                            " s after the closest approach predicted, still on the path")));
            // Its track over sweep_s (one sphere when static).
            const double speed = vel.norm();
            const int n =
                speed * s_.sweep_s > 0.5 * keep ? static_cast<int>(std::ceil(speed * s_.sweep_s / (0.5 * keep))) : 0;
            for (int k = 0; k <= n; ++k) spheres.push_back({centre + (n > 0 ? s_.sweep_s * k / n : 0.0) * vel, keep});
        }
    }

    /// Least distance from the remaining path (from the aircraft's path time on) to a point that
    /// moves at `vel` from `centre` now, each path sample compared with where the point is when the
    /// aircraft gets there (path time taken for flight time).
    template <class Ctx>
    static double remaining_distance(const Ctx& ctx, const Vec3& centre, const Vec3& vel)
    {
        const auto& pr = ctx.path_reference;
        const double tp = pr.path_time(ctx.t_s);
        double best = std::numeric_limits<double>::infinity();
        for (const planning::Waypoint& w : pr.path().dense())
            if (w.t_s >= tp) best = std::min(best, (w.position - (centre + (w.t_s - tp) * vel)).norm());
        return best;
    }

    /// Length of the path in force from path time tp to its end [m].
    static double remaining_length(const planning::Path& p, double tp)
    {
        const auto& d = p.dense();
        double len = 0.0;
        for (std::size_t i = 0; i + 1 < d.size(); ++i)
            if (d[i + 1].t_s > tp) len += (d[i + 1].position - d[i].position).norm();
        return len;
    }

    static std::string join(const std::vector<std::string>& v)
    {
        std::string s;
        for (const auto& x : v) s += (s.empty() ? "" : "; ") + x;
        return s;
    }

    using Planner = planning::Replanner<planning::KinematicModel, planning::TerrainValidity>;

    template <class Ctx>
    void attempt(Ctx& ctx, std::string reason)
    {
        const ReplanProblem& pb = *problem_;
        ++sum_.attempts;
        last_attempt_t_ = ctx.t_s;
        ReplanEvent e;
        e.t_s = ctx.t_s;
        e.reason = std::move(reason);
        e.remaining_before_m = remaining_length(ctx.path_reference.path(), ctx.path_reference.path_time(ctx.t_s));
        const Vec3 p = local_from_ned(ctx.flight.position_ned), v = local_from_ned(ctx.flight.velocity_ned);
        e.start = p;
        const planning::KinematicModel model(pb.model);
        const double climb = v.head<2>().norm() > 0.0 ? std::atan2(v.z(), v.head<2>().norm()) : 0.0;
        const planning::KinematicModel::State start{
            p, std::atan2(v.y(), v.x()),
            std::clamp(climb, -pb.model.max_descent_rad.value_or(pb.model.max_climb_rad), pb.model.max_climb_rad)};
        const double cpu0 = thread_cpu_s();
        const auto w0 = std::chrono::steady_clock::now();
        std::optional<planning::AnytimeResult<planning::KinematicModel>> r;
        std::vector<planning::NoFlySphere> adding;
        adding.swap(pending_); // known to the planner from now on, whatever the attempt gives
        try {
            if (!planner_) {
                planner_.emplace(model, planning::TerrainValidity(*pb.grid, pb.validity), s_.bounded(pb.anytime));
                planner_->set_goal(pb.goal);
            }
            r = planner_->replan(start, adding);
        } catch (const Error& err) {
            e.outcome = mms::detail::concat("no path: ", err.what());
        }
        if (r) {
            e.expansions = r->expansions;
            if (!*r) {
                e.outcome = mms::detail::concat("no path: the search ", planning::to_string(r->best.status), " after ",
                                                r->expansions, " expansions");
            } else {
                const planning::FeasibilityReport rep =
                    planning::verify_path(r->best.path, *pb.surface, pb.limits, p, pb.goal);
                e.feasible = rep.feasible;
                e.violations = rep.violations;
                e.min_clearance_m = rep.min_clearance_m;
                e.length_after_m = r->best.path.length();
                e.duration_after_s = r->best.path.duration();
                for (const planning::NoFlySphere& k : known_)
                    for (const planning::Waypoint& w : r->best.path.dense())
                        e.no_fly_clearance_m =
                            std::min(e.no_fly_clearance_m, (w.position - k.centre).norm() - k.radius_m);
                if (!rep.feasible)
                    e.outcome = "rejected by the verifier: " + join(rep.violations);
                else if (e.no_fly_clearance_m < 0.0)
                    e.outcome = "rejected: the new path enters a no-fly volume";
                else
                    switch_to(ctx, std::move(r->best.path), e);
            }
        }
        e.cpu_s = thread_cpu_s() - cpu0;
        e.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - w0).count();
        ctx.events.add(ctx.t_s, "replan",
                       mms::detail::concat(e.switched ? "switched" : "failed", ": ", e.reason, "; ", e.outcome, " (",
                                           e.expansions, " expansions, ", guidance::detail::one_decimal(1e3 * e.cpu_s),
                                           " ms CPU)"));
        sum_.events.push_back(std::move(e));
    }

    template <class Ctx>
    void switch_to(Ctx& ctx, planning::Path path, ReplanEvent& e)
    {
        const ReplanProblem& pb = *problem_;
        paths_.push_back(std::move(path));
        const planning::Path& now = paths_.back();
        ctx.path_reference.switch_path(now, ctx.t_s, 0.0);
        ctx.path_reference.fill(ctx.t_s, ctx.flight.position_ned, ctx.controller.steps(), ctx.controller.dt(),
                                ctx.reference);
        sa_.path_switched();
        // The new end, as the first limit was set (the new path's duration in the headwind, plus
        // the margin), never before the old one.
        if (pb.extend_time_limit)
            ctx.time_limit_s =
                std::max(ctx.time_limit_s, ctx.t_s + default_time_limit_s(now, pb.wind_speed_mps, pb.time_margin_s));
        ++sum_.replans;
        sum_.paths.push_back(now);
        e.switched = true;
        e.time_limit_s = ctx.time_limit_s;
        e.outcome =
            mms::detail::concat("switched to path ", sum_.replans, " (", guidance::detail::one_decimal(now.length()),
                                " m, verifier feasible, min clearance ",
                                guidance::detail::one_decimal(e.min_clearance_m), " m on the source)");
    }

    SenseAndAvoid sa_;
    ReplanSettings s_;
    std::optional<ReplanProblem> problem_;
    std::optional<Planner> planner_;
    std::deque<planning::Path> paths_; ///< the paths in force after each switch (stable addresses)
    std::vector<planning::NoFlySphere> pending_; ///< spheres not yet given to the planner
    std::vector<planning::NoFlySphere> known_;   ///< announced volumes as announced (the new path's check)
    ReplanSummary sum_;
    double last_attempt_t_ = -std::numeric_limits<double>::infinity();
    std::optional<int> avoiding_id_;
    double expected_pass_t_ = 0.0;
    std::optional<int> waiting_id_; ///< the obstacle whose re-plan waits for the aircraft to leave its sphere
};

} // namespace mms::mission
