// mms/dynamics/fixed_wing_model.hpp — the rigid-body 6-DOF fixed-wing model in body axes with NED
// position and the propeller speed as a state: the paper's eq. 18 state and eq. 20 dynamics,
// with AeroSim's force/moment build-up (docs/aerosonde.md §2) or Beard & McLain's (§3.3).
//
// State (eq. 18): u v w [m/s, body, relative to the ground]  p q r [rad/s, body]
//   phi theta psi [rad, 3-2-1]  x y z [m, NED, z = -altitude above mean sea level]  omega_p [rad/s].
// Control: elevator, aileron, rudder [rad], throttle [0..1]. Signs are those of the loaded
//   coefficient set: AeroSim's positive elevator = trailing edge down -> nose down (Cm_de < 0);
//   positive rudder -> nose left (Cn_dr < 0); AeroSim's positive aileron rolls left (Cl_da < 0),
//   Beard & McLain's rolls right (Cl_da > 0).
// Controls outside the bounds are CLAMPED (an actuator saturates) by derivative(); NaN/inf in the
// state or control throws mms::Error naming the element. The environment (atmosphere, wind) is
// part of the model value: predictions see a frozen wind, the plant simulator calls set_wind().
// This header is the scalar model and the batch forms' entry points; their lane kernels are
// compiled per ISA in fixed_wing_lanes.hpp, which a batch call needs (fixed_wing.hpp includes both).
#pragma once

#include <algorithm>
#include <cmath>

#include <Eigen/Core>

#include "mms/core/angles.hpp"
#include "mms/core/error.hpp"
#include "mms/dynamics/airframe.hpp"
#include "mms/dynamics/atmosphere.hpp"
#include "mms/dynamics/batch_math.hpp"
#include "mms/dynamics/concepts.hpp"
#include "mms/dynamics/propulsion.hpp"
#include "mms/dynamics/wind.hpp"

namespace mms::dynamics {

/// Indices of the paper's 13-element state (eq. 18) and the 4 controls (eq. 12).
namespace idx {
inline constexpr int u = 0, v = 1, w = 2, p = 3, q = 4, r = 5, phi = 6, theta = 7, psi = 8, x = 9, y = 10, z = 11,
                     omega = 12;
inline constexpr int elevator = 0, aileron = 1, rudder = 2, throttle = 3;
} // namespace idx

/// The inertia terms of the rigid-body rotational equations with a body x-z plane of symmetry
/// (Beard & McLain, Small Unmanned Aircraft, eq. 3.13, their Gamma_1..Gamma_8; Stevens & Lewis
/// eq. 1.7-23 in other letters): with G = Jx Jz - Jxz^2,
///   p_dot = G1 p q - G2 q r + G3 l + G4 n,  q_dot = G5 p r - G6 (p^2 - r^2) + m / Jy,
///   r_dot = G7 p q - G1 q r + G4 l + G8 n.
struct InertiaTerms {
    double g1 = 0, g2 = 0, g3 = 0, g4 = 0, g5 = 0, g6 = 0, g7 = 0, g8 = 0, inv_jy = 0;

    static InertiaTerms of(const MassProperties& m) noexcept
    {
        const double g = m.jx * m.jz - m.jxz * m.jxz;
        InertiaTerms t;
        t.g1 = (m.jx - m.jy + m.jz) * m.jxz / g;
        t.g2 = (m.jz * (m.jz - m.jy) + m.jxz * m.jxz) / g;
        t.g3 = m.jz / g;
        t.g4 = m.jxz / g;
        t.g5 = (m.jz - m.jx) / m.jy;
        t.g6 = m.jxz / m.jy;
        t.g7 = (m.jx * (m.jx - m.jy) + m.jxz * m.jxz) / g;
        t.g8 = m.jx / g;
        t.inv_jy = 1.0 / m.jy;
        return t;
    }
};

/// The environment of a model value.
struct Environment {
    Atmosphere atmosphere = Atmosphere::isa();
    Wind wind{};
};

/// Everything the force model computed at one (x, u): for logging, tests and trim.
struct FlightOutputs {
    double airspeed = 0, alpha = 0, beta = 0, alpha_dot = 0; ///< unsaturated air data
    double dynamic_pressure = 0;
    double lift_coeff = 0, drag_coeff = 0, side_coeff = 0;
    Vec3 aero_force = Vec3::Zero();   ///< N, body
    Vec3 moment_cg = Vec3::Zero();    ///< N m, body, about the CG (aero + propulsion)
    PropulsionForces propulsion{};
    AirState air{};
};

template <Propulsion Prop>
class FixedWing {
public:
    using State = Eigen::Matrix<double, 13, 1>;
    using Control = Eigen::Matrix<double, 4, 1>;
    static constexpr int state_dim = 13, control_dim = 4;
    using StateBatch = Eigen::Matrix<double, 13, Eigen::Dynamic>;
    /// |theta| from here on is within 1e-6 of the Euler-angle singularity (cos theta < 1e-6):
    /// derivative() throws (public for an observation that keeps a measured state inside it).
    static constexpr double max_pitch = 1.5707953267948966;
    using ControlBatch = Eigen::Matrix<double, 4, Eigen::Dynamic>;

    FixedWing(AirframeParams airframe, Prop propulsion, Environment env = {})
        : a_(airframe), prop_(std::move(propulsion)), env_(env)
    {
        a_.validate();
        prop_.validate();
        env_.wind.validate();
        m_ = a_.mass_properties();
        gam_ = InertiaTerms::of(m_);
        r_ac_ = a_.aero_center - m_.cg;
        r_hub_ = a_.prop_hub - m_.cg;
        k_ = a_.induced_drag_factor();
        inv_m_ = 1.0 / m_.mass;
        // Once per model, not per lane block: four libm calls were 5 % of a batch rollout.
        if (std::isfinite(a_.alpha_min))
            alpha_lim_.sin_min = std::sin(a_.alpha_min), alpha_lim_.cos_min = std::cos(a_.alpha_min);
        if (std::isfinite(a_.alpha_max))
            alpha_lim_.sin_max = std::sin(a_.alpha_max), alpha_lim_.cos_max = std::cos(a_.alpha_max);
    }

    const AirframeParams& airframe() const noexcept { return a_; }
    const Prop& propulsion() const noexcept { return prop_; }
    const Environment& environment() const noexcept { return env_; }
    const MassProperties& mass_properties() const noexcept { return m_; }
    const InertiaTerms& inertia_terms() const noexcept { return gam_; }

    void set_wind(const Wind& w)
    {
        w.validate();
        env_.wind = w;
    }
    void set_atmosphere(const Atmosphere& atm) { env_.atmosphere = atm; }

    Control control_lower() const noexcept
    {
        return {-a_.surface_limit, -a_.surface_limit, -a_.surface_limit, a_.throttle_min};
    }
    Control control_upper() const noexcept
    {
        return {a_.surface_limit, a_.surface_limit, a_.surface_limit, a_.throttle_max};
    }

    /// The safety command at x (dynamics::SafetyCommand): full throttle, rudder centred, and
    /// aileron and elevator from a proportional-derivative law towards wings level and a
    /// climbing pitch attitude (safety_pitch_rad), signed by the coefficient set's Cl_da and
    /// Cm_de (AeroSim's aileron rolls left, B&M's right). A pitch attitude, not full nose-up
    /// elevator: 0.5 rad of elevator stalls the Aerosonde within a second. A proportional law
    /// without the trim elevator settles below the target attitude: on the AeroSim Aerosonde
    /// (20 m/s trim rolled to 0.5 rad, flown on it for 20 s) wings level within 2 deg, pitch
    /// 0.15 rad, 22 m/s, ~1.1 m/s of climb (measured; the pitch gain 1 gave 0.08 rad, 0.1 m/s).
    /// Evaluated at the measured state only (the NMPC ramps towards it under its slope bounds).
    Control safety_command(const State& x) const noexcept
    {
        constexpr double k_bank = 0.5, k_roll_rate = 0.1, k_pitch = 4.0, k_pitch_rate = 0.2;
        const auto sign = [](double c) { return c < 0.0 ? -1.0 : 1.0; };
        const double roll = -(k_bank * wrap_pi(x[idx::phi]) + k_roll_rate * x[idx::p]); // roll moment wanted
        const double pitch = k_pitch * (safety_pitch_rad - x[idx::theta]) - k_pitch_rate * x[idx::q];
        Control u;
        u[idx::elevator] = sign(a_.aero.pitch_de) * pitch;
        u[idx::aileron] = sign(a_.aero.roll_da) * roll;
        u[idx::rudder] = 0.0;
        u[idx::throttle] = a_.throttle_max;
        return u.cwiseMax(control_lower()).cwiseMin(control_upper());
    }
    /// The pitch attitude safety_command aims at (it settles ~0.05 rad below, see there).
    static constexpr double safety_pitch_rad = 0.2;

    /// x_dot = f(x, u) (eq. 20). Throws mms::Error on a non-finite state/control element or at the
    /// Euler-angle singularity (|cos theta| < 1e-6); clamps the controls to their bounds.
    State derivative(const State& x, const Control& u) const
    {
        if (!x.allFinite() || !u.allFinite() || !(std::abs(wrap_pi(x[idx::theta])) < max_pitch)) [[unlikely]]
            check_inputs(x, u, "FixedWing::derivative");
        return eval(x, u.cwiseMax(control_lower()).cwiseMin(control_upper()), nullptr);
    }

    /// No checks and no clamping (trim and linearisation probe outside the bounds on purpose).
    State derivative_unclamped(const State& x, const Control& u) const noexcept { return eval(x, u, nullptr); }

    /// Batch form (one column per sample) for population rollouts: derivative() of every column,
    /// equal to it to a few ulp (same clamping, same checks and errors, same engine/propeller and
    /// ISA tables), computed structure-of-arrays a lane width of columns at a time with vectorised
    /// sin/cos/atan2/sqrt/exp, in the active ISA's pass (lanes::active_isa: the widest the CPU
    /// supports, or MMS_ISA's; detail/fixed_wing_lanes.inl). xdot must be pre-sized; no allocation.
    void derivative_batch(const StateBatch& x, const ControlBatch& u, StateBatch& xdot) const
    {
        MMS_CHECK(x.cols() == u.cols() && x.cols() == xdot.cols(), "FixedWing::derivative_batch: ", x.cols(),
                  " states, ", u.cols(), " controls, ", xdot.cols(), " outputs");
        lanes::on_active_isa([&](auto isa) {
            const auto k = kernels(isa);
            if (!k.all_finite(x) || !k.all_finite(u)) [[unlikely]]
                for (Eigen::Index c = 0; c < x.cols(); ++c)
                    check_inputs(State(x.col(c)), Control(u.col(c)), "FixedWing::derivative_batch");
            k.derivative_batch(*this, x, u, xdot);
        });
    }

    /// One classic RK4 step of dt over the batch, in place, controls held (Rk4Batch::step calls
    /// it): Rk4::step on every column, with Rk4Batch's stage arithmetic, the same clamping,
    /// checks and errors as derivative_batch() on each stage, but the four stages computed on the
    /// lanes: each column is loaded and stored once per step instead of once per stage.
    void rk4_step_batch(StateBatch& x, const ControlBatch& u, double dt) const { step_batch(x, x, u, dt, nullptr); }

    /// Rows of air_data_batch(): the NED velocity, then the air data against the model's wind,
    /// the ground velocity's course and climb, then sin and cos of the bank and cos of the pitch
    /// (the lanes' sincos of the attitude the air data came from: the cost terms' bank and pitch
    /// trigonometry, which took 15 % of an NMPC solve with the receding weights as libm calls).
    struct air_row {
        static constexpr int vn = 0, ve = 1, vd = 2, airspeed = 3, alpha = 4, beta = 5, course = 6, climb = 7,
                             sin_phi = 8, cos_phi = 9, cos_theta = 10;
        static constexpr int count = 11;
    };
    using AirDataBatch = Eigen::Matrix<double, air_row::count, Eigen::Dynamic>;

    /// For every column of x: the ground velocity in NED and the airspeed, alpha = atan2(w_r, u_r)
    /// and beta = asin(v_r / V_a) relative to the model's wind (what control::flight_sample
    /// computes from one state, here through the lanes: equal to a few ulp), then the ground
    /// velocity's course atan2(v_e, v_n) and climb atan2(-v_d, |v_ne|) (the cost's course/climb
    /// term: two scalar atan2 and a hypot per candidate and step, 14 % of an NMPC solve here),
    /// sin(phi), cos(phi) and cos(theta) (to an ulp of libm's). `out` must be pre-sized
    /// (air_row::count x x.cols()); no allocation, no input checks (the rollout
    /// checked the states). Flattened, as derive_lanes().
    void air_data_batch(const StateBatch& x, AirDataBatch& out) const
    {
        MMS_CHECK(out.cols() == x.cols(), "FixedWing::air_data_batch: ", x.cols(), " states, ", out.cols(), " outputs");
        lanes::on_active_isa([&](auto isa) { kernels(isa).air_data_batch(*this, x, out); });
    }

    /// The same step from x into x_next (sized as x; x itself steps in place), also writing to
    /// `air_before` (air_row::count x x.cols(), pre-sized) air_data_batch() of x, the same bits, from the first
    /// stage's attitude and air data: a rollout that scores every step's state gets them without
    /// a second pass over the states (their loads, three sin/cos, two square roots and two atan2
    /// per column again), and keeps x for its costs without a copy.
    void rk4_step_batch(const StateBatch& x, StateBatch& x_next, const ControlBatch& u, double dt,
                        AirDataBatch& air_before) const
    {
        MMS_CHECK(air_before.cols() == x.cols() && x_next.cols() == x.cols(), "FixedWing::rk4_step_batch: ", x.cols(),
                  " states, ", x_next.cols(), " next states, ", air_before.cols(), " air data outputs");
        step_batch(x, x_next, u, dt, &air_before);
    }

    /// Air data, coefficients, forces and propulsion at (x, u) (controls clamped like derivative()).
    FlightOutputs outputs(const State& x, const Control& u) const
    {
        check_inputs(x, u, "FixedWing::outputs");
        FlightOutputs out;
        eval(x, u.cwiseMax(control_lower()).cwiseMin(control_upper()), &out);
        return out;
    }

    /// eq. 20 but the attitude kinematics, at the attitude given as its body -> NED rotation
    /// `ned_from_body` (orthonormal), for a plant whose attitude state is not the Euler triple (a
    /// quaternion: QuaternionFixedWing): derivative()'s forces, moments, propulsion, wind and
    /// atmosphere. `x` is laid out as State with the attitude elements (6 .. N - 5) replaced:
    /// u v w p q r first, x y z omega_p last; those 10 elements of `xd` are written, the attitude's
    /// left to the caller. No checks and no clamping (the caller does both); fills `out` if given.
    template <int N>
    void body_rates(const Eigen::Matrix<double, N, 1>& x, const Eigen::Matrix3d& ned_from_body, const Control& ctl,
                    Eigen::Matrix<double, N, 1>& xd, FlightOutputs* out = nullptr) const noexcept
    {
        static_assert(N >= 10, "FixedWing::body_rates: u v w p q r, the attitude, x y z omega_p");
        const Eigen::Matrix3d& m = ned_from_body;
        ScalarAttitude k;
        k.r00 = m(0, 0), k.r01 = m(0, 1), k.r02 = m(0, 2);
        k.r10 = m(1, 0), k.r11 = m(1, 1), k.r12 = m(1, 2);
        k.r20 = m(2, 0), k.r21 = m(2, 1), k.r22 = m(2, 2);
        const double g = a_.gravity; // the NED gravity (0, 0, g) in body axes: the rotation's last row
        k.gx = g * k.r20, k.gy = g * k.r21, k.gz = g * k.r22;
        scalar_wind(k);
        scalar_body(x, ctl, k, out, xd);
    }

private:
    MMS_LANES_FRIENDS // Kernels<FixedWing>: the batch forms on lanes (detail/fixed_wing_lanes.inl)

    /// This model's kernels in the ISA pass a tag names (lanes::on_active_isa hands one over).
        template <class Tag>
        static constexpr auto kernels(Tag) noexcept
    {
        return typename Tag::template kernels<FixedWing>{};
    }

    /// rk4_step_batch() from x into x_next, with its air data output or without (null).
    void step_batch(const StateBatch& x, StateBatch& x_next, const ControlBatch& u, double dt,
                    AirDataBatch* air_before) const
    {
        MMS_CHECK(x.cols() == u.cols(), "FixedWing::rk4_step_batch: ", x.cols(), " states, ", u.cols(), " controls");
        lanes::on_active_isa([&](auto isa) {
            const auto k = kernels(isa);
            if (!k.all_finite(x) || !k.all_finite(u)) [[unlikely]]
                for (Eigen::Index c = 0; c < x.cols(); ++c)
                    check_inputs(State(x.col(c)), Control(u.col(c)), "FixedWing::rk4_step_batch");
            k.rk4_step_batch(*this, x, x_next, u, dt, air_before);
        });
    }

    static constexpr const char* state_names[13] = {"u",     "v",   "w", "p", "q", "r",      "phi",
                                                    "theta", "psi", "x", "y", "z", "omega_p"};
    static constexpr const char* control_names[4] = {"elevator", "aileron", "rudder", "throttle"};

    [[gnu::cold, gnu::noinline]] static void check_inputs(const State& x, const Control& u, const char* where)
    {
        for (int i = 0; i < 13; ++i)
            if (!std::isfinite(x[i])) [[unlikely]]
                fail(where, ": state[", i, "] (", state_names[i], ") must be finite, got ", x[i]);
        for (int i = 0; i < 4; ++i)
            if (!std::isfinite(u[i])) [[unlikely]]
                fail(where, ": control[", i, "] (", control_names[i], ") must be finite, got ", u[i]);
        if (!(std::abs(wrap_pi(x[idx::theta])) < max_pitch) && !(std::abs(wrap_pi(x[idx::theta] - pi)) < max_pitch))
            [[unlikely]]
            fail(where, ": theta = ", x[idx::theta], " is at the Euler-angle singularity (|cos theta| < 1e-6)");
    }

    /// No steady wind (a NaN component is not still air).
    static bool still_air(const Vec3& wn) noexcept { return wn.x() == 0.0 && wn.y() == 0.0 && wn.z() == 0.0; }

    // Ternaries compile to minsd/maxsd; std::fmin/fmax are libm calls without -ffinite-math.
    static double clamp(double v, double lo, double hi) noexcept { return v < lo ? lo : (v > hi ? hi : v); }

    double drag_coeff(double cl, double cl_alpha_part, double de, double da, double dr, double c2v,
                      double q) const noexcept
    {
        const auto& c = a_.aero;
        const double base = (a_.drag_polar == DragPolar::total_lift ? cl : cl_alpha_part) - c.lift_min_drag;
        double cd = c.drag_min + k_ * base * base + c.drag_q * c2v * q;
        if (a_.signed_control_drag)
            cd += c.drag_de * de + c.drag_da * da + c.drag_dr * dr;
        else
            cd += std::abs(c.drag_de * de) + std::abs(c.drag_da * da) + std::abs(c.drag_dr * dr);
        return cd;
    }

    // eval() in phases, as the lanes have them (lanes_attitude, lanes_air_data, lanes_lift,
    // lanes_forces): the same equations on one state, so the two forms read side by side. Each
    // phase is forced inline: left to GCC, scalar_loads stayed a call and its structs crossed
    // memory, ScalarRollout/48 15.7 -> 17.1 us per candidate (15.9 inlined, side by side).

    /// The attitude's sines and cosines, the body -> NED rotation and the steady wind in body axes.
    /// body_rates() fills all but the sines and cosines, which only the Euler kinematics read.
    struct ScalarAttitude {
        double sf = 0.0, cf = 1.0, st = 0.0, ct = 1.0, sp = 0.0, cp = 1.0;
        double r00, r01, r02, r10, r11, r12, r20, r21, r22; ///< frames.hpp ned_from_body, written out
        double wsx = 0.0, wsy = 0.0, wsz = 0.0;
        double gx, gy, gz; ///< the gravity acceleration in body axes
    };
    /// Velocity relative to the air mass (body axes), airspeed, alpha, beta and their sines and
    /// cosines, and the saturated values the aero and propeller models see.
    struct ScalarAirData {
        double ur, vr, wr, vxz2, vxz, va;
        double ca = 1.0, sa = 0.0, alpha = 0.0, sb = 0.0, cb = 1.0, beta = 0.0;
        double va_s, a_s, b_s;
    };
    /// What the coefficients give: the aerodynamic force and the moments about the CG, body axes.
    struct ScalarLoads {
        double qs, alpha_dot = 0.0, cl, cd, cy; ///< qs: dynamic pressure times wing area
        double fx, fy, fz, mx, my, mz;
    };

    [[gnu::always_inline]] ScalarAttitude scalar_attitude(const State& x) const noexcept
    {
        ScalarAttitude k;
        k.sf = std::sin(x[idx::phi]), k.cf = std::cos(x[idx::phi]);
        k.st = std::sin(x[idx::theta]), k.ct = std::cos(x[idx::theta]);
        k.sp = std::sin(x[idx::psi]), k.cp = std::cos(x[idx::psi]);
        const double sf = k.sf, cf = k.cf, st = k.st, ct = k.ct, sp = k.sp, cp = k.cp;
        k.r00 = ct * cp, k.r01 = sf * st * cp - cf * sp, k.r02 = cf * st * cp + sf * sp;
        k.r10 = ct * sp, k.r11 = sf * st * sp + cf * cp, k.r12 = cf * st * sp - sf * cp;
        k.r20 = -st, k.r21 = sf * ct, k.r22 = cf * ct;
        const double g = a_.gravity;
        k.gx = -g * st, k.gy = g * ct * sf, k.gz = g * ct * cf;
        scalar_wind(k);
        return k;
    }

    /// The steady wind in body axes from k's rotation.
    [[gnu::always_inline]] void scalar_wind(ScalarAttitude& k) const noexcept
    {
        const Vec3& wn = env_.wind.steady_ned;
        if (!still_air(wn)) { // still air: as lanes_attitude() skips the rotation
            k.wsx = k.r00 * wn.x() + k.r10 * wn.y() + k.r20 * wn.z();
            k.wsy = k.r01 * wn.x() + k.r11 * wn.y() + k.r21 * wn.z();
            k.wsz = k.r02 * wn.x() + k.r12 * wn.y() + k.r22 * wn.z();
        }
    }

    template <class X>
    [[gnu::always_inline]] ScalarAirData scalar_air_data(const X& x, const ScalarAttitude& k) const noexcept
    {
        ScalarAirData d;
        const Vec3& gb = env_.wind.gust_body;
        d.ur = x[idx::u] - k.wsx - gb.x(), d.vr = x[idx::v] - k.wsy - gb.y(), d.wr = x[idx::w] - k.wsz - gb.z();
        d.vxz2 = d.ur * d.ur + d.wr * d.wr;
        d.vxz = std::sqrt(d.vxz2);
        d.va = std::sqrt(d.vxz2 + d.vr * d.vr);
        if (d.vxz > 1e-9) {
            const double inv = 1.0 / d.vxz;
            d.ca = d.ur * inv;
            d.sa = d.wr * inv;
            d.alpha = std::atan2(d.wr, d.ur);
        }
        if (d.va > 1e-9) {
            const double inv = 1.0 / d.va;
            d.sb = d.vr * inv;
            d.cb = d.vxz * inv;
            d.beta = std::asin(clamp(d.sb, -1.0, 1.0));
        }
        // AeroSim saturates the air data seen by the aero and propeller models.
        d.va_s = clamp(d.va, a_.va_min, a_.va_max);
        d.a_s = clamp(d.alpha, a_.alpha_min, a_.alpha_max);
        d.b_s = clamp(d.beta, a_.beta_min, a_.beta_max);
        return d;
    }

    /// The static lift coefficient at the saturated alpha: linear, or blended into flat-plate
    /// lift past the stall.
    [[gnu::always_inline]] double scalar_static_lift(double a_s) const noexcept
    {
        const double cl_lin = a_.aero.lift0 + a_.aero.lift_alpha * a_s;
        if (a_.lift_model != LiftModel::sigmoid_stall) return cl_lin;
        const double e1 = std::exp(-a_.stall_rate * (a_s - a_.stall_alpha));
        const double e2 = std::exp(a_.stall_rate * (a_s + a_.stall_alpha));
        const double sigma = (1.0 + e1 + e2) / ((1.0 + e1) * (1.0 + e2));
        const double sn = std::sin(a_s), cs = std::cos(a_s);
        return (1.0 - sigma) * cl_lin + sigma * 2.0 * (a_s >= 0.0 ? 1.0 : -1.0) * sn * sn * cs;
    }

    template <class X>
    [[gnu::always_inline]] ScalarLoads scalar_loads(const X& x, const Control& ctl, const ScalarAttitude& k,
                                                    const ScalarAirData& d, double rho,
                                                    const PropulsionForces& pf) const noexcept
    {
        const auto& c = a_.aero;
        const double u = x[idx::u], v = x[idx::v], w = x[idx::w], p = x[idx::p], q = x[idx::q], r = x[idx::r];
        const double de = ctl[idx::elevator], da = ctl[idx::aileron], dr = ctl[idx::rudder];
        ScalarLoads f;
        const double qs = f.qs = 0.5 * rho * d.va_s * d.va_s * a_.wing_area;
        const double inv_2va = 0.5 / d.va_s;
        const double c2v = a_.chord * inv_2va, b2v = a_.span * inv_2va;
        const double cl_nodot = scalar_static_lift(d.a_s) + c.lift_de * de + c2v * c.lift_q * q;
        f.cy = c.side_beta * d.b_s + c.side_da * da + c.side_dr * dr + b2v * (c.side_p * p + c.side_r * r);
        // alpha_dot terms (CL_alphadot, Cm_alphadot): alpha_dot = (u_r w_r' - w_r u_r') / Vxz^2
        // depends on the lift, which depends on alpha_dot. The lift L acts along [sin a, 0, -cos a]
        // and enters that numerator as -L Vxz / m; drag and side force (along and normal to the
        // relative velocity) cancel in it. With N = the numerator without the aerodynamic force
        // and L = qs (CL0 + K alpha_dot), K = c / (2 V) CL_alphadot, the loop is linear and solved
        // exactly: alpha_dot = (N - qs CL0 Vxz / m) / D and CL = CL0 + K alpha_dot =
        // (CL0 Vxz^2 + K N) / D, with D = Vxz^2 + qs K Vxz / m. In that form CL is two operations
        // after CL0 and the thrust (inside N) one more: no body force is formed twice (on the
        // lanes this took BatchRollout/48 from 2.09 to 1.95 us per candidate).
        f.cl = cl_nodot;
        if ((c.lift_alphadot != 0.0 || c.pitch_alphadot != 0.0) && d.vxz > 1e-9) {
            // d/dt of the steady wind in body axes is -omega x w_b (the gust is held per step).
            const double urk = r * v - q * w + k.gx + (q * k.wsz - r * k.wsy);
            const double wrk = q * u - p * v + k.gz + (p * k.wsy - q * k.wsx);
            const double vm = d.vxz * inv_m_;
            const double n0 = (d.ur * wrk - d.wr * urk) - (d.wr * inv_m_) * pf.thrust;
            const double k_cl = c2v * c.lift_alphadot;
            const double inv_d = 1.0 / (d.vxz2 + qs * k_cl * vm);
            f.alpha_dot = (n0 - (qs * vm) * cl_nodot) * inv_d;
            f.cl = (cl_nodot * d.vxz2 + k_cl * n0) * inv_d;
        }
        f.cd = drag_coeff(f.cl, c.lift0 + c.lift_alpha * d.a_s, de, da, dr, c2v, q);
        body_force(a_.force_axes == ForceAxes::wind, qs * f.cl, qs * f.cd, qs * f.cy, d.ca, d.sa, d.cb, d.sb, f.fx,
                   f.fy, f.fz);
        const double c_roll =
            c.roll_beta * d.b_s + c.roll_da * da + c.roll_dr * dr + b2v * (c.roll_p * p + c.roll_r * r);
        const double c_pitch =
            c.pitch0 + c.pitch_alpha * d.a_s + c.pitch_de * de + c2v * (c.pitch_q * q + c.pitch_alphadot * f.alpha_dot);
        const double c_yaw = c.yaw_beta * d.b_s + c.yaw_da * da + c.yaw_dr * dr + b2v * (c.yaw_p * p + c.yaw_r * r);
        const double t = pf.thrust;
        // Moments about the CG: aero moment (body axes) + lever arms of the aero force and thrust.
        f.mx = qs * a_.span * c_roll + (r_ac_.y() * f.fz - r_ac_.z() * f.fy) + pf.roll_torque;
        f.my = qs * a_.chord * c_pitch + (r_ac_.z() * f.fx - r_ac_.x() * f.fz) + r_hub_.z() * t;
        f.mz = qs * a_.span * c_yaw + (r_ac_.x() * f.fy - r_ac_.y() * f.fx) - r_hub_.y() * t;
        return f;
    }

    /// The rates of a state laid out as body_rates() says (N = 13: State) but the attitude's:
    /// rigid-body translation and rotation (the inertia terms gam_), NED position, propeller speed.
    template <int N>
    [[gnu::always_inline]] void scalar_rates(const Eigen::Matrix<double, N, 1>& x, const ScalarAttitude& k,
                                             const ScalarLoads& f, const PropulsionForces& pf,
                                             Eigen::Matrix<double, N, 1>& xd) const noexcept
    {
        const double u = x[idx::u], v = x[idx::v], w = x[idx::w], p = x[idx::p], q = x[idx::q], r = x[idx::r];
        xd[idx::u] = r * v - q * w + (f.fx + pf.thrust) * inv_m_ + k.gx;
        xd[idx::v] = p * w - r * u + f.fy * inv_m_ + k.gy;
        xd[idx::w] = q * u - p * v + f.fz * inv_m_ + k.gz;
        xd[idx::p] = (gam_.g1 * p - gam_.g2 * r) * q + gam_.g3 * f.mx + gam_.g4 * f.mz;
        xd[idx::q] = gam_.g5 * p * r - gam_.g6 * (p * p - r * r) + gam_.inv_jy * f.my;
        xd[idx::r] = (gam_.g7 * p - gam_.g1 * r) * q + gam_.g4 * f.mx + gam_.g8 * f.mz;
        xd[N - 4] = k.r00 * u + k.r01 * v + k.r02 * w; // x y z
        xd[N - 3] = k.r10 * u + k.r11 * v + k.r12 * w;
        xd[N - 2] = k.r20 * u + k.r21 * v + k.r22 * w;
        xd[N - 1] = pf.omega_dot; // omega_p
    }

    /// Everything but the attitude kinematics at the attitude k: air data, atmosphere, propulsion,
    /// loads, rates (derivative() and body_rates() share it).
    template <int N>
    [[gnu::always_inline]] void scalar_body(const Eigen::Matrix<double, N, 1>& x, const Control& ctl,
                                            const ScalarAttitude& k, FlightOutputs* out,
                                            Eigen::Matrix<double, N, 1>& xd) const noexcept
    {
        const ScalarAirData d = scalar_air_data(x, k);
        const AirState air = env_.atmosphere.at(-x[N - 2]);
        const PropulsionForces pf = prop_.evaluate(d.va_s, x[N - 1], ctl[idx::throttle], air);
        const ScalarLoads f = scalar_loads(x, ctl, k, d, air.density, pf);
        if (out) {
            out->airspeed = d.va;
            out->alpha = d.alpha;
            out->beta = d.beta;
            out->alpha_dot = f.alpha_dot;
            out->dynamic_pressure = f.qs / a_.wing_area;
            out->lift_coeff = f.cl;
            out->drag_coeff = f.cd;
            out->side_coeff = f.cy;
            out->aero_force = {f.fx, f.fy, f.fz};
            out->moment_cg = {f.mx, f.my, f.mz};
            out->propulsion = pf;
            out->air = air;
        }
        scalar_rates(x, k, f, pf, xd);
    }

    /// The 13 state rates: scalar_body()'s and the Euler angle kinematics.
    State eval(const State& x, const Control& ctl, FlightOutputs* out) const noexcept
    {
        const ScalarAttitude k = scalar_attitude(x);
        State xd;
        scalar_body(x, ctl, k, out, xd);
        const double p = x[idx::p], q = x[idx::q], r = x[idx::r];
        const double qsr = q * k.sf + r * k.cf, inv_ct = 1.0 / k.ct;
        xd[idx::phi] = p + k.st * inv_ct * qsr;
        xd[idx::theta] = q * k.cf - r * k.sf;
        xd[idx::psi] = qsr * inv_ct;
        return xd;
    }

    /// Body-axis force from lift, drag and side force (AeroSim: wind axes; Beard & McLain: the
    /// stability-axis lift/drag with the side force along body y).
    static void body_force(bool wind_axes, double lift, double drag, double side, double ca, double sa, double cb,
                           double sb, double& fx, double& fy, double& fz) noexcept
    {
        if (wind_axes) {
            fx = -drag * ca * cb - side * ca * sb + lift * sa;
            fy = -drag * sb + side * cb;
            fz = -drag * sa * cb - side * sa * sb - lift * ca;
        } else {
            fx = -drag * ca + lift * sa;
            fy = side;
            fz = -drag * sa - lift * ca;
        }
    }

    AirframeParams a_;
    Prop prop_;
    Environment env_;
    MassProperties m_;
    InertiaTerms gam_{};
    Vec3 r_ac_ = Vec3::Zero(), r_hub_ = Vec3::Zero();
    double k_ = 0, inv_m_ = 0;
    /// sin/cos of the alpha limits (the lanes' saturated alpha; 0 and 1 for an infinite limit,
    /// which no finite alpha reaches).
    struct {
        double sin_min = 0.0, cos_min = 1.0, sin_max = 0.0, cos_max = 1.0;
    } alpha_lim_;
};

} // namespace mms::dynamics
