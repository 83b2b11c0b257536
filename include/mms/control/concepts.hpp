// mms/control/concepts.hpp — the controller plug-in point of mission::ClosedLoop: exactly what the
// loop calls on its controller, so the NMPC (control/nmpc.hpp) and a conventional autopilot
// (control/l1_tecs.hpp) fly in the same loop with the same plant, reference and wind estimate.
#pragma once

#include <concepts>
#include <cstdint>
#include <type_traits>

#include "mms/control/command_profile.hpp"
#include "mms/control/flight_sample.hpp"
#include "mms/dynamics/concepts.hpp"
#include "mms/control/reference_window.hpp"
#include "mms/optim/problem.hpp"

namespace mms::control {

/// What the loop reads of one solve: `result.cost`, `result.evaluations`, `result.status` (the
/// summary's cost, evaluations and "hold" events), `solve_time_s` and `held`.
template <class S>
concept SolveReport = requires(const std::remove_cvref_t<S>& s) {
    { s.result.cost } -> std::convertible_to<double>;
    { s.result.evaluations } -> std::convertible_to<std::int64_t>;
    { s.result.status } -> std::convertible_to<optim::OptimStatus>;
    { s.solve_time_s } -> std::convertible_to<double>;
    { s.held } -> std::convertible_to<bool>;
};

/// A controller mission::ClosedLoop can fly:
///  - types Model (a FlightObservable Dynamics: the loop sets its wind to the estimate when it
///    takes one and reads the measured position through it), State = Model::State,
///    Control = Model::Control;
///  - `model()` (mutable and const);
///  - timing: `horizon()` (a Horizon: prediction_s bounds the path's duration, integration_hz is
///    the plant's step rate), `dt()` (the step, s) and `steps()` (the reference window has
///    steps() + 1 points at dt());
///  - `reset(t, u0)` before the flight from the applied command u0;
///  - `solve(t, x, window)` at the solve rate from the measured state, returning a SolveReport;
///  - `command_for_step(t)` (const): the command over the step [t, t + dt()].
template <class C>
concept ClosedLoopController =
    requires {
        typename C::Model;
        typename C::State;
        typename C::Control;
    } && FlightObservable<typename C::Model> && std::same_as<typename C::State, typename C::Model::State> &&
    std::same_as<typename C::Control, typename C::Model::Control> &&
    requires(C& c, const C& cc, double t, const typename C::State& x, const typename C::Control& u,
             const ReferenceWindow& window) {
        { c.model() } -> std::same_as<typename C::Model&>;
        { cc.model() } -> std::same_as<const typename C::Model&>;
        { cc.horizon() } -> std::convertible_to<const Horizon&>;
        { cc.dt() } -> std::convertible_to<double>;
        { cc.steps() } -> std::convertible_to<int>;
        c.reset(t, u);
        { c.solve(t, x, window) } -> SolveReport;
        { cc.command_for_step(t) } -> std::same_as<typename C::Control>;
    };

/// A controller that computes each step's command from that step's state (a conventional
/// autopilot, control::L1Tecs): `static constexpr bool runs_every_step = true`. The loop then
/// refuses a solve rate below the integration rate (it would hold stale commands).
template <class C>
concept RunsEveryStep = requires {
    requires C::runs_every_step;
};

} // namespace mms::control
