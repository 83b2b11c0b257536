// mms/mission/closed_loop.hpp — the closed-loop simulator of the FMS (paper section 5): a plant
// (any Dynamics, the controller's model or another, for model-mismatch studies; wind and Dryden
// turbulence on the plant only) integrated at the NMPC's integration rate (RK4, commands sampled
// per step), the controller called at its solve rate on a receding reference window, a logger of
// every signal of Fig. 5-8, and stop conditions that say why the flight ended.
//
// THE loop of mms: sense & avoid and the mission program extend it through two policies, not by
// writing another one.
//  - Supervisor (SupervisorFor, mission/concepts.hpp): `s.before_solve(ctx)` runs before every solve with
//    ctx = {t, plant state, measured model state, plant flight sample, the reference window
//    (mutable), the PathReference (re-sync), the controller (mutable: cost().get<Term>() weights,
//    model()), the event log}. Optional members (named concepts; one declared with another
//    signature is a compile error): `int mode() const` (SupervisorMode: the mode column),
//    `std::vector<std::string> columns() const` + `void log(const StepView&, std::span<double>)`
//    (SupervisorColumns: extra trajectory columns, e.g. sigma_rad), `std::optional<std::string>
//    stop(const StepView&)` (SupervisorStop: an extra stop condition, e.g. obstacle collision).
//    NoSupervisor is the default.
//  - Observation (ObservationFor): `obs.observe(plant, x_plant) -> Model::State` (exactly), what
//    the controller measures. IdentityObservation (default) only fits a plant whose State is the
//    model's: any other plant without an observation does not compile, naming ObservationFor.
//    Optional `obs.actuate(u_model) -> Plant::Control` (ObservationActuates) when the control
//    types differ.
//
// The controller's wind: every step the air-data sensors (GNSS velocity, airspeed, flow angles,
// attitude, with noise) feed a wind estimator (sensing/wind_estimator.hpp); before every solve its
// estimate becomes the prediction model's wind (when the model takes one, dynamics::TakesWind) and
// the wind the reference is re-timed in. The true wind reaches the controller only when asked
// (WindSource::oracle, for studies); WindSource::still_air is the paper's (ground velocity taken
// for air velocity). The corridor (mission/corridor.hpp) is measured on every step.
#pragma once

#include <algorithm>
#include <cmath>
#include <concepts>
#include <cstdint>
#include <limits>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "mms/control/concepts.hpp"
#include "mms/control/flight_sample.hpp"
#include "mms/control/nmpc.hpp"
#include "mms/core/error.hpp"
#include "mms/core/frames.hpp"
#include "mms/core/random.hpp"
#include "mms/dynamics/concepts.hpp"
#include "mms/dynamics/integrators.hpp"
#include "mms/dynamics/turbulence_mil_f_8785c.hpp"
#include "mms/dynamics/wind.hpp"
#include "mms/guidance/reference.hpp"
#include "mms/mission/concepts.hpp"
#include "mms/mission/corridor.hpp"
#include "mms/mission/flight_log.hpp"
#include "mms/sensing/wind_estimator.hpp"
#include "mms/terrain/elevation_grid.hpp"
#include "mms/terrain/source_surface.hpp"

namespace mms::mission {

/// The plant's state is the model's (same State type).
struct IdentityObservation {
    template <dynamics::Dynamics Plant>
    typename Plant::State observe(const Plant&, const typename Plant::State& x) const
    {
        return x;
    }
};

/// Everything a supervisor sees and may change before a solve.
template <class Controller, class Plant>
struct SupervisorContext {
    double t_s;
    const typename Plant::State& plant_state;
    const typename Controller::State& measured;
    const control::FlightSample& flight; ///< of the plant (truth), local air data
    guidance::ReferenceWindow& reference;
    guidance::PathReference& path_reference;
    Controller& controller;
    EventLog& events;
    /// The flight's time limit [s] (ClosedLoopSettings::duration_s at the start): a supervisor
    /// that switches to a longer path (mission/replanning.hpp) moves it.
    double& time_limit_s;
    /// The steady wind the controller is given for this solve (its estimate, NED, m/s; zero in
    /// still air): what a supervisor may use to turn a ground course into a heading.
    Vec3 wind_ned = Vec3::Zero();
};

/// What a supervisor sees at every integration step (for its log columns and stop condition).
template <class Plant>
struct StepView {
    double t_s;
    const typename Plant::State& plant_state;
    const control::FlightSample& flight;
    const guidance::ReferencePoint& reference;
};

/// The default supervisor: pure tracking, mode 0.
struct NoSupervisor {
    template <class Ctx>
    void before_solve(Ctx&) noexcept
    {}
};

/// Where the controller's wind comes from.
enum class WindSource : int {
    estimated = 0, ///< the wind estimator on the (noisy) air data: the default
    oracle = 1,    ///< the true steady wind, for studies only
    still_air = 2, ///< none: the prediction model in still air (ground velocity taken for air velocity)
};

inline std::string_view to_string(WindSource w) noexcept
{
    switch (w) {
    case WindSource::estimated: return "estimated";
    case WindSource::oracle: return "oracle";
    case WindSource::still_air: return "still_air";
    }
    return "?";
}

/// The wind source by name (estimated | oracle | still_air); mms::Error on any other.
inline WindSource wind_source_from_string(std::string_view name)
{
    if (name == "estimated") return WindSource::estimated;
    if (name == "oracle") return WindSource::oracle;
    MMS_CHECK(name == "still_air" || name == "still-air", "wind source must be estimated, oracle or still_air, got '",
              std::string(name), "'");
    return WindSource::still_air;
}

struct WindEstimationSettings {
    WindSource source = WindSource::estimated;
    sensing::WindEstimatorSettings estimator{};
    sensing::AirDataNoise noise{};
    /// The estimator has run this long on the start state's air data before t = 0 (the aircraft
    /// flew that state before the mission began): without it the first solve would take one noisy
    /// sample for the wind, and the reference's clock would keep the error it integrated.
    double prime_s = 10.0;

    void validate() const
    {
        estimator.validate();
        noise.validate();
        MMS_CHECK(std::isfinite(prime_s) && prime_s >= 0.0 && prime_s <= 3600.0,
                  "WindEstimationSettings: prime_s must be in [0, 3600] s, got ", prime_s);
    }
};

struct ClosedLoopSettings {
    double duration_s = 120.0;  ///< time limit
    double solve_hz = 1.0;      ///< controller rate (the paper: 1 Hz); f_int / solve_hz must be whole
    double settle_s = 5.0;      ///< the summary's tracking figures start here (the paper: after 5 s)
    const terrain::ElevationGrid* terrain = nullptr; ///< clearance log and stop condition
    /// When set, the clearance log and stop condition use it instead of `terrain`: the DEM as
    /// read, which a grid resampled for planning only approximates.
    const terrain::SourceSurface* terrain_source = nullptr;
    double min_clearance_m = 0.0; ///< stop when the clearance falls below this (0: terrain contact)
    bool stop_at_path_end = true;
    dynamics::Wind wind{};      ///< steady wind on the plant only
    /// Dryden gusts on the plant only: a fixed set, or MIL-F-8785C at the height above the
    /// terrain under the aircraft (without terrain under it: the local frame's altitude).
    std::optional<dynamics::DrydenModel> turbulence{};
    std::uint64_t seed = 0;     ///< turbulence seed (the air-data noise: its stream 1)
    int log_every = 1;          ///< keep every n-th step in the trajectory (summary uses all)
    guidance::ReferenceSettings reference{};
    WindEstimationSettings wind_estimation{};
    CorridorSettings corridor{};

    void validate() const
    {
        require_positive(duration_s, "ClosedLoopSettings: duration_s");
        require_positive(solve_hz, "ClosedLoopSettings: solve_hz");
        MMS_CHECK(std::isfinite(settle_s) && settle_s >= 0.0, "ClosedLoopSettings: settle_s must be >= 0, got ",
                  settle_s);
        require_finite(min_clearance_m, "ClosedLoopSettings: min_clearance_m");
        MMS_CHECK(log_every >= 1, "ClosedLoopSettings: log_every must be >= 1, got ", log_every);
        MMS_CHECK(duration_s <= 1e6, "ClosedLoopSettings: duration_s above 1e6 s: ", duration_s);
        wind.validate();
        if (turbulence) turbulence->validate();
        reference.validate();
        wind_estimation.validate();
        corridor.validate();
    }
};

/// Flies `controller` (a control::ClosedLoopController: the Nmpc, control::L1Tecs) against
/// `plant` along `path` from (x0, u0). The parameters are checked by one static_assert each, not
/// in the template head: behind class template argument deduction (`ClosedLoop loop(plant, ctl,
/// path, settings)`) a constrained head makes clang name only the class; a static_assert makes
/// g++ and clang both name the concept and the member it misses.
template <class Controller, class Plant, class Supervisor = NoSupervisor, class Observation = IdentityObservation>
class ClosedLoop {
    static_assert(control::ClosedLoopController<Controller>,
                  "ClosedLoop: the controller does not model mms::control::ClosedLoopController (Model, State, "
                  "Control, model(), horizon(), dt(), steps(), reset(t, u), solve(t, x, window), "
                  "command_for_step(t): mms/control/concepts.hpp)");
    static_assert(dynamics::Dynamics<Plant>,
                  "ClosedLoop: the plant does not model mms::dynamics::Dynamics (fixed-size State and Control, "
                  "`State derivative(const State&, const Control&) const` over exactly those types: "
                  "mms/dynamics/concepts.hpp)");
    static_assert(!dynamics::Dynamics<Plant> || control::FlightObservable<Plant>,
                  "ClosedLoop: the plant does not model mms::control::FlightObservable (no flight_sample(plant, "
                  "state) -> FlightSample for it: mms/control/flight_sample.hpp)");
    static_assert(!control::ClosedLoopController<Controller> || !control::FlightObservable<Plant> ||
                      detail::ObservesForController<Observation, Plant, Controller>,
                  "ClosedLoop: the observation does not model mms::mission::ObservationFor (`Model::State "
                  "observe(const Plant&, const Plant::State&) const`)");
    static_assert(!control::ClosedLoopController<Controller> || !control::FlightObservable<Plant> ||
                      SupervisorFor<Supervisor, Controller, Plant>,
                  "ClosedLoop: the supervisor does not model mms::mission::SupervisorFor "
                  "(`before_solve(SupervisorContext<Controller, Plant>&)`)");
    static_assert(!DeclaresMode<Supervisor> || SupervisorMode<Supervisor>,
                  "ClosedLoop: the supervisor's mode is not mms::mission::SupervisorMode (`int mode() const`, "
                  "or an enum: mms/mission/concepts.hpp)");
    static_assert(!DeclaresColumns<Supervisor> || SupervisorColumns<Supervisor, Plant>,
                  "ClosedLoop: the supervisor's columns/log are not mms::mission::SupervisorColumns "
                  "(`std::vector<std::string> columns() const` and `void log(const StepView<Plant>&, "
                  "std::span<double>)`, both: mms/mission/concepts.hpp)");
    static_assert(!DeclaresStop<Supervisor> || SupervisorStop<Supervisor, Plant>,
                  "ClosedLoop: the supervisor's stop is not mms::mission::SupervisorStop "
                  "(`std::optional<std::string> stop(const StepView<Plant>&)`: mms/mission/concepts.hpp)");
    static_assert(!DeclaresActuate<Observation> || !control::ClosedLoopController<Controller> ||
                      ObservationActuates<Observation, Plant, typename Controller::Model>,
                  "ClosedLoop: the observation's actuate is not mms::mission::ObservationActuates "
                  "(`Plant::Control actuate(const Model::Control&) const`: mms/mission/concepts.hpp)");

public:
    using Model = typename Controller::Model;
    using PlantState = typename Plant::State;
    using PlantControl = typename Plant::Control;

    ClosedLoop(Plant plant, Controller& controller, const planning::Path& path, ClosedLoopSettings settings,
               Supervisor supervisor = {}, Observation observation = {})
        : plant_(std::move(plant)), ctl_(controller), path_(path), settings_(settings),
          supervisor_(std::move(supervisor)), obs_(std::move(observation))
    {
        settings_.validate();
        MMS_CHECK(!path.empty(), "ClosedLoop: the reference path is empty");
        MMS_CHECK(path.duration() >= ctl_.horizon().prediction_s, "ClosedLoop: the reference path lasts ",
                  path.duration(), " s, shorter than the prediction horizon ", ctl_.horizon().prediction_s, " s");
        const double per = ctl_.horizon().integration_hz / settings_.solve_hz;
        MMS_CHECK(control::Horizon::whole(per) && per >= 1.0, "ClosedLoop: integration rate ",
                  ctl_.horizon().integration_hz, " Hz / solve rate ", settings_.solve_hz,
                  " Hz must be a whole number >= 1");
        steps_per_solve_ = static_cast<int>(std::lround(per));
        if constexpr (control::RunsEveryStep<Controller>)
            MMS_CHECK(steps_per_solve_ == 1,
                      "ClosedLoop: the controller runs every integration step: solve_hz must be ",
                      ctl_.horizon().integration_hz, " Hz, got ", settings_.solve_hz, " Hz");
        if constexpr (!dynamics::TakesWind<Plant>)
            MMS_CHECK(settings_.wind.steady_ned.isZero() && !settings_.turbulence,
                      "ClosedLoop: the plant has no set_wind(): wind and turbulence need a plant that takes them");
    }

    /// The loop keeps references to its controller and its path (no copy of a long path per
    /// loop): a temporary path would dangle, so an rvalue path stops here, by name. (A temporary
    /// controller cannot bind to `Controller&` at all.)
    template <class P>
        requires std::same_as<P, planning::Path>
    ClosedLoop(Plant plant, Controller& controller, P&& path, ClosedLoopSettings settings, Supervisor supervisor = {},
               Observation observation = {})
        : ClosedLoop(std::move(plant), controller, static_cast<const planning::Path&>(path), settings,
                     std::move(supervisor), std::move(observation))
    {
        static_assert(!std::same_as<P, planning::Path>,
                      "ClosedLoop keeps a reference to its path: the path must outlive the loop "
                      "(pass a named planning::Path, not a temporary)");
    }

    [[nodiscard]] Supervisor& supervisor() noexcept { return supervisor_; }
    [[nodiscard]] const Plant& plant() const noexcept { return plant_; }

    /// Flies from state x0 with command u0 applied (e.g. a trim) at t = 0, path time
    /// `start_path_t_s`. Throws mms::Error on a non-finite x0/u0.
    FlightLog run(const PlantState& x0, const typename Model::Control& u0, double start_path_t_s = 0.0)
    {
        MMS_CHECK(x0.allFinite() && u0.allFinite(), "ClosedLoop::run: non-finite initial state or command");
        const double dt = ctl_.dt();
        RunState s{guidance::PathReference(path_, settings_.reference, start_path_t_s),
                   {},
                   {},
                   SummaryAccumulator(settings_.settle_s, settings_.corridor),
                   {},
                   plant_,
                   x0,
                   sensing::WindEstimator(settings_.wind_estimation.estimator),
                   sensing::AirDataSensors(settings_.wind_estimation.noise, Rng::stream(settings_.seed, 1)())};
        s.log.command_columns = command_column_names<Plant>();
        if constexpr (SupervisorColumns<Supervisor, Plant>) s.log.extra_columns = supervisor_.columns();
        s.extra.resize(s.log.extra_columns.size());
        if (settings_.turbulence) {
            using control::flight_sample;
            const control::FlightSample f0 = flight_sample(s.plant, s.x);
            const double h0 = turbulence_height(f0, clearance_at(local_from_ned(f0.position_ned)));
            s.dryden.emplace(settings_.turbulence->at(h0), settings_.seed);
        }
        ctl_.reset(0.0, u0);
        set_plant_wind(s.plant, Vec3::Zero());
        prime_wind_estimate(s, dt);
        s.time_limit_s = settings_.duration_s;
        for (std::int64_t i = 0;; ++i) {
            const double t = static_cast<double>(i) * dt;
            const auto max_steps = static_cast<std::int64_t>(std::floor(s.time_limit_s / dt + 1e-9));
            using control::flight_sample; // unqualified below: a user's model's overload is found by ADL
            const control::FlightSample f = flight_sample(s.plant, s.x);
            const double clearance = clearance_at(local_from_ned(f.position_ned));
            estimate_wind(s, f, dt);
            Stop stop = stop_before_step(s, i, t, f, clearance, max_steps);
            const bool solve_now = !stop && i % steps_per_solve_ == 0;
            if (solve_now) stop = solve_at(s, i, t, f);
            const typename Model::Control u = ctl_.command_for_step(t);
            record_step(s, i, t, f, u, clearance, solve_now, stop.has_value());
            if (stop) {
                end_flight(s, t, stop->first, stop->second);
                break;
            }
            if (!advance_plant(s, t, f, u, clearance, dt)) break;
        }
        s.log.summary = s.acc.finish(s.log.stop, s.log.stop_detail, s.pref.resyncs());
        return std::move(s.log);
    }

private:
    /// One flight's mutable state (run()'s steps share it).
    struct RunState {
        guidance::PathReference pref;
        guidance::ReferenceWindow window;
        FlightLog log;
        SummaryAccumulator acc;
        std::optional<dynamics::DrydenTurbulence> dryden;
        Plant plant;
        PlantState x;
        sensing::WindEstimator wind_estimator;
        sensing::AirDataSensors sensors;
        Vec3 controller_wind = Vec3::Zero(); ///< the wind of the last solve's model and reference
        int last_solve = -1;
        double cost = std::numeric_limits<double>::quiet_NaN(), solve_ms = std::numeric_limits<double>::quiet_NaN();
        std::int64_t evaluations = 0;
        std::vector<double> extra{};
        double time_limit_s = 0.0; ///< settings' duration_s, or where a supervisor moved it
    };
    using Stop = std::optional<std::pair<StopReason, std::string>>;

    /// The reference point of step i: the last solve's window where it reaches, else the path's.
    guidance::ReferencePoint reference_for_step(const RunState& s, std::int64_t i, double t) const
    {
        const auto j = static_cast<std::size_t>(i - s.last_solve);
        return (s.last_solve >= 0 && j < s.window.points.size()) ? s.window.points[j] : s.pref.at(t);
    }

    /// Why the flight ends before step i, if it does: terrain, path end, time limit, supervisor.
    Stop stop_before_step(const RunState& s, std::int64_t i, double t, const control::FlightSample& f, double clearance,
                          std::int64_t max_steps)
    {
        if (clearance < settings_.min_clearance_m)
            return std::pair{StopReason::terrain,
                             "clearance " + fmt(clearance) + " m below " + fmt(settings_.min_clearance_m) + " m"};
        if (settings_.stop_at_path_end && s.pref.finished(t))
            return std::pair{StopReason::path_end, std::string("end of the reference path")};
        if (i >= max_steps) return std::pair{StopReason::time_limit, "time limit " + fmt(s.time_limit_s) + " s"};
        if constexpr (SupervisorStop<Supervisor, Plant>) {
            const guidance::ReferencePoint ref = reference_for_step(s, i, t);
            const StepView<Plant> view{t, s.x, f, ref};
            if (auto why = supervisor_.stop(view)) return std::pair{StopReason::supervisor, *why};
        }
        return std::nullopt;
    }

    /// The air data of step i (the plant's truth through the sensors) into the wind estimator.
    void estimate_wind(RunState& s, const control::FlightSample& f, double dt)
    {
        if (settings_.wind_estimation.source != WindSource::estimated) return;
        sensing::AirDataMeasurement m;
        m.ground_velocity_ned = f.velocity_ned;
        m.airspeed = f.airspeed;
        m.alpha = f.alpha;
        m.beta = f.beta;
        m.phi = f.phi;
        m.theta = f.theta;
        m.psi = f.psi;
        s.wind_estimator.update(dt, s.sensors.measure(m));
    }

    /// The estimator over prime_s of the start state's air data (each sample with its own noise).
    void prime_wind_estimate(RunState& s, double dt)
    {
        using control::flight_sample;
        const control::FlightSample f0 = flight_sample(s.plant, s.x);
        const auto n = static_cast<std::int64_t>(std::floor(settings_.wind_estimation.prime_s / dt + 1e-9));
        for (std::int64_t k = 0; k < n; ++k) estimate_wind(s, f0, dt);
    }

    /// The wind the controller is given for the solve at t: its model's and the reference's.
    void give_controller_wind(RunState& s, double t)
    {
        switch (settings_.wind_estimation.source) {
        case WindSource::estimated: s.controller_wind = s.wind_estimator.estimate(); break;
        case WindSource::oracle: s.controller_wind = settings_.wind.steady_ned; break;
        case WindSource::still_air: s.controller_wind = Vec3::Zero(); break;
        }
        if constexpr (dynamics::TakesWind<Model>)
            ctl_.model().set_wind(dynamics::Wind{s.controller_wind, Vec3::Zero()});
        s.pref.set_wind(t, s.controller_wind);
    }

    /// The solve at step i: observe, fill the reference window, let the supervisor set the cost,
    /// solve. A mms::Error ends the flight (returned as the stop).
    Stop solve_at(RunState& s, std::int64_t i, double t, const control::FlightSample& f)
    {
        try {
            give_controller_wind(s, t);
            using control::flight_sample;
            const typename Model::State xm = obs_.observe(s.plant, s.x);
            const Vec3 mpos = flight_sample(ctl_.model(), xm).position_ned;
            if (s.pref.fill(t, mpos, ctl_.steps(), ctl_.dt(), s.window))
                s.log.events.add(t, "resync", "path time offset " + fmt(s.pref.offset()) + " s");
            SupervisorContext<Controller, Plant> ctx{
                t, s.x, xm, f, s.window, s.pref, ctl_, s.log.events, s.time_limit_s, s.controller_wind};
            supervisor_.before_solve(ctx);
            const auto& sol = ctl_.solve(t, xm, s.window);
            s.cost = sol.result.cost;
            s.evaluations = sol.result.evaluations;
            s.solve_ms = 1e3 * sol.solve_time_s;
            s.acc.add_solve(s.solve_ms, s.cost, s.evaluations);
            if constexpr (control::ModeReport<decltype(sol)>) {
                if (sol.mode != control::NmpcMode::tracking) // fallback | safety_command | hold, and why
                    s.log.events.add(t, std::string(control::to_string(sol.mode)), sol.reason());
            } else if (sol.held) {
                s.log.events.add(t, "hold", std::string(optim::to_string(sol.result.status)));
            }
            s.last_solve = static_cast<int>(i);
        } catch (const Error& e) {
            return std::pair{StopReason::error, std::string(e.what())};
        }
        return std::nullopt;
    }

    /// Step i into the summary (every step) and the trajectory (every log_every-th and the last).
    void record_step(RunState& s, std::int64_t i, double t, const control::FlightSample& f,
                     const typename Model::Control& u, double clearance, bool solve_now, bool last)
    {
        const guidance::ReferencePoint ref = reference_for_step(s, i, t);
        const Vec3 pos = local_from_ned(f.position_ned), rpos = local_from_ned(ref.position_ned);
        const Vec3 off = s.pref.offset_near(f.position_ned, s.pref.path_time(t));
        s.acc.add_step(t, pos - rpos, off.norm(), f.beta, clearance);
        s.acc.add_corridor(t, ctl_.dt(), mode() == 0, off);
        const double wind_error = (s.controller_wind - settings_.wind.steady_ned).norm();
        s.acc.add_wind_error(t, wind_error);
        if (i % settings_.log_every != 0 && !last) return;
        if constexpr (SupervisorColumns<Supervisor, Plant>) {
            const StepView<Plant> view{t, s.x, f, ref};
            supervisor_.log(view, std::span<double>(s.extra));
        }
        TrajectoryRow row = make_row(t, mode(), rpos, pos, f, u, s.cost, solve_now ? s.solve_ms : 0.0,
                                     solve_now ? s.evaluations : 0, clearance);
        row.wind_estimate_ned = s.controller_wind;
        row.wind_error_mps = wind_error;
        s.log.add_row(row, s.extra);
    }

    static void end_flight(RunState& s, double t, StopReason why, const std::string& detail)
    {
        s.log.stop = why;
        s.log.stop_detail = detail;
        s.log.events.add(t, "stop", std::string(to_string(why)) + ": " + detail);
    }

    /// The plant over one step under the current command (and the turbulence's gust); false when
    /// that ended the flight with an error.
    bool advance_plant(RunState& s, double t, const control::FlightSample& f, const typename Model::Control& u,
                       double clearance, double dt)
    {
        try {
            if (s.dryden)
                set_plant_wind(s.plant, s.dryden->step(dt, std::max(f.airspeed, 1.0),
                                                       settings_.turbulence->at(turbulence_height(f, clearance))));
            s.x = dynamics::Rk4{}.step(s.plant, s.x, actuate(u), dt);
            if (!s.x.allFinite()) fail("the plant state became non-finite");
        } catch (const Error& e) {
            end_flight(s, t, StopReason::error, e.what());
            return false;
        }
        return true;
    }

    static std::string fmt(double v) { return std::to_string(v); }

    int mode() const
    {
        if constexpr (SupervisorMode<Supervisor>)
            return static_cast<int>(supervisor_.mode());
        else
            return 0;
    }

    PlantControl actuate(const typename Model::Control& u) const
    {
        if constexpr (ObservationActuates<Observation, Plant, Model>) {
            return obs_.actuate(u);
        } else {
            static_assert(std::same_as<PlantControl, typename Model::Control>,
                          "ClosedLoop: plant and model controls differ: give the observation an actuate(u) member");
            return u;
        }
    }

    void set_plant_wind(Plant& p, const Vec3& gust_body) const
    {
        if constexpr (dynamics::TakesWind<Plant>) p.set_wind(dynamics::Wind{settings_.wind.steady_ned, gust_body});
    }

    /// The height the turbulence model is evaluated at: the clearance above the terrain under
    /// the aircraft, or the local frame's altitude where no terrain is known under it.
    static double turbulence_height(const control::FlightSample& f, double clearance)
    {
        return std::isfinite(clearance) ? clearance : -f.position_ned.z();
    }

    double clearance_at(const Vec3& pos) const
    {
        if (const auto* src = settings_.terrain_source)
            return src->contains(pos.x(), pos.y()) ? src->clearance(pos) : std::numeric_limits<double>::infinity();
        const auto* g = settings_.terrain;
        if (!g || !g->contains(pos.x(), pos.y())) return std::numeric_limits<double>::infinity();
        return pos.z() - g->elevation_unchecked(pos.x(), pos.y());
    }

    TrajectoryRow make_row(double t, int mode, const Vec3& rpos, const Vec3& pos, const control::FlightSample& f,
                           const typename Model::Control& u, double cost, double solve_ms, std::int64_t evals,
                           double clearance) const
    {
        TrajectoryRow r;
        r.t_s = t;
        r.mode = mode;
        r.reference = rpos;
        r.position = pos;
        r.velocity_body = f.velocity_body;
        r.rates_body = f.rates_body;
        r.euler = Vec3(f.phi, f.theta, f.psi);
        r.airspeed = f.airspeed;
        r.alpha = f.alpha;
        r.beta = f.beta;
        r.propeller_radps = f.propeller_radps;
        const auto n = std::min<Eigen::Index>(u.size(), TrajectoryRow::max_commands);
        for (Eigen::Index k = 0; k < n; ++k) r.command[static_cast<std::size_t>(k)] = u[k];
        r.commands = static_cast<int>(n);
        r.cost = cost;
        r.solve_ms = solve_ms;
        r.evaluations = evals;
        r.clearance_m = clearance;
        return r;
    }

    Plant plant_;
    Controller& ctl_;
    const planning::Path& path_;
    ClosedLoopSettings settings_;
    Supervisor supervisor_;
    Observation obs_;
    int steps_per_solve_ = 1;
};

} // namespace mms::mission
