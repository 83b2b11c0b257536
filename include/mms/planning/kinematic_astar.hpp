// mms/planning/kinematic_astar.hpp — Kinematic A* (paper section 2, eq. 1-4): a graph search whose
// successors are the vehicle model integrated for one step under each command of a finite set,
// so every path it returns is flyable by construction.
//
// Our choices where the paper is silent: duplicates are detected by hashing states onto a
// lattice (position cell, altitude cell, heading bin, optional model coordinate), one node per
// cell (Hybrid-A* style: the continuous state is kept, not snapped); the goal test is made when
// a node is expanded; the search is bounded by max_expansions and an optional time budget.
#pragma once

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "mms/core/angles.hpp"
#include "mms/core/error.hpp"
#include "mms/planning/concepts.hpp"
#include "mms/planning/detail/lattice_table.hpp"
#include "mms/planning/detail/search_core.hpp"
#include "mms/planning/dubins_shot.hpp"
#include "mms/planning/goal_region.hpp"
#include "mms/planning/path.hpp"
#include "mms/planning/plan_result.hpp"
#include "mms/planning/search_costs.hpp"
#include "mms/planning/terrain_validity.hpp"

namespace mms::planning {

/// Duplicate-detection lattice: two states in the same cell are the same search node.
struct LatticeSettings {
    double cell_m = 50.0;          ///< horizontal cell size
    double altitude_cell_m = 10.0; ///< vertical cell size
    int heading_bins = 36;         ///< bins over [0, 2 pi)
};

struct SearchSettings {
    LatticeSettings lattice;
    std::size_t max_expansions = 200000;
    std::optional<double> time_budget_s; ///< off by default: a time budget is machine-dependent
    double densify_dt_s = 0.25;          ///< spacing of Path::dense() samples (at most)
    std::size_t reserve_nodes = std::size_t{1} << 15; ///< initial capacity of the containers
    /// The analytic expansion to the goal (dubins_shot.hpp), off by default. Used when the model
    /// states max_turn_rate() and max_climb_angle() and the validity has chord_valid().
    DubinsShotSettings shot;
};

/// The result of KA*: status, statistics, and when found the path, its states, its commands
/// (commands[i] takes states[i] to states[i + 1]) and its cost (sum of edge costs).
template <VehicleModel M>
struct PlanResult {
    PlanStatus status = PlanStatus::exhausted;
    SearchStats stats;
    Path path;
    std::vector<typename M::State> states;
    std::vector<typename M::Command> commands;
    double cost = 0.0;
    /// When the search ended with a Dubins shot: its length (m) and cost (already in `cost`);
    /// `path` then goes on past states.back() along the shot, which has no model commands.
    double shot_length_m = 0.0;
    double shot_cost = 0.0;

    explicit operator bool() const noexcept { return status == PlanStatus::found; }
};

/// The planner over vehicle model M (VehicleModel), cost functional Cost (SearchCost) and
/// validity test Valid (Validity). The parameters are checked by one static_assert each, not in
/// the template head: behind class template argument deduction (`KinematicAStar p(model, ...)`)
/// a constrained head makes clang say only "no viable constructor or deduction guide", while a
/// static_assert makes g++ and clang both name the concept and the member it misses.
template <class M, class Cost = AStarCost, class Valid = TerrainValidity>
class KinematicAStar {
    static_assert(VehicleModel<M>,
                  "KinematicAStar: the model does not model mms::planning::VehicleModel (State, Command, commands(), "
                  "step(s, c), propagate(s, c, t), step_time(), position/heading/climb_angle/speed(s): "
                  "mms/planning/concepts.hpp)");
    static_assert(!VehicleModel<M> || SearchCost<Cost, M>,
                  "KinematicAStar: the cost does not model mms::planning::SearchCost (edge_cost(m, s, c, s, goal), "
                  "priority(m, s, c, g, goal), static replace_cheaper_duplicates: mms/planning/concepts.hpp)");
    static_assert(!VehicleModel<M> || Validity<Valid, M>,
                  "KinematicAStar: the validity does not model mms::planning::Validity (point_valid(p), "
                  "transition_valid(m, s, c, s): mms/planning/concepts.hpp)");
    // The optional capabilities each declares have their concept's signature (one message each).
    static_assert(detail::VehicleCapabilities<M>::checked && detail::ValidityCapabilities<Valid>::checked &&
                  detail::CostCapabilities<Cost>::checked);

public:
    using Model = M;
    using State = typename M::State;
    using Command = typename M::Command;
    using Result = PlanResult<M>;

    /// Throws mms::Error on bad settings or an empty command set.
    KinematicAStar(M model, Cost cost, Valid validity, const SearchSettings& settings = {})
        : model_(std::move(model)), cost_(std::move(cost)), validity_(std::move(validity)), settings_(settings)
    {
        const LatticeSettings& l = settings_.lattice;
        require_positive(l.cell_m, "KA* lattice cell_m");
        require_positive(l.altitude_cell_m, "KA* lattice altitude_cell_m");
        MMS_CHECK(l.heading_bins >= 1, "KA* lattice heading_bins must be >= 1, got ", l.heading_bins);
        MMS_CHECK(settings_.max_expansions >= 1, "KA* max_expansions must be >= 1");
        if (settings_.time_budget_s) require_positive(*settings_.time_budget_s, "KA* time_budget_s");
        require_positive(settings_.densify_dt_s, "KA* densify_dt_s");
        MMS_CHECK(settings_.shot.goal_inset >= 0.0 && settings_.shot.goal_inset < 1.0,
                  "KA* shot.goal_inset must be in [0, 1), got ", settings_.shot.goal_inset);
        require_positive(static_cast<double>(model_.step_time()), "vehicle model step_time()");
        MMS_CHECK(std::ranges::size(model_.commands()) > 0, "KA*: the vehicle model has no commands");
        inv_cell_ = 1.0 / l.cell_m;
        inv_alt_cell_ = 1.0 / l.altitude_cell_m;
        inv_bin_ = l.heading_bins / two_pi;
        reserve(settings_.reserve_nodes);
    }

    const M& model() const noexcept { return model_; }
    const Cost& cost() const noexcept { return cost_; }
    const Valid& validity() const noexcept { return validity_; }
    const SearchSettings& settings() const noexcept { return settings_; }

    /// Plans from `start` into `goal`. Throws mms::Error when the start or the goal position is
    /// not finite or not valid (outside the map, below terrain + h_min, above the ceiling);
    /// otherwise returns a result whose status says how the search ended. Reuses its
    /// containers between calls, so repeated planning does not allocate once warmed up.
    Result plan(const State& start, const GoalRegion& goal)
    {
        const auto t0 = std::chrono::steady_clock::now();
        goal.validate();
        const Vec3 p0 = model_.position(start);
        MMS_CHECK(p0.allFinite(), "KA*: start position is not finite (", p0.x(), ", ", p0.y(), ", ", p0.z(), ")");
        const double chi0 = static_cast<double>(model_.heading(start));
        MMS_CHECK(std::isfinite(chi0), "KA*: start heading is not finite, got ", chi0, " rad at (", p0.x(), ", ",
                  p0.y(), ", ", p0.z(), ")");
        if constexpr (VehicleCeiling<M>) {
            const double top = model_.max_altitude(); // the vehicle's own ceiling
            MMS_CHECK(p0.z() <= top, "KA*: start altitude ", p0.z(),
                      " m is above the vehicle's ceiling max_altitude() = ", top, " m");
            MMS_CHECK(goal.position.z() - goal.altitude_tolerance_m <= top, "KA*: goal altitude ", goal.position.z(),
                      " m is above the vehicle's ceiling max_altitude() = ", top, " m");
        }
        if (!validity_.point_valid(p0))
            fail("KA*: start (", p0.x(), ", ", p0.y(), ", ", p0.z(), ") is invalid", why(p0));
        if (!validity_.point_valid(goal.position))
            fail("KA*: goal (", goal.position.x(), ", ", goal.position.y(), ", ", goal.position.z(), ") is invalid",
                 why(goal.position));

        if constexpr (PreparesForGoal<Cost, M, Valid>)
            cost_.prepare(model_, validity_, goal, p0); // e.g. the per-goal terrain heuristic table
        Result result;
        origin_ = p0 - Vec3(0.5 * settings_.lattice.cell_m, 0.5 * settings_.lattice.cell_m,
                            0.5 * settings_.lattice.altitude_cell_m);
        const auto commands = model_.commands();
        const std::size_t n_commands = std::ranges::size(commands);
        SearchStats& st = result.stats;
        std::optional<DubinsShot> shot;
        auto is_goal = [&](const typename Core::Node& n) {
            if (goal.contains(model_.position(n.data), model_.heading(n.data))) return true;
            if (settings_.shot.every == 0 || st.expansions % settings_.shot.every != 0) return false;
            shot = try_shot(n.data, goal);
            return shot.has_value();
        };
        auto expand = [&](std::uint32_t parent) {
            const State s = core_.node(parent).data;
            const double g = core_.node(parent).g;
            for (std::size_t ci = 0; ci < n_commands; ++ci) {
                const Command& c = commands[ci];
                ++st.generated;
                State child = model_.step(s, c);
                const detail::LatticeKey key = key_of(child);
                detail::LatticeTable::Slot* cs = core_.find(key);
                if (cs != nullptr && (cs->closed || !Cost::replace_cheaper_duplicates)) {
                    ++st.duplicates;
                    continue;
                }
                const double gc = g + static_cast<double>(cost_.edge_cost(model_, s, c, child, goal));
                if (cs != nullptr && gc >= core_.g_of(cs)) {
                    ++st.duplicates;
                    continue;
                }
                if (!validity_.transition_valid(model_, s, c, child)) {
                    ++st.invalid;
                    continue;
                }
                const double f = static_cast<double>(cost_.priority(model_, child, c, gc, goal));
                core_.push(cs, key, std::move(child), parent, static_cast<std::uint32_t>(ci), gc, f);
            }
        };
        const detail::SearchLimits lim{settings_.max_expansions, settings_.time_budget_s};
        const auto goal_node = core_.run(start, key_of(start), 0.0, lim, st, result.status, is_goal, expand);
        if (goal_node) build(*goal_node, result);
        if (goal_node && shot) append_shot(*shot, goal, result);
        st.time_s = seconds_since(t0);
        return result;
    }

    /// The lattice cell of a state (exposed for tests and users' own duplicate analyses).
    /// Cells are anchored so that the last start planned from sits at a cell centre.
    detail::LatticeKey key_of(const State& s) const
    {
        const Vec3 p = Vec3(model_.position(s)) - origin_;
        detail::LatticeKey k;
        k.i = cell(p.x() * inv_cell_);
        k.j = cell(p.y() * inv_cell_);
        k.k = cell(p.z() * inv_alt_cell_);
        const int bins = settings_.lattice.heading_bins;
        // Heading bins centred on 0, 2 pi / bins, ...: a straight course stays in its bin.
        int h = static_cast<int>(std::floor(wrap_two_pi(static_cast<double>(model_.heading(s))) * inv_bin_ + 0.5));
        k.h = h >= bins ? h - bins : h;
        if constexpr (ExtraLatticeKey<M>) k.extra = static_cast<std::int32_t>(model_.extra_key(s));
        return k;
    }

private:
    using Core = detail::SearchCore<State>;
    static std::int32_t cell(double x) noexcept
    {
        const double f = std::floor(x);
        constexpr double lim = 2.0e9;
        return static_cast<std::int32_t>(std::clamp(f, -lim, lim));
    }
    static double seconds_since(std::chrono::steady_clock::time_point t0) noexcept
    {
        return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    }
    std::string why(const Vec3& p) const
    {
        if constexpr (ExplainsPoint<Valid>) {
            std::string w = validity_.explain(p);
            return w.empty() ? w : ": " + w;
        } else {
            return {};
        }
    }
    void reserve(std::size_t n) { core_.reserve(n); }

    /// A valid Dubins shot from s into the goal, when the model and validity allow one.
    std::optional<DubinsShot> try_shot(const State& s, const GoalRegion& goal) const
    {
        if constexpr (TurnRateLimit<M> && ClimbLimit<M> && ChecksChords<Valid>) {
            const Vec3 p = model_.position(s);
            if (goal.horizontal_distance(p) > settings_.shot.range_m) return std::nullopt;
            double up = static_cast<double>(model_.max_climb_angle());
            double down = up;
            if constexpr (DescentLimit<M>) down = -static_cast<double>(model_.min_climb_angle());
            double r = static_cast<double>(model_.speed(s)) / static_cast<double>(model_.max_turn_rate());
            if constexpr (ReportsAirspeed<M>) {
                // In wind the shot's circles and slope are over the ground, flyable on every
                // course in the strongest wind W = (k - 1) V: downwind, where an air turn at V/R
                // is the widest ground turn, R (V + W)^2 / V^2, and a climb the shallowest,
                // tan = V sin(gamma) / (V cos(gamma) + W).
                if (const double k = wind_factor(); k > 1.0) {
                    r = static_cast<double>(model_.airspeed(s)) / static_cast<double>(model_.max_turn_rate()) * k * k;
                    up = std::atan(std::sin(up) / (std::cos(up) + k - 1.0));
                    down = std::atan(std::sin(down) / (std::cos(down) + k - 1.0));
                }
            }
            auto shot = dubins_shot(p, static_cast<double>(model_.heading(s)), goal, r, up, down, settings_.shot);
            if (shot && dubins_shot_clear(*shot, settings_.shot, [&](const Vec3& a, const Vec3& b, double dev) {
                    return validity_.chord_valid(a, b, dev);
                }))
                return shot;
        }
        return std::nullopt;
    }
    /// The model's ground_speed_factor() when it flies in a wind it can tell the shot about
    /// (airspeed() and wind_field()), else 1: the still-air shot.
    double wind_factor() const
    {
        if constexpr (ShotKnowsWind<M>)
            return static_cast<double>(model_.ground_speed_factor());
        else
            return 1.0;
    }

    /// The shot's cost under Cost (its length when Cost has no segment_cost).
    double shot_cost(const DubinsShot& shot) const
    {
        if constexpr (CostsSegments<Cost>) {
            // Turning on the arcs and loops (|u| = 1 at most), climbing at gamma throughout.
            const double lh = shot.horizontal_length(), c = std::cos(shot.gamma);
            const double turning = (lh - shot.planar.length_m[1] * (shot.planar.word[1] == DubinsPath::Seg::S)) / c;
            double w = 0.0;
            if constexpr (ClimbLimit<M>) w = std::abs(shot.gamma) / static_cast<double>(model_.max_climb_angle());
            if constexpr (DescentLimit<M>)
                if (shot.gamma < 0.0) w = std::abs(shot.gamma / static_cast<double>(model_.min_climb_angle()));
            return cost_.segment_cost(turning, 1.0, w) + cost_.segment_cost(shot.length() - turning, 0.0, w);
        } else {
            return shot.length();
        }
    }
    /// Extends the result's path along the shot (samples at most densify_dt apart in time) and
    /// adds its length and cost.
    void append_shot(const DubinsShot& shot, const GoalRegion& goal, Result& r) const
    {
        if constexpr (ReportsAirspeed<M> && FliesInWindField<M>)
            if (wind_factor() > 1.0) return append_shot_in_wind(shot, r);
        const double v = static_cast<double>(model_.speed(r.states.back()));
        const double lh = shot.horizontal_length(), c = std::cos(shot.gamma);
        std::vector<Waypoint> wps = r.path.waypoints(), dense = r.path.dense();
        const double t0 = wps.back().t_s;
        auto sample = [&](double s) {
            Waypoint w;
            w.position = shot.position_at(s, &w.chi);
            w.t_s = t0 + s / c / v;
            w.gamma = shot.gamma;
            w.speed = v;
            return w;
        };
        const int n_dense = std::max(1, static_cast<int>(std::ceil(lh / c / v / settings_.densify_dt_s)));
        const int n_wp = std::max(1, static_cast<int>(std::ceil(lh / c / v / model_.step_time())));
        for (int k = 1; k <= n_dense; ++k) dense.push_back(sample(k * lh / n_dense));
        for (int k = 1; k <= n_wp; ++k) wps.push_back(sample(k * lh / n_wp));
        r.shot_length_m = shot.length();
        r.shot_cost = shot_cost(shot);
        (void)goal;
        r.cost += r.shot_cost;
        r.path = Path(std::move(wps), std::move(dense));
    }

    /// append_shot in wind: each sample's ground speed from the wind triangle at the model's
    /// airspeed in the wind there, the times integrated along the shot (trapezoid in 1 / Vg over
    /// the dense samples, at most densify_dt apart at the slowest ground speed V - max |W|), the
    /// waypoints every m-th dense sample; the cost on the air-mass distance V t of the turning
    /// and the straight pieces.
    void append_shot_in_wind(const DubinsShot& shot, Result& r) const
    {
        const double v = static_cast<double>(model_.airspeed(r.states.back()));
        const double lh = shot.horizontal_length(), c = std::cos(shot.gamma);
        const double slowest = v * (2.0 - wind_factor());
        std::vector<Waypoint> wps = r.path.waypoints(), dense = r.path.dense();
        const double t0 = wps.back().t_s;
        const int n_wp = std::max(1, static_cast<int>(std::ceil(lh / c / slowest / model_.step_time())));
        const int per_wp = std::max(1, static_cast<int>(std::ceil(model_.step_time() / settings_.densify_dt_s)));
        const int n = n_wp * per_wp;
        // Pieces of the planar word: turning unless on a straight middle piece.
        const auto& pl = shot.planar;
        const bool straight_mid = pl.word[1] == DubinsPath::Seg::S;
        const double s0 = pl.length_m[0], s1 = pl.length_m[0] + pl.length_m[1];
        auto sample = [&](double s) {
            Waypoint w;
            w.position = shot.position_at(s, &w.chi);
            w.gamma = shot.gamma;
            w.wind = model_.wind_field().at(w.position);
            const Vec3 d(std::cos(w.gamma) * std::cos(w.chi), std::cos(w.gamma) * std::sin(w.chi), std::sin(w.gamma));
            w.speed = ground_speed_along(d, v, w.wind);
            return w;
        };
        Waypoint prev = dense.back();
        prev.speed = sample(0.0).speed; // the shot's first point flies the shot's slope
        // Where the pieces meet, 1 / Vg has a kink (a turn's ground speed changes with its course, a
        // straight's does not): the trapezoid is split there, or its error is first order in the
        // sample spacing (up to 7e-4 of the airspeed across a junction, V 20, W 8 m/s).
        const double knots[] = {s0, s1, pl.length()};
        double t = t0, t_turn = 0.0, t_straight = 0.0;
        for (int k = 1; k <= n; ++k) {
            const double s = k * lh / n;
            Waypoint w = sample(s);
            double dt = 0.0, from = s - lh / n, inv_from = 1.0 / prev.speed;
            for (const double knot : knots)
                if (knot > from && knot < s) {
                    const double inv = 1.0 / sample(knot).speed;
                    dt += 0.5 * (knot - from) / c * (inv_from + inv);
                    from = knot;
                    inv_from = inv;
                }
            dt += 0.5 * (s - from) / c * (inv_from + 1.0 / w.speed);
            t += dt;
            const double mid = s - 0.5 * lh / n;
            (straight_mid && mid > s0 && mid < s1 ? t_straight : t_turn) += dt;
            w.t_s = t;
            dense.push_back(w);
            if (k % per_wp == 0) wps.push_back(w);
            prev = w;
        }
        r.shot_length_m = shot.length();
        double w_abs = std::abs(shot.gamma) / static_cast<double>(model_.max_climb_angle());
        if constexpr (DescentLimit<M>)
            if (shot.gamma < 0.0) w_abs = std::abs(shot.gamma / static_cast<double>(model_.min_climb_angle()));
        if constexpr (CostsSegments<Cost>)
            r.shot_cost = cost_.segment_cost(v * t_turn, 1.0, w_abs) + cost_.segment_cost(v * t_straight, 0.0, w_abs);
        else
            r.shot_cost = shot.length();
        r.cost += r.shot_cost;
        r.path = Path(std::move(wps), std::move(dense));
    }

    void build(std::uint32_t last, Result& r) const
    {
        std::vector<std::uint32_t> chain;
        core_.chain(last, chain);
        const auto commands = model_.commands();
        const double T = model_.step_time();
        const int sub = std::max(1, static_cast<int>(std::ceil(T / settings_.densify_dt_s - 1e-9)));
        r.states.reserve(chain.size());
        r.commands.reserve(chain.size() - 1);
        std::vector<Waypoint> wps, dense;
        wps.reserve(chain.size());
        dense.reserve((chain.size() - 1) * sub + 1);
        for (std::size_t i = 0; i < chain.size(); ++i) {
            const auto& n = core_.node(chain[i]);
            r.states.push_back(n.data);
            wps.push_back(waypoint(n.data, i * T));
            if (i == 0) {
                dense.push_back(wps.back());
                continue;
            }
            const Command& c = commands[n.tag];
            r.commands.push_back(c);
            const State& from = core_.node(chain[i - 1]).data;
            for (int k = 1; k < sub; ++k)
                dense.push_back(waypoint(model_.propagate(from, c, k * T / sub), (i - 1) * T + k * T / sub));
            dense.push_back(wps.back());
        }
        r.cost = core_.node(last).g;
        r.path = Path(std::move(wps), std::move(dense));
    }
    Waypoint waypoint(const State& s, double t) const
    {
        Waypoint w;
        w.t_s = t;
        w.position = model_.position(s);
        w.chi = model_.heading(s);
        w.gamma = model_.climb_angle(s);
        w.speed = model_.speed(s);
        if constexpr (ReportsWind<M>) w.wind = model_.wind(s);
        return w;
    }

    M model_;
    Cost cost_;
    Valid validity_;
    SearchSettings settings_;
    double inv_cell_ = 1.0, inv_alt_cell_ = 1.0, inv_bin_ = 1.0;
    Vec3 origin_ = Vec3::Zero();
    Core core_;
};

} // namespace mms::planning
