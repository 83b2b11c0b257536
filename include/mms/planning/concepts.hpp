// mms/planning/concepts.hpp — the plug-in points of the path planner (paper section 2): the
// vehicle kinematic model KA* expands (eq. 1 is one such model), the search cost functional
// (eq. 2-4 or an A* cost-to-come) and the validity test of a motion (map, clearance, ceiling).
//
// Each concept is built from small detail:: pieces so that a user's model that lacks something
// fails at the planner's declaration with the name of the missing piece.
#pragma once

#include <concepts>
#include <cstddef>
#include <ranges>
#include <type_traits>

#include "mms/core/frames.hpp"

namespace mms::planning {

struct GoalRegion;

namespace detail {

template <class M>
concept HasStateAndCommand = requires {
    typename M::State;
    typename M::Command;
} && std::copyable<typename M::State> && std::copyable<typename M::Command>;

/// A finite, indexable set of commands the search tries from every state. KA* stores command
/// INDICES in its nodes and looks them up again later, so commands() must return the same
/// commands in the same order on every call (a stored member, not a freshly shuffled list).
template <class M>
concept HasCommandSet = requires(const M& m) {
    { m.commands() } -> std::ranges::random_access_range;
    { std::ranges::size(m.commands()) } -> std::convertible_to<std::size_t>;
    { *std::ranges::begin(m.commands()) } -> std::convertible_to<const typename M::Command&>;
};

/// step(s, c): the state after one model step under c; propagate(s, c, t): the state t seconds
/// into that step, t in [0, step_time()], with step(s, c) == propagate(s, c, step_time()) and
/// propagate(s, c, 0) at s's position. KA* calls propagate only from states it reached at a step
/// end (the start or a step() result), never from a mid-step state; what it needs from the
/// result is that its waypoint quantities are those of the real motion at t, because the
/// densified path and TerrainValidity's clearance along the arc are built from them.
template <class M>
concept Propagates = requires(const M& m, const typename M::State& s,
                              const typename M::Command& c, double t) {
    { m.step(s, c) } -> std::same_as<typename M::State>;
    { m.propagate(s, c, t) } -> std::same_as<typename M::State>;
    { m.step_time() } -> std::convertible_to<double>;
};

/// What a waypoint (X, Y, Z, gamma, chi, V) of the paper needs from a state.
template <class M>
concept ReportsWaypoint = requires(const M& m, const typename M::State& s) {
    { m.position(s) } -> std::convertible_to<Vec3>;
    { m.heading(s) } -> std::convertible_to<double>;     // course chi, rad from north to east
    { m.climb_angle(s) } -> std::convertible_to<double>; // gamma, rad, positive up
    { m.speed(s) } -> std::convertible_to<double>;       // V, m/s
};

} // namespace detail

/// What KA* expands: `State` and `Command` (copyable), `commands()` (finite, stable order),
/// `step(s, c)`, `propagate(s, c, t)` and `step_time()` (one step and points within it), and
/// the waypoint quantities `position` (local frame, z up), `heading` (course, rad from north
/// towards east), `climb_angle` (rad, up positive) and `speed` (m/s) of the motion itself.
/// mms::testing::check_vehicle_model (mms/testing/vehicle_model_contract.hpp) checks these rules.
/// Capabilities detected where used:
///   `max_acceleration(command)`: a bound on |d^2 p / dt^2| within a step. Optional for KA*
///   itself but REQUIRED by the default validity, TerrainValidity (its clearance bound along the
///   arc: see BoundedAcceleration); a model without it must come with its own Validity;
///   `max_climb_angle()` (sharpens the A* heuristic), `extra_key(state) -> int` (one more lattice
///   coordinate for duplicate detection, e.g. a bank-angle bin), `max_altitude()` (the vehicle's
///   ceiling, m: KA* refuses a start or goal above it); for the verifier (StatesLimits in
///   feasibility.hpp) `max_turn_rate()`, `min_speed()` / `max_speed()`, `min_climb_angle()`.
template <class M>
concept VehicleModel = detail::HasStateAndCommand<M> && detail::HasCommandSet<M> &&
                       detail::Propagates<M> && detail::ReportsWaypoint<M>;

/// A model whose motions have a known acceleration bound, so the arc between two sampled
/// positions stays within a*tau^2/8 of the chord (what makes TerrainValidity conservative).
template <class M>
concept BoundedAcceleration = VehicleModel<M> && requires(const M& m, const typename M::Command& c) {
    { m.max_acceleration(c) } -> std::convertible_to<double>;
};

/// A command with the paper's two components: u (turn, chi_dot = (V/R) u) and w (climb,
/// gamma = gamma_max w), each in [-1, 1]. GreedyPaperCost (eq. 2-4) weighs exactly these.
template <class C>
concept PaperCommand = requires(const C& c) {
    { c.u } -> std::convertible_to<double>;
    { c.w } -> std::convertible_to<double>;
};

/// The search functional. edge_cost accumulates along a path (the result's cost);
/// priority orders the open list (lower first). replace_cheaper_duplicates: whether a state
/// reaching an open lattice cell with a lower accumulated cost replaces it (A*), or the first
/// arrival keeps the cell (greedy best-first).
template <class C, class M>
concept SearchCost = VehicleModel<M> &&
    requires(const C& cost, const M& m, const typename M::State& s, const typename M::Command& c,
             double g, const GoalRegion& goal) {
        { cost.edge_cost(m, s, c, s, goal) } -> std::convertible_to<double>;
        { cost.priority(m, s, c, g, goal) } -> std::convertible_to<double>;
        { C::replace_cheaper_duplicates } -> std::convertible_to<bool>;
    };

/// The validity of points (start, goal) and of whole motions (the arc of one step).
/// Optional: `explain(point) -> std::string` says why a point is invalid (error messages).
template <class V, class M>
concept Validity = VehicleModel<M> &&
    requires(const V& v, const M& m, const typename M::State& s, const typename M::Command& c,
             const Vec3& p) {
        { v.point_valid(p) } -> std::convertible_to<bool>;
        { v.transition_valid(m, s, c, s) } -> std::convertible_to<bool>;
    };

} // namespace mms::planning
