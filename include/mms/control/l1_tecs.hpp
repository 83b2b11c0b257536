// mms/control/l1_tecs.hpp — a conventional fixed-wing autopilot beside the NMPC, the kind PX4 and
// ArduPilot fly, for the 6-DOF Aerosonde (dynamics::FixedWing) in the same mission::ClosedLoop
// (it models control::ClosedLoopController): L1 lateral guidance (Park, Deyst & How 2004) on the
// reference window's path with the path's curvature fed forward, total-energy control (TECS,
// Lambregts) of altitude and airspeed through throttle and pitch, and inner PID loops: roll ->
// aileron, pitch with q damping -> elevator, sideslip and yaw-rate (turn coordination) -> rudder.
// Equations, gains and their reasons: docs/l1_tecs.md.
//
// It runs at the integration rate: the loop must call solve() every step (solve_hz = the
// horizon's integration_hz, 40 Hz; ClosedLoop refuses another rate, control::RunsEveryStep), and
// each solve computes the command of that step from the state just measured (no held command: a
// solve more than one step after the previous one is an mms::Error too). Air data (airspeed, sideslip, air-path climb)
// are against the model's wind, which the loop sets to the wind estimate before each solve; the ground track comes from
// the state.
#pragma once

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

#include <Eigen/Core>

#include "mms/control/command_profile.hpp"
#include "mms/control/concepts.hpp"
#include "mms/control/flight_sample.hpp"
#include "mms/core/angles.hpp"
#include "mms/core/error.hpp"
#include "mms/core/frames.hpp"
#include "mms/dynamics/fixed_wing.hpp"
#include "mms/control/reference_window.hpp"
#include "mms/optim/problem.hpp"

namespace mms::control {

/// The autopilot's gains and limits. Surface gains are in "moment" units: rad of surface that
/// rolls right, pitches up or yaws right (the signs of the airframe's control derivatives turn
/// them into aileron, elevator and rudder), so one set flies AeroSim's and Beard & McLain's signs.
struct L1TecsSettings {
    double window_s = 4.0; ///< the reference window the loop fills: the path ahead
    double integration_hz = 40.0; ///< the plant's step rate, also the rate the autopilot runs at

    // L1 lateral guidance.
    double l1_period_s = 9.0; ///< PX4's L1 period: L1 = damping x period x ground speed / pi
    double l1_damping = 0.75; ///< lateral acceleration gain 4 damping^2 (Park's 2 at 1/sqrt 2)
    double l1_min_m = 15.0; ///< L1 never shorter (a slow ground speed in a headwind)
    /// The path's curvature is read this far ahead. 0: the reference's course rate is a +-1 s
    /// central difference, whose ramp already starts 1 s before a curvature step; 0.4 s more
    /// doubled the RMS on the valley path.
    double curvature_lead_s = 0.0;
    double max_bank_rad = 0.7; ///< the NMPC's attitude limit (40 deg): 8 m/s tailwind turns need 38
    // Roll loop (bank command -> aileron).
    double roll_kp = 2.5, roll_ki = 1.0, roll_kd = 0.05; ///< per rad, per rad s, per rad/s
    // Yaw: sideslip to zero (rudder trim by the integrator) and yaw rate about the coordinated one.
    double beta_kp = 3.0, beta_ki = 2.0, yaw_rate_kd = 0.6;

    // TECS: altitude and airspeed errors become climb-angle and acceleration demands.
    double height_gain = 2.0; ///< 1/s: climb rate demand per m of altitude error
    double speed_gain = 0.5; ///< 1/s: acceleration demand per m/s of airspeed error
    double max_climb_rad = 0.2; ///< the climb/descent angle demand's limit
    double max_accel_mps2 = 2.0; ///< the acceleration demand's limit
    double speed_weight = 1.0; ///< PX4's SPDWEIGHT: 0 pitch holds height only, 2 speed only, 1 both
    /// At idle throttle with an energy excess only the pitch is left to take energy out of the
    /// height: the pitch then holds the height alone (speed weight 0) and lets the airspeed rise
    /// up to this much above the reference (ArduPilot's TECS option that lets descents exceed the
    /// cruise speed, for airframes whose idle glide cannot shed the excess at cruise). An updraft
    /// stronger than the idle sink is then paid for in airspeed, whose drag takes it out, not in
    /// height. 0: off (the pitch keeps speed_weight).
    double idle_overspeed_mps = 8.0;
    double weight_time_constant_s = 1.0; ///< the speed weight moves to the saturated one this smoothly
    double throttle_kp = 1.2, throttle_ki = 0.5, throttle_ff = 1.0; ///< per rad of energy-rate error / demand
    double pitch_kp = 2.0, pitch_ki = 1.0; ///< pitch demand per rad of energy-balance-rate error (and /s)
    double max_pitch_rad = 0.35; ///< the NMPC's pitch limit
    // Pitch loop (pitch command -> elevator).
    double pitch_att_kp = 2.0, pitch_att_ki = 1.0, pitch_att_kd = 0.3; ///< per rad, per rad s, per rad/s

    void validate() const
    {
        auto positive = [](double v, const char* what) {
            MMS_CHECK(std::isfinite(v) && v > 0.0, "L1TecsSettings: ", what, " must be > 0 and finite, got ", v);
        };
        auto non_negative = [](double v, const char* what) {
            MMS_CHECK(std::isfinite(v) && v >= 0.0, "L1TecsSettings: ", what, " must be >= 0 and finite, got ", v);
        };
        positive(window_s, "window_s");
        positive(integration_hz, "integration_hz");
        MMS_CHECK(Horizon::whole(window_s * integration_hz) && window_s * integration_hz >= 2.0,
                  "L1TecsSettings: window_s x integration_hz must be a whole number of steps >= 2, got ",
                  window_s * integration_hz);
        positive(l1_period_s, "l1_period_s");
        positive(l1_damping, "l1_damping");
        positive(l1_min_m, "l1_min_m");
        non_negative(curvature_lead_s, "curvature_lead_s");
        MMS_CHECK(curvature_lead_s < window_s, "L1TecsSettings: curvature_lead_s ", curvature_lead_s,
                  " s must be inside the window of ", window_s, " s");
        MMS_CHECK(std::isfinite(max_bank_rad) && max_bank_rad > 0.0 && max_bank_rad < 1.3,
                  "L1TecsSettings: max_bank_rad must be in (0, 1.3), got ", max_bank_rad);
        MMS_CHECK(std::isfinite(max_pitch_rad) && max_pitch_rad > 0.0 && max_pitch_rad < 1.3,
                  "L1TecsSettings: max_pitch_rad must be in (0, 1.3), got ", max_pitch_rad);
        MMS_CHECK(std::isfinite(max_climb_rad) && max_climb_rad > 0.0 && max_climb_rad < 1.0,
                  "L1TecsSettings: max_climb_rad must be in (0, 1), got ", max_climb_rad);
        positive(max_accel_mps2, "max_accel_mps2");
        MMS_CHECK(std::isfinite(speed_weight) && speed_weight >= 0.0 && speed_weight <= 2.0,
                  "L1TecsSettings: speed_weight must be in [0, 2], got ", speed_weight);
        non_negative(idle_overspeed_mps, "idle_overspeed_mps");
        positive(weight_time_constant_s, "weight_time_constant_s");
        positive(height_gain, "height_gain");
        positive(speed_gain, "speed_gain");
        positive(roll_kp, "roll_kp");
        positive(pitch_att_kp, "pitch_att_kp");
        positive(throttle_kp, "throttle_kp");
        positive(pitch_kp, "pitch_kp");
        for (double v : {roll_ki, roll_kd, beta_kp, beta_ki, yaw_rate_kd, throttle_ki, throttle_ff, pitch_ki,
                         pitch_att_ki, pitch_att_kd})
            non_negative(v, "an integral, damping or feed-forward gain");
    }
};

/// One autopilot step: what the loop reads (SolveReport: `result.cost` is the squared tracking
/// error at the step, no search: 0 evaluations, never held) and the guidance's own figures.
struct L1TecsSolution {
    double t_s = 0.0;
    optim::OptimResult result{};
    double solve_time_s = 0.0;
    bool held = false;
    double cross_track_m = 0.0; ///< right of the path positive
    double altitude_error_m = 0.0; ///< reference minus aircraft
    double airspeed_error_mps = 0.0;
    double l1_m = 0.0;
    double lateral_accel_mps2 = 0.0;
    double bank_command_rad = 0.0, pitch_command_rad = 0.0;
};

template <class Prop>
class L1Tecs {
public:
    using Model = dynamics::FixedWing<Prop>;
    using State = typename Model::State;
    using Control = typename Model::Control;
    using Solution = L1TecsSolution;
    /// ClosedLoop checks solve_hz = integration_hz (control::RunsEveryStep).
    static constexpr bool runs_every_step = true;

    explicit L1Tecs(Model model, L1TecsSettings settings = {})
        : model_(std::move(model)), settings_(settings),
          horizon_{settings.window_s, settings.window_s, settings.integration_hz, settings.integration_hz}
    {
        settings_.validate();
        horizon_.validate();
        const auto& c = model_.airframe().aero;
        MMS_CHECK(c.roll_da != 0.0 && c.pitch_de != 0.0 && c.yaw_dr != 0.0,
                  "L1Tecs: the airframe needs non-zero roll_da, pitch_de and yaw_dr to be steered");
        MMS_CHECK(c.lift_alpha > 0.0, "L1Tecs: the airframe's lift_alpha must be > 0, got ", c.lift_alpha);
        sign_.setOnes();
        sign_[dynamics::idx::aileron] = c.roll_da > 0.0 ? 1.0 : -1.0;
        sign_[dynamics::idx::elevator] = c.pitch_de < 0.0 ? -1.0 : 1.0; // nose up: Cm_de de > 0
        sign_[dynamics::idx::rudder] = c.yaw_dr > 0.0 ? 1.0 : -1.0;
        lower_ = model_.control_lower();
        upper_ = model_.control_upper();
        reset(0.0, 0.5 * (lower_ + upper_));
    }

    [[nodiscard]] Model& model() noexcept { return model_; }
    [[nodiscard]] const Model& model() const noexcept { return model_; }
    [[nodiscard]] const L1TecsSettings& settings() const noexcept { return settings_; }
    [[nodiscard]] const Horizon& horizon() const noexcept { return horizon_; }
    [[nodiscard]] int steps() const noexcept { return horizon_.steps(); }
    [[nodiscard]] double dt() const noexcept { return horizon_.dt(); }
    [[nodiscard]] const Solution& last_solution() const noexcept { return sol_; }

    /// Starts from the command applied at t (e.g. the trim): the surface and throttle
    /// integrators take its values (a bumpless start); the pitch integrator the first measured pitch.
    void reset(double t, const Control& applied)
    {
        require_finite(t, "L1Tecs::reset: time");
        MMS_CHECK(applied.allFinite(), "L1Tecs::reset: the applied command must be finite");
        u_ = applied.cwiseMax(lower_).cwiseMin(upper_);
        namespace ix = dynamics::idx;
        i_aileron_ = sign_[ix::aileron] * u_[ix::aileron];
        i_elevator_ = sign_[ix::elevator] * u_[ix::elevator];
        i_rudder_ = sign_[ix::rudder] * u_[ix::rudder];
        i_throttle_ = u_[ix::throttle];
        i_pitch_ = 0.0;
        t_last_ = t;
        solved_ = false;
    }

    /// One autopilot step at t from the measured state x along `ref` (steps + 1 points at dt
    /// from t). Throws mms::Error on a non-finite state or time, a window of the wrong size or
    /// step, or a solve more than one step after the previous one (the loop's solve rate below
    /// the integration rate would hold stale commands).
    const Solution& solve(double t, const State& x, const ReferenceWindow& ref)
    {
        const auto t_start = std::chrono::steady_clock::now();
        require_finite(t, "L1Tecs::solve: time");
        MMS_CHECK(x.allFinite(), "L1Tecs::solve: the measured state has a non-finite element");
        MMS_CHECK(ref.steps() == steps(), "L1Tecs::solve: the reference window has ", ref.points.size(),
                  " points, the autopilot needs steps + 1 = ", steps() + 1);
        MMS_CHECK(std::abs(ref.dt - dt()) <= 1e-12 * dt(), "L1Tecs::solve: the reference window's dt ", ref.dt,
                  " s differs from the step ", dt(), " s");
        const double h = solved_ ? t - t_last_ : 0.0;
        MMS_CHECK(h >= -1e-9 * dt() && h <= dt() * (1.0 + 1e-6), "L1Tecs::solve: ", h,
                  " s since the previous solve; the autopilot runs every step (solve_hz = integration_hz = ",
                  settings_.integration_hz, " Hz)");
        namespace ix = dynamics::idx;
        const FlightSample f = flight_sample(model_, x);
        const double g = model_.airframe().gravity;
        const Vec3 wind = model_.environment().wind.steady_ned;
        const Vec3 vg = f.velocity_ned, va = vg - wind;
        const double airspeed = std::max(f.airspeed, 1.0);
        const Along a = along_window(ref, f.position_ned);
        const ReferencePoint& r = a.at;

        // L1 on the path's tangent at the closest point (PX4's form of Park's law), plus the
        // centripetal acceleration of the path's curvature at the ground speed.
        const double vgh = std::max(std::hypot(vg.x(), vg.y()), 1.0);
        const double chi = std::atan2(vg.y(), vg.x());
        const Vec3 normal(-std::sin(r.course), std::cos(r.course), 0.0);
        Vec3 d = f.position_ned - r.position_ned;
        d.z() = 0.0;
        const double xtrack = d.dot(normal);
        const double l1 = std::max(settings_.l1_min_m, settings_.l1_damping * settings_.l1_period_s * vgh / pi);
        const double eta1 = std::asin(std::clamp(xtrack / l1, -std::sqrt(0.5), std::sqrt(0.5)));
        const double eta = std::clamp(-eta1 - angle_diff(chi, r.course), -0.5 * pi, 0.5 * pi);
        const double k_l1 = 4.0 * settings_.l1_damping * settings_.l1_damping;
        const double curvature = a.lead_course_rate / std::max(a.lead_ground_speed, 1.0);
        const double accel = k_l1 * vgh * vgh / l1 * std::sin(eta) + vgh * vgh * curvature;
        // The turn's acceleration is normal to the air velocity: crabbed, only cos(crab) of it
        // turns the ground track.
        const double crab = angle_diff(std::atan2(va.y(), va.x()), chi);
        const double bank_cmd = std::clamp(std::atan(accel / (g * std::max(std::cos(crab), 0.5))),
                                           -settings_.max_bank_rad, settings_.max_bank_rad);

        // TECS: climb-angle and acceleration demands; throttle closes the total energy rate,
        // pitch its balance between height and speed.
        const double alt = -f.position_ned.z(), alt_ref = -r.position_ned.z();
        const double vs_limit = airspeed * std::sin(settings_.max_climb_rad);
        const double vs_cmd =
            std::clamp(vgh * std::tan(r.climb) + settings_.height_gain * (alt_ref - alt), -vs_limit, vs_limit);
        const double gamma_cmd = std::asin(vs_cmd / airspeed);
        const double gamma = std::asin(std::clamp(-va.z() / airspeed, -1.0, 1.0));
        const double v_ref = r.airspeed;
        const double accel_cmd = std::clamp(settings_.speed_gain * (v_ref - f.airspeed), -settings_.max_accel_mps2,
                                            settings_.max_accel_mps2);
        const double vdot = air_acceleration(x, f, va, airspeed);
        const double e_gamma = gamma_cmd - gamma, e_accel = (accel_cmd - vdot) / g;
        const double e_total = e_gamma + e_accel;
        if (!solved_) { // bumpless: the pitch demand starts at the pitch flown
            i_pitch_ = f.theta;
            speed_weight_ = settings_.speed_weight;
        }
        const double thr_raw =
            i_throttle_ + settings_.throttle_kp * e_total + settings_.throttle_ff * (gamma_cmd + accel_cmd / g);
        const double thr = std::clamp(thr_raw, lower_[ix::throttle], upper_[ix::throttle]);
        // The throttle at idle with energy to shed and the aircraft high: the pitch holds the
        // height alone while the airspeed stays below the overspeed allowance.
        const bool shed_by_pitch = settings_.idle_overspeed_mps > 0.0 && thr_raw < lower_[ix::throttle] &&
                                   alt > alt_ref && f.airspeed < v_ref + settings_.idle_overspeed_mps;
        const double weight_target = shed_by_pitch ? 0.0 : settings_.speed_weight;
        speed_weight_ += (weight_target - speed_weight_) * std::min(h / settings_.weight_time_constant_s, 1.0);
        const double e_balance = (2.0 - speed_weight_) * e_gamma - speed_weight_ * e_accel;
        integrate(i_throttle_, settings_.throttle_ki * e_total * h, thr_raw, thr, lower_[ix::throttle],
                  upper_[ix::throttle]);
        const double pitch_raw = i_pitch_ + settings_.pitch_kp * e_balance + turn_pitch(f, airspeed);
        const double pitch_cmd = std::clamp(pitch_raw, -settings_.max_pitch_rad, settings_.max_pitch_rad);
        integrate(i_pitch_, settings_.pitch_ki * e_balance * h, pitch_raw, pitch_cmd, -settings_.max_pitch_rad,
                  settings_.max_pitch_rad);

        // Inner loops, in moment units (roll right, nose up, nose right positive).
        const double e_phi = bank_cmd - f.phi;
        const double m_a =
            surface(ix::aileron, i_aileron_, settings_.roll_kp * e_phi - settings_.roll_kd * f.rates_body.x(),
                    settings_.roll_ki * e_phi * h);
        const double sphi = std::sin(f.phi);
        const double q_turn = g * sphi * std::tan(f.phi) / airspeed; // a level turn's pitch rate
        const double r_turn = g * sphi * std::cos(f.theta) / airspeed;
        const double e_theta = pitch_cmd - f.theta;
        const double m_e =
            surface(ix::elevator, i_elevator_,
                    settings_.pitch_att_kp * e_theta - settings_.pitch_att_kd * (f.rates_body.y() - q_turn),
                    settings_.pitch_att_ki * e_theta * h);
        const double m_r = surface(ix::rudder, i_rudder_,
                                   settings_.beta_kp * f.beta - settings_.yaw_rate_kd * (f.rates_body.z() - r_turn),
                                   settings_.beta_ki * f.beta * h);
        u_[ix::aileron] = sign_[ix::aileron] * m_a;
        u_[ix::elevator] = sign_[ix::elevator] * m_e;
        u_[ix::rudder] = sign_[ix::rudder] * m_r;
        u_[ix::throttle] = thr;

        sol_.t_s = t;
        sol_.held = false;
        sol_.cross_track_m = xtrack;
        sol_.altitude_error_m = alt_ref - alt;
        sol_.airspeed_error_mps = v_ref - f.airspeed;
        sol_.l1_m = l1;
        sol_.lateral_accel_mps2 = accel;
        sol_.bank_command_rad = bank_cmd;
        sol_.pitch_command_rad = pitch_cmd;
        sol_.result.x = u_;
        sol_.result.cost = xtrack * xtrack + sol_.altitude_error_m * sol_.altitude_error_m +
                           sol_.airspeed_error_mps * sol_.airspeed_error_mps;
        sol_.result.evaluations = 0;
        sol_.result.generations = 0;
        sol_.result.status = optim::OptimStatus::converged; // an explicit law: no search to fail
        t_last_ = t;
        solved_ = true;
        sol_.solve_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
        return sol_;
    }

    /// The command of the step [t, t + dt]: the one the solve at t computed. (The loop also
    /// asks for the row it logs when a flight stops before or in a solve: the last command, never
    /// flown, so this does not throw.)
    [[nodiscard]] Control command_for_step(double) const noexcept { return u_; }

private:
    /// The path at the aircraft: the closest point of the window's polyline (horizontally; the
    /// first and last segments extended, so an aircraft ahead of or behind the window still
    /// projects), interpolated; and the course rate and ground speed curvature_lead_s further on.
    struct Along {
        ReferencePoint at;
        double lead_course_rate = 0.0, lead_ground_speed = 0.0;
    };

    Along along_window(const ReferenceWindow& ref, const Vec3& p) const
    {
        const auto& pts = ref.points;
        const std::size_t n = pts.size();
        double best = std::numeric_limits<double>::infinity(), best_s = 0.0;
        std::size_t best_k = 0;
        for (std::size_t k = 0; k + 1 < n; ++k) {
            const Eigen::Vector2d a = pts[k].position_ned.head<2>(), b = pts[k + 1].position_ned.head<2>();
            const Eigen::Vector2d ab = b - a;
            const double l2 = ab.squaredNorm();
            double s = l2 > 0.0 ? (p.head<2>() - a).dot(ab) / l2 : 0.0;
            s = std::min(s, k + 2 < n ? 1.0 : s);
            s = std::max(s, k > 0 ? 0.0 : s);
            const double d2 = (a + s * ab - p.head<2>()).squaredNorm();
            if (d2 < best) best = d2, best_s = s, best_k = k;
        }
        Along out;
        out.at = interpolate(pts[best_k], pts[best_k + 1], best_s);
        const double lead = static_cast<double>(best_k) + std::max(best_s, 0.0) + settings_.curvature_lead_s / ref.dt;
        const auto j = std::min(static_cast<std::size_t>(lead), n - 2);
        const double s = std::clamp(lead - static_cast<double>(j), 0.0, 1.0);
        out.lead_course_rate = (1.0 - s) * pts[j].course_rate + s * pts[j + 1].course_rate;
        out.lead_ground_speed = (1.0 - s) * ground_speed_of(pts[j]) + s * ground_speed_of(pts[j + 1]);
        return out;
    }

    static ReferencePoint interpolate(const ReferencePoint& a, const ReferencePoint& b, double s)
    {
        ReferencePoint r = a;
        r.position_ned = a.position_ned + s * (b.position_ned - a.position_ned);
        r.course = wrap_pi(a.course + s * angle_diff(b.course, a.course));
        const double w = std::clamp(s, 0.0, 1.0); // the rest is not extrapolated
        r.climb = a.climb + w * (b.climb - a.climb);
        r.airspeed = a.airspeed + w * (b.airspeed - a.airspeed);
        r.course_rate = a.course_rate + w * (b.course_rate - a.course_rate);
        r.ground_speed = ground_speed_of(a) + w * (ground_speed_of(b) - ground_speed_of(a));
        return r;
    }

    /// The rate of change of the airspeed (the along-air-velocity acceleration an accelerometer
    /// would give), from the model at the measured state under the last command.
    double air_acceleration(const State& x, const FlightSample& f, const Vec3& va, double airspeed) const
    {
        namespace ix = dynamics::idx;
        const State xd = model_.derivative(x, u_);
        const Vec3 vb = f.velocity_body, w = f.rates_body;
        const Vec3 vb_dot(xd[ix::u], xd[ix::v], xd[ix::w]);
        const Vec3 a_ned = ned_from_body(f.phi, f.theta, f.psi) * (vb_dot + w.cross(vb)); // steady wind: the air's too
        return va.dot(a_ned) / airspeed;
    }

    /// The extra pitch a banked turn needs at the current bank: the lift of the load factor
    /// 1 / cos(bank) at the angle of attack the linear lift curve gives, seen through the bank.
    double turn_pitch(const FlightSample& f, double airspeed) const
    {
        const auto& af = model_.airframe();
        const double rho = model_.environment().atmosphere.at(-f.position_ned.z()).density;
        const double qs = 0.5 * rho * airspeed * airspeed * af.wing_area;
        const double cl_level = model_.mass_properties().mass * af.gravity / qs;
        const double c = std::max(std::cos(f.phi), 0.5);
        const double alpha_level = (cl_level - af.aero.lift0) / af.aero.lift_alpha;
        const double alpha_turn = (cl_level / c - af.aero.lift0) / af.aero.lift_alpha;
        return alpha_turn * c - alpha_level;
    }

    /// A surface's command (moment units) from its integrator and its PD part; the integrator
    /// moves by `di` unless the command is saturated in that direction (anti-windup).
    double surface(int i, double& integrator, double pd, double di) const
    {
        const double lo = std::min(sign_[i] * lower_[i], sign_[i] * upper_[i]);
        const double hi = std::max(sign_[i] * lower_[i], sign_[i] * upper_[i]);
        const double raw = integrator + pd;
        const double out = std::clamp(raw, lo, hi);
        integrate(integrator, di, raw, out, lo, hi);
        return std::clamp(integrator + pd, lo, hi);
    }

    static void integrate(double& integrator, double di, double raw, double out, double lo, double hi) noexcept
    {
        if ((raw > out && di > 0.0) || (raw < out && di < 0.0)) return;
        integrator = std::clamp(integrator + di, lo, hi);
    }

    Model model_;
    L1TecsSettings settings_;
    Horizon horizon_;
    Control sign_ = Control::Ones(), lower_ = Control::Zero(), upper_ = Control::Zero();
    Control u_ = Control::Zero();
    double i_aileron_ = 0.0, i_elevator_ = 0.0, i_rudder_ = 0.0, i_throttle_ = 0.0, i_pitch_ = 0.0;
    double speed_weight_ = 1.0; ///< the pitch's speed weight in force (settings' or the saturated one)
    double t_last_ = 0.0;
    bool solved_ = false;
    Solution sol_{};
};

static_assert(ClosedLoopController<L1Tecs<dynamics::PistonPropeller>>);

} // namespace mms::control
