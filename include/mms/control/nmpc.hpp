// mms/control/nmpc.hpp — the Flight Management System's nonlinear model predictive controller
// (paper section 4, eq. 10-20): at each solve, from the measured state, every candidate slope
// vector (eq. 13-17) is rolled out through the dynamics over T_p (eq. 20) and scored by the cost
// (eq. 10-11); any optim::Optimizer picks the best, warm-started from the shifted previous
// solution; the commands until the next solve follow the chosen profile.
//
// Batch path: the population is rolled out in blocks of candidates with dynamics::Rk4Batch
// (the model's derivative_batch when it has one, one column per candidate), by default one
// block per thread of a ThreadPool; each step is scored for the whole block at once (the cost's
// batch form, control::StageBlock; a term with only the per-stage form is called per candidate);
// each candidate's cost depends on its own column only, so results are bit-identical whatever
// the thread count. All scratch is held by the controller: no allocation
// per solve after the first (the optimizer's own buffers are the optimizer's business).
//
// Fallback (never a stale command): when no candidate has a finite cost (a hard barrier — terrain
// below min_clearance_m, a step inside an obstacle — in every horizon searched), the controller
// re-scores with every SoftConstraint term softened and flies the least-violating candidate found,
// in this order: (1) the violation V, the depth past each hard limit (m) summed over the terms and
// integrated over T_p (m s), terrain and obstacle alike (both are a collision, and a terrain-first
// order would fly through an intruder to save a centimetre of ground); (2) then the ordinary cost
// J: the soft cost is fallback_violation_weight * V + J / (1 + J), so a difference in V of more
// than 1 / fallback_violation_weight (1 mm s) always decides and J only breaks ties. The search is
// the same optimizer (NmpcSettings::fallback_budget, default the tracking budget) started from the
// better of the warm start and, when the model has one (dynamics::SafetyCommand), a ramp towards
// its safety command (the Aerosonde: wings level, full throttle, climbing attitude); the applied
// candidate is the best of the search's result and those seeds, except that when the safety seed
// violates the terrain and nothing else and that best ends its horizon lower than it starts or
// banked steeper than the aircraft is now (and than 10 deg), the seed is flown (the terrain escape, as a terrain
// warning is flown: wings level, full power, pitch for the climb). Why: over the 1 s horizon the least violation
// against terrain rising ahead is a hard turn at low throttle, which shortens the progress up the slope within the
// horizon and then spirals down (a scripted 30 % slope: a -42 deg bank at 34 % throttle from wings level; the encounter
// campaign's terrain contacts ended in -25..-50 deg of pitch at idle); the turn away from terrain is the look-ahead's,
// made over a kilometre (mission/sense_and_avoid.hpp), not the horizon's. Reported as NmpcMode::fallback with the kinds
// violated. Only when even the soft costs are all non-finite (every rollout diverged) is nothing ranked: the model's
// safety command is ramped to (NmpcMode::safety_command), or, for a model without one, the current command is held
// (NmpcMode::hold).
#pragma once

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstddef>
#include <limits>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

#include <Eigen/Core>

#include "mms/control/command_profile.hpp"
#include "mms/control/cost_terms.hpp"
#include "mms/control/flight_sample.hpp"
#include "mms/core/error.hpp"
#include "mms/core/thread_pool.hpp"
#include "mms/dynamics/batch_math.hpp"
#include "mms/dynamics/concepts.hpp"
#include "mms/dynamics/integrators.hpp"
#include "mms/control/reference_window.hpp"
#include "mms/optim/concepts.hpp"
#include "mms/optim/problem.hpp"

namespace mms::control {

/// NMPC settings. Defaults: the paper's section 5 (T_p = T_c = 1 s, 1 Hz commands, 40 Hz
/// integration); the slope bounds (eq. 16-17) must be given (one entry per control); the command
/// bounds (eq. 12) default to the model's when it publishes them (dynamics::BoundedControls).
struct NmpcSettings {
    Horizon horizon{};
    Eigen::VectorXd slope_lower, slope_upper; ///< eq. 16-17, per second
    Eigen::VectorXd command_lower, command_upper; ///< eq. 12; empty: the model's bounds
    optim::Budget budget = optim::Budget::generations(60);
    /// The fallback search's budget (see the header: no finite cost); empty: `budget`. Its cost
    /// is the soft cost (a target_cost is compared with that).
    std::optional<optim::Budget> fallback_budget{};
    /// Candidates rolled out together (one Rk4Batch): the unit of work spread over threads.
    /// 0 (the default) splits each population into one block per pool thread, rounded up to whole
    /// lane vectors: 48 candidates are 2 x 24 on 2 threads. A fixed 16 left one of 2 threads
    /// idle a third of the time (3 blocks). Results do not depend on it (columns are independent).
    Eigen::Index block_size = 0;

    void validate() const
    {
        horizon.validate();
        budget.validate();
        if (fallback_budget) fallback_budget->validate();
        MMS_CHECK(block_size >= 0 && block_size <= 4096,
                  "NmpcSettings: block_size must be 0 (one block per thread) or in [1, 4096], got ", block_size);
    }
};

/// Weight of the violation (per m s) in the fallback's soft cost: violation differences above
/// 1 / weight = 1 mm s rank before any ordinary cost (which enters as J / (1 + J) < 1).
inline constexpr double fallback_violation_weight = 1e3;

/// What a solve's commands are.
enum class NmpcMode : int {
    tracking = 0, ///< the optimizer's best finite-cost candidate
    fallback = 1, ///< no finite cost: the least-violating candidate with the hard terms softened
    safety_command = 2, ///< not even a soft cost was finite: a ramp towards the model's safety command
    hold = 3, ///< as safety_command, for a model without one: the current command held
};

[[nodiscard]] constexpr std::string_view to_string(NmpcMode m) noexcept
{
    switch (m) {
    case NmpcMode::tracking: return "tracking";
    case NmpcMode::fallback: return "fallback";
    case NmpcMode::safety_command: return "safety_command";
    case NmpcMode::hold: return "hold";
    }
    return "?";
}

/// One solve's outcome: the optimizer's result (slopes, cost, evaluations, status), the chosen
/// command profile's predicted trajectory (steps + 1 states from the measured one) and commands
/// (the value applied over each step), and the wall time the solve took. `result` is always the
/// tracking search's (its cost +inf outside tracking mode); in fallback the applied slopes are
/// `fallback_result.x` or a seed (see the nmpc.hpp header), and `violation_m_s` is theirs.
template <dynamics::Dynamics M>
struct NmpcSolution {
    double t_s = 0.0;
    optim::OptimResult result{};
    std::vector<typename M::State> predicted;
    std::vector<typename M::Control> commands;
    double solve_time_s = 0.0;
    NmpcMode mode = NmpcMode::tracking;
    /// Outside tracking: the hard constraints the warm start and the applied candidate violate
    /// (ConstraintKind bits), plus unscored_mask when nothing could be ranked.
    ConstraintMask violated = 0;
    double violation_m_s = 0.0; ///< fallback: the applied candidate's V (0 otherwise)
    optim::OptimResult fallback_result{}; ///< the soft search's (not_evaluated when tracking)
    bool held = false; ///< no candidate could be ranked, even softened (safety_command or hold)

    /// "no_finite_cost: terrain", "no_finite_cost: terrain+obstacle", ... ("" when tracking).
    [[nodiscard]] std::string reason() const
    {
        return mode == NmpcMode::tracking ? std::string() : "no_finite_cost: " + constraint_names(violated);
    }
};

namespace detail {
/// The flight samples of a block of rolled-out states for the cost terms: flight_sample() per
/// column, or, for the fixed-wing model, its air-data lanes (the same sample to a few ulp, without
/// three libm sin/cos, an atan2 and an asin per column, and with the course and climb the
/// course/climb term would otherwise take from two more atan2, and the bank's sine and cosine and
/// the pitch's cosine the attitude and rate terms would take from libm). The rollout steps through it:
/// step() takes the block from x_k to x_{k+1} (another batch) and keeps what sample() needs of
/// x_k; the fixed-wing step takes x_k's air data from the step's first stage
/// (FixedWing::rk4_step_batch with an air data output: the attitude and air data that stage
/// computes anyway), so the states are not loaded into the lanes a second time; finish() stands
/// in for the step after the horizon's end.
template <class M>
struct BlockSampler {
    void init(Eigen::Index) {}
    void step(const M& m, dynamics::Rk4Batch<M>& rk, const dynamics::StateBatch<M>& x, dynamics::StateBatch<M>& x_next,
              const dynamics::ControlBatch<M>& u, double dt)
    {
        x_next = x;
        rk.step(m, x_next, u, dt);
    }
    void finish(const M&, const dynamics::StateBatch<M>&) {}
    /// The samples of x_k (the states step() started from, or finish()'s).
    void sample(const M& m, const dynamics::StateBatch<M>& x, Eigen::Index count, std::vector<FlightSample>& out)
    {
        for (Eigen::Index c = 0; c < count; ++c)
            out[static_cast<std::size_t>(c)] = flight_sample(m, typename M::State(x.col(c)));
    }
};

template <class Prop>
struct BlockSampler<dynamics::FixedWing<Prop>> {
    using Model = dynamics::FixedWing<Prop>;
    typename Model::AirDataBatch air;
    void init(Eigen::Index b) { air.resize(Eigen::NoChange, b); }
    void step(const Model& m, dynamics::Rk4Batch<Model>&, const typename Model::StateBatch& x,
              typename Model::StateBatch& x_next, const typename Model::ControlBatch& u, double dt)
    {
        m.rk4_step_batch(x, x_next, u, dt, air);
    }
    void finish(const Model& m, const typename Model::StateBatch& x) { m.air_data_batch(x, air); }
    void sample(const Model&, const typename Model::StateBatch& x, Eigen::Index, std::vector<FlightSample>& out)
    {
        namespace ix = dynamics::idx;
        using row = typename Model::air_row;
        for (Eigen::Index c = 0; c < x.cols(); ++c) {
            FlightSample& f = out[static_cast<std::size_t>(c)];
            f.position_ned = Vec3(x(ix::x, c), x(ix::y, c), x(ix::z, c));
            f.velocity_ned = Vec3(air(row::vn, c), air(row::ve, c), air(row::vd, c));
            f.velocity_body = Vec3(x(ix::u, c), x(ix::v, c), x(ix::w, c));
            f.rates_body = Vec3(x(ix::p, c), x(ix::q, c), x(ix::r, c));
            f.phi = x(ix::phi, c), f.theta = x(ix::theta, c), f.psi = x(ix::psi, c);
            f.airspeed = air(row::airspeed, c), f.alpha = air(row::alpha, c), f.beta = air(row::beta, c);
            f.course = air(row::course, c), f.climb = air(row::climb, c);
            f.sin_phi = air(row::sin_phi, c), f.cos_phi = air(row::cos_phi, c), f.cos_theta = air(row::cos_theta, c);
            f.propeller_radps = x(ix::omega, c);
        }
    }
};
} // namespace detail

/// The parameters are checked by one static_assert each, not in the template head: behind class
/// template argument deduction (`Nmpc c(model, optimizer, cost, settings)`) a constrained head
/// makes clang say only "no viable constructor or deduction guide"; a static_assert makes g++
/// and clang both name the concept and the member it misses.
template <class M, class O, class Cost>
class Nmpc {
    static_assert(dynamics::Dynamics<M>,
                  "Nmpc: the model does not model mms::dynamics::Dynamics (fixed-size State and Control, "
                  "`State derivative(const State&, const Control&) const` over exactly those types: "
                  "mms/dynamics/concepts.hpp)");
    static_assert(!dynamics::Dynamics<M> || FlightObservable<M>,
                  "Nmpc: the model does not model mms::control::FlightObservable (no flight_sample(model, "
                  "state) -> FlightSample for it: mms/control/flight_sample.hpp)");
    static_assert(optim::Optimizer<O>,
                  "Nmpc: the optimizer does not model mms::optim::Optimizer (`OptimResult minimize(F&, const "
                  "Bounds&, const Eigen::VectorXd& warm_start, const Budget&)` for any BatchObjective F: "
                  "mms/optim/concepts.hpp)");
    static_assert(CostTerm<Cost>, "Nmpc: the cost does not model mms::control::CostTerm (`double stage(const "
                                  "Stage&) const`: mms/control/concepts.hpp)");
    static_assert(!dynamics::PartialSafetyCommand<M>,
                  "Nmpc: the model's safety_command is not `Control safety_command(const State&) const` "
                  "(dynamics::SafetyCommand): misspelled or mistyped");
    static_assert(!PartialSoftConstraint<Cost>,
                  "Nmpc: the cost has half of SoftConstraint (hard_constraint or violation() missing or misspelled)");

public:
    using Model = M;
    using Optimizer = O;
    using CostType = Cost;
    using State = typename M::State;
    using Control = typename M::Control;
    static constexpr int nx = dynamics::state_dim_v<M>;
    static constexpr int nu = dynamics::control_dim_v<M>;
    using Profile = CommandProfile<nu>;
    using Solution = NmpcSolution<M>;

    /// `pool` (optional) spreads the rollouts; it must outlive the controller.
    Nmpc(M model, O optimizer, Cost cost, NmpcSettings settings, ThreadPool* pool = nullptr)
        : model_(std::move(model)), optimizer_(std::move(optimizer)), cost_(std::move(cost)),
          settings_(std::move(settings)), pool_(pool), profile_(make_limits(model_, settings_), settings_.horizon),
          bounds_(profile_.decision_bounds())
    {
        settings_.validate();
        detail::validate_term(cost_);
        steps_ = settings_.horizon.steps();
        dt_ = settings_.horizon.dt();
        decision_.setZero(profile_.decision_dim());
        warm_.setZero(profile_.decision_dim());
        seed_.setZero(profile_.decision_dim());
        best_.setZero(profile_.decision_dim());
        scratch_.resize(pool_ ? pool_->size() : 1);
        single_.init(profile_, 1);
        record_.resize(static_cast<std::size_t>(steps_) + 1);
        sol_.predicted.resize(static_cast<std::size_t>(steps_) + 1);
        sol_.commands.resize(static_cast<std::size_t>(steps_));
        profile_.hold(Control::Zero());
    }

    [[nodiscard]] M& model() noexcept { return model_; }
    [[nodiscard]] const M& model() const noexcept { return model_; }
    [[nodiscard]] Cost& cost() noexcept { return cost_; }
    [[nodiscard]] const Cost& cost() const noexcept { return cost_; }
    [[nodiscard]] O& optimizer() noexcept { return optimizer_; }
    [[nodiscard]] const NmpcSettings& settings() const noexcept { return settings_; }
    [[nodiscard]] const Horizon& horizon() const noexcept { return settings_.horizon; }
    [[nodiscard]] const Profile& profile() const noexcept { return profile_; }
    [[nodiscard]] const optim::Bounds& decision_bounds() const noexcept { return bounds_; }
    [[nodiscard]] const Solution& last_solution() const noexcept { return sol_; }
    [[nodiscard]] int steps() const noexcept { return steps_; }
    [[nodiscard]] double dt() const noexcept { return dt_; }

    /// Starts (or restarts) from the command applied at time t (e.g. the trim), held until the
    /// first solve; forgets the previous solution.
    void reset(double t, const Control& applied)
    {
        require_finite(t, "Nmpc::reset: time");
        MMS_CHECK(applied.allFinite(), "Nmpc::reset: the applied command must be finite");
        profile_.hold(applied);
        t_profile_ = t;
        decision_.setZero();
        solved_ = false;
    }

    /// The command of the current profile at time t (continuous in t).
    [[nodiscard]] Control command(double t) const { return profile_.at(t - t_profile_); }
    /// The command sampled for the integration step [t, t + dt] (its midpoint value: what the
    /// prediction applies over that step, so plant and prediction see the same input).
    [[nodiscard]] Control command_for_step(double t) const { return command(t + 0.5 * dt_); }

    /// One NMPC solve at time t from the measured state x, tracking `ref` (steps + 1 points at
    /// dt from t, see guidance::PathReference::fill). Throws mms::Error on a non-finite state or
    /// time, a window of the wrong size, or a cost term with bad weights.
    const Solution& solve(double t, const State& x, const ReferenceWindow& ref)
    {
        const auto t_start = std::chrono::steady_clock::now();
        require_finite(t, "Nmpc::solve: time");
        MMS_CHECK(x.allFinite(), "Nmpc::solve: the measured state has a non-finite element");
        MMS_CHECK(ref.steps() == steps_, "Nmpc::solve: the reference window has ", ref.points.size(),
                  " points, the horizon needs steps + 1 = ", steps_ + 1);
        MMS_CHECK(std::abs(ref.dt - dt_) <= 1e-12 * dt_, "Nmpc::solve: the reference window's dt ", ref.dt,
                  " s differs from the integration step ", dt_, " s");
        detail::validate_term(cost_);

        u0_ = command(t);
        shift_warm_start(t);
        x0_ = x;
        t0_ = t;
        ref_ = &ref;
        begin_solve();
        Objective objective{this};
        sol_.result = optimizer_.minimize(objective, bounds_, warm_, settings_.budget);
        sol_.mode = NmpcMode::tracking;
        sol_.violated = 0;
        sol_.violation_m_s = 0.0;
        sol_.held = false;
        sol_.fallback_result.cost = std::numeric_limits<double>::infinity(); // x kept: no reallocation
        sol_.fallback_result.evaluations = sol_.fallback_result.generations = sol_.fallback_result.nan_count = 0;
        sol_.fallback_result.status = optim::OptimStatus::not_evaluated;
        recorded_ = false;
        if (static_cast<bool>(sol_.result))
            decision_ = sol_.result.x;
        else
            fall_back();
        profile_.set(u0_, decision_);
        t_profile_ = t;
        record_prediction();
        ref_ = nullptr;
        solved_ = true;
        sol_.t_s = t;
        sol_.solve_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
        return sol_;
    }

    /// The horizon cost of one decision vector from (t, x) against `ref` (for tests and tools;
    /// the same code path as the optimizer's objective).
    double evaluate(double t, const State& x, const ReferenceWindow& ref, const Eigen::VectorXd& decision)
    {
        MMS_CHECK(decision.size() == profile_.decision_dim(), "Nmpc::evaluate: decision has ", decision.size(),
                  " entries, expected ", profile_.decision_dim());
        MMS_CHECK(ref.steps() == steps_, "Nmpc::evaluate: reference window of ", ref.points.size(), " points, need ",
                  steps_ + 1);
        u0_ = command(t);
        x0_ = x;
        t0_ = t;
        ref_ = &ref;
        begin_solve();
        double c = 0.0;
        Eigen::Map<const Eigen::MatrixXd> pop(decision.data(), decision.size(), 1);
        run_block<false>(pop, 0, 1, single_, &c, nullptr);
        ref_ = nullptr;
        return c;
    }

private:
    /// Per-thread rollout buffers for one block of candidates. A cache line of its own: the step
    /// swaps the matrices' pointers (a write to this struct) every step, and two threads' scratch
    /// side by side in scratch_ would pass the shared line back and forth.
    struct alignas(64) Scratch {
        dynamics::StateBatch<M> x, x_stage; ///< x_stage: the states a stage is scored at
        dynamics::ControlBatch<M> u, slope, u_next, slope_next;
        dynamics::Rk4Batch<M> rk;
        std::optional<CommandProfileBlock<nu>> profiles;
        Eigen::VectorXd cost, violation; ///< violation: the soft pass's V, m s
        Eigen::VectorXd stage_cost; ///< one step's cost per candidate (the cost's batch form)
        std::vector<ConstraintMask> kinds; ///< the soft pass's violated kinds
        detail::BlockSampler<M> sampler;
        std::vector<FlightSample> samples;

        void init(const Profile& proto, Eigen::Index b)
        {
            x.resize(nx, b);
            x_stage.resize(nx, b);
            u.resize(nu, b);
            slope.resize(nu, b);
            u_next.resize(nu, b);
            slope_next.resize(nu, b);
            rk.resize(b);
            profiles.emplace(proto, b);
            cost.resize(b);
            violation.resize(b);
            stage_cost.resize(b);
            kinds.resize(static_cast<std::size_t>(b));
            sampler.init(b);
            samples.resize(static_cast<std::size_t>(b));
        }
    };

    /// The soft cost of the fallback order (see the header): V first, J / (1 + J) < 1 a tie-break.
    static double soft_cost(double violation_m_s, double j) noexcept
    {
        // A non-finite J is a term that stays +inf softened (no violation(), an infinite weight):
        // not rankable.
        if (!std::isfinite(violation_m_s) || !std::isfinite(j)) return std::numeric_limits<double>::infinity();
        j = std::max(j, 0.0);
        return fallback_violation_weight * violation_m_s + j / (1.0 + j);
    }

    /// Slopes that ramp each control from the applied command towards `target` as fast as eq. 16-17
    /// allow and then hold it (the profile's knot recursion, so the ramp lands on the target).
    void ramp_towards(const Control& target, Eigen::VectorXd& out) const
    {
        const auto& lim = profile_.limits();
        const double ds = settings_.horizon.segment_s();
        Control u = u0_.cwiseMax(lim.lower).cwiseMin(lim.upper);
        const Control goal = target.cwiseMax(lim.lower).cwiseMin(lim.upper);
        for (int k = 0; k < profile_.segments(); ++k)
            for (int i = 0; i < nu; ++i) {
                const double a = std::clamp((goal[i] - u[i]) / ds, lim.slope_lower[i], lim.slope_upper[i]);
                out[Eigen::Index{k} * nu + i] = a;
                u[i] = std::clamp(u[i] + a * ds, lim.lower[i], lim.upper[i]);
            }
    }

    /// The soft cost of one decision vector (single_), with its V and kinds.
    double soft_score_one(const Eigen::VectorXd& d, double& violation, ConstraintMask& kinds)
    {
        double c = 0.0;
        Eigen::Map<const Eigen::MatrixXd> pop(d.data(), d.size(), 1);
        run_block_safe<true>(pop, 0, 1, single_, &c);
        const bool ok = std::isfinite(c);
        violation = ok ? single_.violation[0] : std::numeric_limits<double>::infinity();
        kinds = ok ? single_.kinds[0] : unscored_mask;
        return c;
    }

    /// No finite cost: the least-violating candidate by the header's order, never the stale command.
    void fall_back()
    {
        Objective objective{this};
        struct SoftScope { // the soft pass ends whatever the optimizer throws
            bool& flag;
            explicit SoftScope(bool& f) : flag(f) { flag = true; }
            ~SoftScope() { flag = false; }
            SoftScope(const SoftScope&) = delete;
            SoftScope& operator=(const SoftScope&) = delete;
        } scope(soft_);
        double warm_v = 0.0, seed_v = 0.0, best_v = 0.0;
        ConstraintMask warm_k = 0, seed_k = 0, best_k = 0;
        const double warm_c = soft_score_one(warm_, warm_v, warm_k);
        double seed_c = std::numeric_limits<double>::infinity();
        if constexpr (dynamics::SafetyCommand<M>) {
            ramp_towards(Control(model_.safety_command(x0_)), seed_);
            seed_c = soft_score_one(seed_, seed_v, seed_k);
        }
        const bool from_seed = seed_c < warm_c;
        sol_.fallback_result = optimizer_.minimize(objective, bounds_, from_seed ? seed_ : warm_,
                                                   settings_.fallback_budget.value_or(settings_.budget));
        // The best of the search and its two seeds; ties to the search, then the warm start.
        double best_c = std::numeric_limits<double>::infinity();
        if (static_cast<bool>(sol_.fallback_result)) {
            best_ = sol_.fallback_result.x;
            best_c = soft_score_one(best_, best_v, best_k);
        }
        if (warm_c < best_c) best_ = warm_, best_c = warm_c, best_v = warm_v, best_k = warm_k;
        if (seed_c < best_c) {
            best_ = seed_, best_c = seed_c, best_v = seed_v, best_k = seed_k;
        } else if (std::isfinite(seed_c) && seed_k == mask_of(ConstraintKind::terrain)) {
            // The terrain escape (see the header): terrain alone violated, and the least-violating
            // candidate a dive or a steepening turn. Otherwise record_ holds best_'s rollout, the
            // prediction record_prediction() would roll out again.
            if (ends_in_a_dive(best_))
                best_ = seed_, best_c = seed_c, best_v = seed_v, best_k = seed_k;
            else
                recorded_ = true;
        }
        if (std::isfinite(best_c)) {
            sol_.mode = NmpcMode::fallback;
            decision_ = best_;
            sol_.violation_m_s = best_v;
            sol_.violated = (warm_k & ~unscored_mask) | best_k;
            if (sol_.violated == 0) sol_.violated = mask_of(ConstraintKind::other); // +inf from a non-soft term
            return;
        }
        sol_.held = true;
        sol_.violated = warm_k | unscored_mask;
        if constexpr (dynamics::SafetyCommand<M>) {
            sol_.mode = NmpcMode::safety_command;
            decision_ = seed_;
        } else {
            sol_.mode = NmpcMode::hold;
            decision_.setZero();
        }
    }

    /// Whether decision `d` ends its horizon below the height it starts at or banked steeper than
    /// the aircraft is now and than terrain_escape_bank_rad (its rollout from x0_, in record_):
    /// what the terrain escape does not fly. A rollout that throws counts as one.
    bool ends_in_a_dive(const Eigen::VectorXd& d)
    {
        if (!roll_out(d)) return true;
        const FlightSample end = flight_sample(model_, record_.back()), now = flight_sample(model_, x0_);
        return !(end.position_ned.z() <= now.position_ned.z()) ||
               std::abs(end.phi) > std::max(std::abs(now.phi), terrain_escape_bank_rad);
    }

    /// The BatchObjective handed to the optimizer: blocks of candidates, inline or on the pool.
    struct Objective {
        Nmpc* self;
        void operator()(Eigen::Ref<const Eigen::MatrixXd> pop, Eigen::Ref<Eigen::VectorXd> costs)
        {
            self->score(pop, costs);
        }
    };
    static_assert(optim::BatchObjective<Objective>);

    static CommandLimits<nu> make_limits(const M& m, const NmpcSettings& s)
    {
        CommandLimits<nu> lim;
        auto take = [](const Eigen::VectorXd& v, const char* what) {
            MMS_CHECK(v.size() == nu, "NmpcSettings: ", what, " has ", v.size(), " entries, the model has ", nu,
                      " controls");
            return Control(v);
        };
        lim.slope_lower = take(s.slope_lower, "slope_lower");
        lim.slope_upper = take(s.slope_upper, "slope_upper");
        if (s.command_lower.size() == 0 && s.command_upper.size() == 0) {
            if constexpr (dynamics::BoundedControls<M>) {
                lim.lower = m.control_lower();
                lim.upper = m.control_upper();
            } else {
                fail("NmpcSettings: the model publishes no control bounds: set command_lower and command_upper");
            }
        } else {
            lim.lower = take(s.command_lower, "command_lower");
            lim.upper = take(s.command_upper, "command_upper");
        }
        return lim;
    }

    /// Lets the cost re-centre its nominals on the measured state and applied command.
    void begin_solve()
    {
        const FlightSample f0 = flight_sample(model_, x0_);
        std::span<const ReferencePoint> ref;
        if (ref_) ref = ref_->points;
        detail::begin_solve_term(cost_, SolveStart{t0_, f0, std::span<const double>(u0_.data(), nu), ref});
        course_trig_.resize(ref.size()); // allocates on the first solve only
        for (std::size_t k = 0; k < ref.size(); ++k) course_trig_[k] = SinCos::of(ref[k].course);
    }

    void shift_warm_start(double t)
    {
        warm_.setZero();
        if (!solved_) return;
        const int nc = profile_.segments();
        const auto shift = static_cast<int>(std::lround((t - t_profile_) / settings_.horizon.segment_s()));
        for (int k = 0; k + shift < nc; ++k)
            if (shift >= 0)
                warm_.segment<nu>(Eigen::Index{k} * nu) = decision_.segment<nu>(Eigen::Index{k + shift} * nu);
    }

    void score(Eigen::Ref<const Eigen::MatrixXd> pop, Eigen::Ref<Eigen::VectorXd> costs)
    {
        if (soft_)
            score_as<true>(pop, costs);
        else
            score_as<false>(pop, costs);
    }

    template <bool Soft>
    void score_as(Eigen::Ref<const Eigen::MatrixXd> pop, Eigen::Ref<Eigen::VectorXd> costs)
    {
        MMS_CHECK(pop.rows() == profile_.decision_dim() && costs.size() == pop.cols(), "Nmpc objective: population ",
                  pop.rows(), " x ", pop.cols(), " with ", costs.size(), " costs");
        const Eigen::Index m = pop.cols(), b = block_for(m);
        const auto blocks = static_cast<std::size_t>((m + b - 1) / b);
        auto body = [&](std::size_t i, std::size_t worker) {
            // Sized by the thread that uses it (only when the block size changes: the first solve),
            // so its buffers come from that thread's allocator arena, apart from the other threads'.
            Scratch& s = scratch_[worker];
            if (s.x.cols() != b) s.init(profile_, b);
            const Eigen::Index j0 = static_cast<Eigen::Index>(i) * b;
            run_block_safe<Soft>(pop, j0, std::min(b, m - j0), s, costs.data() + j0);
        };
        if (pool_)
            pool_->parallel_for(blocks, body);
        else
            for (std::size_t i = 0; i < blocks; ++i) body(i, 0);
    }

    /// The block size for a population of m: the setting, or m split over the pool's threads.
    Eigen::Index block_for(Eigen::Index m) const noexcept
    {
        if (settings_.block_size > 0) return settings_.block_size;
        const auto threads = static_cast<Eigen::Index>(pool_ ? pool_->size() : 1);
        const Eigen::Index w = dynamics::lanes::active_width(); // the lanes the rollout runs (dispatched)
        const Eigen::Index per_thread = std::max<Eigen::Index>(1, (m + threads - 1) / threads);
        return std::min<Eigen::Index>(4096, (per_thread + w - 1) / w * w);
    }

    /// A block whose rollout throws (a candidate drove the model to a non-finite state) is
    /// re-run candidate by candidate; the failing ones cost +inf. Same arithmetic either way.
    template <bool Soft>
    void run_block_safe(const Eigen::Ref<const Eigen::MatrixXd>& pop, Eigen::Index j0, Eigen::Index count, Scratch& s,
                        double* costs)
    {
        try {
            run_block<Soft>(pop, j0, count, s, costs, nullptr);
        } catch (const Error&) {
            for (Eigen::Index c = 0; c < count; ++c) {
                try {
                    run_block<Soft>(pop, j0 + c, 1, s, costs + c, nullptr);
                } catch (const Error&) {
                    costs[c] = std::numeric_limits<double>::infinity();
                }
            }
        }
    }

    /// Rolls out candidates j0 .. j0 + count - 1 (count <= block size; the rest of the block
    /// repeats the last one) and writes their costs; `record` gets candidate j0's states. Soft: the
    /// fallback's soft cost, with each candidate's V and kinds left in s.violation and s.kinds.
    template <bool Soft>
    void run_block(const Eigen::Ref<const Eigen::MatrixXd>& pop, Eigen::Index j0, Eigen::Index count, Scratch& s,
                   double* costs, std::vector<State>* record) const
    {
        const Eigen::Index b = s.x.cols();
        for (Eigen::Index c = 0; c < b; ++c) {
            s.profiles->set(c, u0_, pop.col(j0 + std::min(c, count - 1)));
            s.x.col(c) = x0_;
            s.cost[c] = 0.0;
            if constexpr (Soft) s.violation[c] = 0.0, s.kinds[static_cast<std::size_t>(c)] = 0;
        }
        // Step k (k < steps) takes the block from x_k to x_{k+1} under u_k; stage k (k >= 1) is
        // scored at x_k with the command and slope of the step into it (u_{k-1}), once the step
        // from x_k has given the sampler x_k's air data.
        for (int k = 0; k <= steps_; ++k) {
            s.x.swap(s.x_stage); // x_k to x_stage (no copy: the step writes x_{k+1} to s.x)
            if (k < steps_) {
                // Every candidate's profile has the controller's time grid: the step is located once.
                const typename Profile::Place place = profile_.locate((k + 0.5) * dt_);
                s.profiles->at(place, s.u_next);
                s.profiles->slope_at(place, s.slope_next);
                s.sampler.step(model_, s.rk, s.x_stage, s.x, s.u_next, dt_);
            } else {
                s.sampler.finish(model_, s.x_stage);
            }
            if (k > 0) score_stage<Soft>(k, count, s);
            s.u.swap(s.u_next); // (u_next's storage is refilled by the next step)
            s.slope.swap(s.slope_next);
            if (record) (*record)[static_cast<std::size_t>(k)] = s.x_stage.col(0);
        }
        for (Eigen::Index c = 0; c < count; ++c) costs[c] = Soft ? soft_cost(s.violation[c], s.cost[c]) : s.cost[c];
    }

    /// Adds stage k's cost (at the states in s.x_stage, the command and slope in s.u and s.slope)
    /// of candidates 0 .. count - 1 to s.cost (Soft: the soft cost's parts).
    template <bool Soft>
    void score_stage(int k, Eigen::Index count, Scratch& s) const
    {
        s.sampler.sample(model_, s.x_stage, count, s.samples);
        const StageBlock block{.k = k,
                               .steps = steps_,
                               .t_s = t0_ + k * dt_,
                               .dt = dt_,
                               .flight =
                                   std::span<const FlightSample>(s.samples.data(), static_cast<std::size_t>(count)),
                               .state = s.x_stage.data(),
                               .control = s.u.data(),
                               .slope = s.slope.data(),
                               .state_dim = nx,
                               .control_dim = nu,
                               .ref = ref_->points[static_cast<std::size_t>(k)],
                               .course_trig = static_cast<std::size_t>(k) < course_trig_.size()
                                                  ? &course_trig_[static_cast<std::size_t>(k)]
                                                  : nullptr};
        if constexpr (Soft) {
            for (Eigen::Index c = 0; c < count; ++c) {
                SoftStageCost sc;
                detail::add_soft_stage(cost_, block.stage(static_cast<std::size_t>(c)), sc);
                s.cost[c] += dt_ * sc.cost;
                s.violation[c] += dt_ * sc.violation;
                s.kinds[static_cast<std::size_t>(c)] |= sc.kinds;
            }
        } else {
            // The cost's batch form (or its stage() per candidate): the same sum per candidate.
            s.stage_cost.head(count).setZero();
            detail::add_stage_costs(cost_, block,
                                    std::span<double>(s.stage_cost.data(), static_cast<std::size_t>(count)));
            for (Eigen::Index c = 0; c < count; ++c) s.cost[c] += dt_ * s.stage_cost[c];
        }
    }

    /// Decision `d`'s rollout from x0_ into record_; false when it throws (diverged).
    bool roll_out(const Eigen::VectorXd& d)
    {
        double c = 0.0;
        Eigen::Map<const Eigen::MatrixXd> pop(d.data(), d.size(), 1);
        try {
            run_block<false>(pop, 0, 1, single_, &c, &record_);
        } catch (const Error&) {
            return false;
        }
        return true;
    }

    void record_prediction()
    {
        if (recorded_ || roll_out(decision_))
            for (std::size_t k = 0; k < record_.size(); ++k) sol_.predicted[k] = record_[k];
        else
            for (auto& p : sol_.predicted) p = x0_; // the held command diverged: nothing to show
        for (int k = 0; k < steps_; ++k) sol_.commands[static_cast<std::size_t>(k)] = profile_.at((k + 0.5) * dt_);
    }

    /// The bank up to which the least-violating candidate's end is not counted a steepening turn
    /// by the terrain escape, from wings level (a small correction is not a turn away).
    static constexpr double terrain_escape_bank_rad = 0.175; // 10 deg

    M model_;
    O optimizer_;
    Cost cost_;
    NmpcSettings settings_;
    ThreadPool* pool_;
    Profile profile_;
    optim::Bounds bounds_;
    int steps_ = 0;
    double dt_ = 0.0;
    double t_profile_ = 0.0; ///< the time the current profile starts at
    bool solved_ = false;
    bool soft_ = false; ///< the objective scores the fallback's soft cost (fall_back() only)
    bool recorded_ = false; ///< record_ holds decision_'s rollout already (fall_back() only)
    Eigen::VectorXd decision_, warm_;
    Eigen::VectorXd seed_, best_; ///< the fallback's safety seed and its best candidate
    Control u0_ = Control::Zero();
    State x0_ = State::Zero();
    double t0_ = 0.0;
    const ReferenceWindow* ref_ = nullptr;
    std::vector<SinCos> course_trig_; ///< the window's, per step (begin_solve)
    std::vector<Scratch> scratch_; ///< one per pool thread
    Scratch single_; ///< one candidate: evaluate() and the recorded prediction
    std::vector<State> record_;
    Solution sol_;
};

} // namespace mms::control
