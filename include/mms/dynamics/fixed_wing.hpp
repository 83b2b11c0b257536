// mms/dynamics/fixed_wing.hpp — the rigid-body 6-DOF fixed-wing model in body axes with NED
// position and the propeller speed as a state: the paper's eq. 18 state and eq. 20 dynamics,
// with AeroSim's force/moment build-up (aerosonde.md §2) or Beard & McLain's (§3.3).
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
inline constexpr int u = 0, v = 1, w = 2, p = 3, q = 4, r = 5, phi = 6, theta = 7, psi = 8, x = 9, y = 10,
                     z = 11, omega = 12;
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
        if (std::isfinite(a_.alpha_min)) alpha_lim_.sin_min = std::sin(a_.alpha_min), alpha_lim_.cos_min = std::cos(a_.alpha_min);
        if (std::isfinite(a_.alpha_max)) alpha_lim_.sin_max = std::sin(a_.alpha_max), alpha_lim_.cos_max = std::cos(a_.alpha_max);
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
    /// ISA tables), computed structure-of-arrays lanes::width columns at a time with vectorised
    /// sin/cos/atan2/sqrt/exp (fixed_wing_batch.hpp). xdot must be pre-sized; no allocation.
    void derivative_batch(const StateBatch& x, const ControlBatch& u, StateBatch& xdot) const
    {
        MMS_CHECK(x.cols() == u.cols() && x.cols() == xdot.cols(), "FixedWing::derivative_batch: ", x.cols(),
                  " states, ", u.cols(), " controls, ", xdot.cols(), " outputs");
        if (!all_finite(x) || !all_finite(u)) [[unlikely]]
            for (Eigen::Index k = 0; k < x.cols(); ++k)
                check_inputs(State(x.col(k)), Control(u.col(k)), "FixedWing::derivative_batch");
        const LanesFn fn = lanes_fn();
        for (Eigen::Index j0 = 0; j0 < x.cols(); j0 += lanes::width)
            (this->*fn)(x, u, j0, std::min<Eigen::Index>(lanes::width, x.cols() - j0), xdot);
    }

    /// One classic RK4 step of dt over the batch, in place, controls held (Rk4Batch::step calls
    /// it): Rk4::step on every column, with Rk4Batch's stage arithmetic, the same clamping,
    /// checks and errors as derivative_batch() on each stage, but the four stages computed on the
    /// lanes: each column is loaded and stored once per step instead of once per stage.
    void rk4_step_batch(StateBatch& x, const ControlBatch& u, double dt) const
    {
        MMS_CHECK(x.cols() == u.cols(), "FixedWing::rk4_step_batch: ", x.cols(), " states, ", u.cols(), " controls");
        if (!all_finite(x) || !all_finite(u)) [[unlikely]]
            for (Eigen::Index k = 0; k < x.cols(); ++k)
                check_inputs(State(x.col(k)), Control(u.col(k)), "FixedWing::rk4_step_batch");
        const Rk4LanesFn fn = rk4_lanes_fn();
        constexpr Eigen::Index group = rk4_group * lanes::width;
        for (Eigen::Index j0 = 0; j0 < x.cols(); j0 += group)
            (this->*fn)(x, u, j0, std::min<Eigen::Index>(group, x.cols() - j0), dt, false);
    }

    /// Rows of air_data_batch(): the NED velocity, then the air data against the model's wind.
    using AirDataBatch = Eigen::Matrix<double, 8, Eigen::Dynamic>;
    struct air_row {
        static constexpr int vn = 0, ve = 1, vd = 2, airspeed = 3, alpha = 4, beta = 5, course = 6, climb = 7;
    };

    /// For every column of x: the ground velocity in NED and the airspeed, alpha = atan2(w_r, u_r)
    /// and beta = asin(v_r / V_a) relative to the model's wind (what control::flight_sample
    /// computes from one state, here through the lanes: equal to a few ulp), then the ground
    /// velocity's course atan2(v_e, v_n) and climb atan2(-v_d, |v_ne|) (the cost's course/climb
    /// term: two scalar atan2 and a hypot per candidate and step, 14 % of an NMPC solve here).
    /// `out` must be pre-sized (8 x x.cols()); no allocation, no input checks (the rollout
    /// checked the states). Flattened, as derive_lanes().
    [[gnu::flatten]] void air_data_batch(const StateBatch& x, AirDataBatch& out) const
    {
        MMS_CHECK(out.cols() == x.cols(), "FixedWing::air_data_batch: ", x.cols(), " states, ", out.cols(), " outputs");
        for (Eigen::Index j0 = 0; j0 < x.cols(); j0 += lanes::width) {
            const Eigen::Index count = std::min<Eigen::Index>(lanes::width, x.cols() - j0);
            LaneBlock L;
            lanes::load_columns(x.col(j0).data(), x.outerStride(), count, L.X);
            lanes_attitude(L);
            lanes::V va, alpha, beta, vxz;
            lanes::sqrt(L.vxz2, vxz);
            lanes::sqrt(lanes::V(L.vxz2 + L.vr * L.vr), va);
            lanes::atan2(L.wr, L.ur, alpha);
            lanes::atan2(L.vr, vxz, beta);
            const lanes::V zero{};
            beta = va > zero ? beta : zero;
            const lanes::V &u = L.X[idx::u], &v = L.X[idx::v], &w = L.X[idx::w];
            const lanes::V vn = L.R[0] * u + L.R[1] * v + L.R[2] * w;
            const lanes::V ve = L.R[3] * u + L.R[4] * v + L.R[5] * w;
            const lanes::V vd = L.R[6] * u + L.R[7] * v + L.R[8] * w;
            lanes::V vne, course, climb;
            lanes::sqrt(lanes::V(vn * vn + ve * ve), vne);
            lanes::atan2(ve, vn, course);
            lanes::atan2(lanes::V(zero - vd), vne, climb);
            lanes::V rows[8];
            rows[air_row::vn] = vn, rows[air_row::ve] = ve, rows[air_row::vd] = vd, rows[air_row::airspeed] = va;
            rows[air_row::alpha] = alpha, rows[air_row::beta] = beta, rows[air_row::course] = course;
            rows[air_row::climb] = climb;
            lanes::store_columns(rows, out.col(j0).data(), out.outerStride(), count);
        }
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
    static constexpr const char* state_names[13] = {"u", "v", "w", "p", "q", "r", "phi", "theta", "psi",
                                                    "x", "y", "z", "omega_p"};
    static constexpr const char* control_names[4] = {"elevator", "aileron", "rudder", "throttle"};


    /// Every entry finite: x * 0 is NaN exactly where x is not finite, and the sum of the
    /// products is NaN if any is. Eigen's allFinite() tests entry by entry with an early exit, a
    /// scalar loop that took 7 % of a batch rollout; this sum runs on its packets.
    template <class Mat>
    static bool all_finite(const Mat& m) noexcept
    {
        return !std::isnan((m.array() * 0.0).sum());
    }

    [[gnu::cold, gnu::noinline]] static void check_inputs(const State& x, const Control& u, const char* where)
    {
        for (int i = 0; i < 13; ++i)
            if (!std::isfinite(x[i])) [[unlikely]]
                fail(where, ": state[", i, "] (", state_names[i], ") must be finite, got ", x[i]);
        for (int i = 0; i < 4; ++i)
            if (!std::isfinite(u[i])) [[unlikely]]
                fail(where, ": control[", i, "] (", control_names[i], ") must be finite, got ", u[i]);
        if (!(std::abs(wrap_pi(x[idx::theta])) < max_pitch) &&
            !(std::abs(wrap_pi(x[idx::theta] - pi)) < max_pitch)) [[unlikely]]
            fail(where, ": theta = ", x[idx::theta], " is at the Euler-angle singularity (|cos theta| < 1e-6)");
    }

    /// No steady wind (a NaN component is not still air).
    static bool still_air(const Vec3& wn) noexcept { return wn.x() == 0.0 && wn.y() == 0.0 && wn.z() == 0.0; }

    // Ternaries compile to minsd/maxsd; std::fmin/fmax are libm calls without -ffinite-math.
    static double clamp(double v, double lo, double hi) noexcept { return v < lo ? lo : (v > hi ? hi : v); }

    double drag_coeff(double cl, double cl_alpha_part, double de, double da, double dr, double c2v, double q) const noexcept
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
        const double c_pitch = c.pitch0 + c.pitch_alpha * d.a_s + c.pitch_de * de +
                               c2v * (c.pitch_q * q + c.pitch_alphadot * f.alpha_dot);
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

    /// The lanes of one block of columns: inputs, air data and propulsion, in the order eval()
    /// computes them. Lanes past the block's count repeat its last column (computed, not stored).
    struct LaneBlock {
        using V = lanes::V;
        V X[13], U[4];
        V sf, cf, st, ct, sp, cp, R[9], wsx, wsy, wsz;
        V ur, vr, wr, vxz2, vxz, va, ca, sa, cb, sb;
        V va_s, a_s, b_s, sn, cs, cl_static;
        V rho, pressure, temperature, thrust, roll_torque, omega_dot;
    };

    /// Which eval_lanes instantiation the airframe needs: the force axes and the alpha_dot loop
    /// change the shape of the force code, so they are template arguments decided once per batch.
    using LanesFn = void (FixedWing::*)(const StateBatch&, const ControlBatch&, Eigen::Index, Eigen::Index,
                                        StateBatch&) const;
    LanesFn lanes_fn() const noexcept
    {
        const bool wind = a_.force_axes == ForceAxes::wind;
        const bool ad = a_.aero.lift_alphadot != 0.0 || a_.aero.pitch_alphadot != 0.0;
        if (wind) return ad ? &FixedWing::eval_lanes<true, true> : &FixedWing::eval_lanes<true, false>;
        return ad ? &FixedWing::eval_lanes<false, true> : &FixedWing::eval_lanes<false, false>;
    }

    /// Columns j0 .. j0 + count - 1 through eval()'s equations, one lane per column (lanes past
    /// `count` repeat the last column and are not stored). Same arithmetic as eval() except the
    /// transcendentals (lanes::) and sin/cos of the unsaturated alpha taken as w_r/V_xz, u_r/V_xz.
    template <bool WindAxes, bool AlphaDot>
    void eval_lanes(const StateBatch& xb, const ControlBatch& ub, Eigen::Index j0, Eigen::Index count,
                    StateBatch& xdot) const
    {
        LaneBlock L;
        load_lanes(xb, ub, j0, count, L);
        lanes::V xd[13];
        derive_lanes<WindAxes, AlphaDot>(L, count, "FixedWing::derivative_batch", xd);
        lanes::store_columns(xd, xdot.col(j0).data(), xdot.outerStride(), count);
    }

    /// eval()'s equations on the lanes already loaded in L.X, L.U (controls clamped): the state
    /// rates into xd. Throws as derivative() does at the Euler-angle singularity. Flattened: with
    /// the air data, sincos and atmosphere as calls, every intermediate crossed memory and the
    /// core could not overlap one part's divisions with the next part's work (7 % of a rollout).
    /// But not inlined into rk4_lanes: one copy called per stage ran BatchRollout/48 5 % faster
    /// than four inlined copies (75 KB of code), measured side by side.
    template <bool WindAxes, bool AlphaDot>
    [[gnu::flatten, gnu::noinline]] void derive_lanes(LaneBlock& L, Eigen::Index count, const char* where, lanes::V (&xd)[13]) const
    {
        lanes_attitude(L);
        const lanes::V act = lanes::abs(L.ct);
        if (lanes::any(!(act > 2e-6))) [[unlikely]] // |cos theta| > 2e-6 is clear of the scalar check's 1e-6
            for (Eigen::Index k = 0; k < count; ++k)
                if (!(std::abs(L.ct[k]) > 2e-6)) check_lane(L, k, where);
        lanes_air_data(L);
        env_.atmosphere.at_lanes(lanes::V(-L.X[idx::z]), L.rho, L.pressure, L.temperature);
        lanes_propulsion(L);
        lanes_lift(L);
        lanes_forces<WindAxes, AlphaDot>(L, xd);
    }

    /// check_inputs() on lane k of L (the state being evaluated, the clamped controls).
    [[gnu::cold, gnu::noinline]] static void check_lane(const LaneBlock& L, Eigen::Index k, const char* where)
    {
        State x;
        Control u;
        for (int i = 0; i < 13; ++i) x[i] = L.X[i][k];
        for (int i = 0; i < 4; ++i) u[i] = L.U[i][k];
        check_inputs(x, u, where);
    }

    /// Lane blocks one rk4_lanes call steps together, stage by stage: the derivatives of two blocks
    /// are independent, so the core overlaps one's dependency chain with the other's.
    static constexpr int rk4_group = 2;

    /// Rk4::step (held controls) on columns j0 .. j0 + count - 1 of x (count <= rk4_group lane
    /// blocks), in place, the four stages on the lanes: k1 = f(x), k2 = f(x + dt/2 k1),
    /// k3 = f(x + dt/2 k2), k4 = f(x + dt k3), x += dt/6 (k1 + 2 (k2 + k3) + k4), the expressions
    /// of Rk4Batch::step. `checked` tests every stage state as derivative_batch() tests its input
    /// (the re-run after a non-finite step). Flattened too (loads, stage sums, stores), but the
    /// derivative stays a call (derive_lanes).
    template <bool WindAxes, bool AlphaDot>
    [[gnu::flatten]] void rk4_lanes(StateBatch& xb, const ControlBatch& ub, Eigen::Index j0, Eigen::Index count,
                                    double dt, bool checked) const
    {
        using V = lanes::V;
        constexpr const char* where = "FixedWing::rk4_step_batch";
        constexpr int G = rk4_group;
        const int nb = static_cast<int>((count + lanes::width - 1) / lanes::width);
        Eigen::Index n[G];
        LaneBlock L[G];
        V x0[G][13], k1[G][13], k2[G][13], k[G][13];
        for (int b = 0; b < nb; ++b) {
            n[b] = std::min<Eigen::Index>(lanes::width, count - b * lanes::width);
            load_lanes(xb, ub, j0 + b * lanes::width, n[b], L[b]);
            for (int i = 0; i < 13; ++i) x0[b][i] = L[b].X[i];
        }
        const double h = 0.5 * dt;
        for (int b = 0; b < nb; ++b) derive_lanes<WindAxes, AlphaDot>(L[b], n[b], where, k1[b]);
        for (int b = 0; b < nb; ++b) {
            for (int i = 0; i < 13; ++i) L[b].X[i] = x0[b][i] + h * k1[b][i];
            if (checked) check_finite_lanes(L[b], n[b], where);
        }
        for (int b = 0; b < nb; ++b) derive_lanes<WindAxes, AlphaDot>(L[b], n[b], where, k2[b]);
        for (int b = 0; b < nb; ++b) {
            for (int i = 0; i < 13; ++i) L[b].X[i] = x0[b][i] + h * k2[b][i];
            if (checked) check_finite_lanes(L[b], n[b], where);
        }
        for (int b = 0; b < nb; ++b) derive_lanes<WindAxes, AlphaDot>(L[b], n[b], where, k[b]);
        for (int b = 0; b < nb; ++b) {
            for (int i = 0; i < 13; ++i) {
                k1[b][i] = k1[b][i] + 2.0 * (k2[b][i] + k[b][i]);
                L[b].X[i] = x0[b][i] + dt * k[b][i];
            }
            if (checked) check_finite_lanes(L[b], n[b], where);
        }
        for (int b = 0; b < nb; ++b) derive_lanes<WindAxes, AlphaDot>(L[b], n[b], where, k[b]);
        const double h6 = dt / 6.0;
        V bad{};
        for (int b = 0; b < nb; ++b)
            for (int i = 0; i < 13; ++i) {
                x0[b][i] = x0[b][i] + h6 * (k1[b][i] + k[b][i]);
                bad += x0[b][i] * 0.0; // NaN where a result is not finite
            }
        // A stage state that was not finite leaves the result not finite: only then re-run the
        // step with derivative_batch()'s per-stage checks, so the same stage throws the same error
        // (a result that merely overflows is stored: the next step's input check throws).
        if (!checked && lanes::any(bad != 0.0)) [[unlikely]] {
            rk4_lanes<WindAxes, AlphaDot>(xb, ub, j0, count, dt, true);
            return;
        }
        for (int b = 0; b < nb; ++b) {
            const Eigen::Index jb = j0 + b * lanes::width;
            lanes::store_columns(x0[b], xb.col(jb).data(), xb.outerStride(), n[b]);
        }
    }

    [[gnu::cold, gnu::noinline]] static void check_finite_lanes(const LaneBlock& L, Eigen::Index count,
                                                                const char* where)
    {
        for (Eigen::Index k = 0; k < count; ++k)
            for (int i = 0; i < 13; ++i)
                if (!std::isfinite(L.X[i][k])) check_lane(L, k, where);
    }

    using Rk4LanesFn = void (FixedWing::*)(StateBatch&, const ControlBatch&, Eigen::Index, Eigen::Index, double,
                                           bool) const;
    Rk4LanesFn rk4_lanes_fn() const noexcept
    {
        const bool wind = a_.force_axes == ForceAxes::wind;
        const bool ad = a_.aero.lift_alphadot != 0.0 || a_.aero.pitch_alphadot != 0.0;
        if (wind) return ad ? &FixedWing::rk4_lanes<true, true> : &FixedWing::rk4_lanes<true, false>;
        return ad ? &FixedWing::rk4_lanes<false, true> : &FixedWing::rk4_lanes<false, false>;
    }

    /// Columns j0 .. j0 + count - 1 of the state and control batches into L's lanes (a short group
    /// repeats its last column: lanes::load_columns), the controls clamped as derivative() clamps.
    void load_lanes(const StateBatch& xb, const ControlBatch& ub, Eigen::Index j0, Eigen::Index count,
                    LaneBlock& L) const noexcept
    {
        lanes::load_columns(xb.col(j0).data(), xb.outerStride(), count, L.X);
        lanes::load_columns(ub.col(j0).data(), ub.outerStride(), count, L.U);
        const Control lo = control_lower(), hi = control_upper();
        for (int i = 0; i < 4; ++i) lanes::clamp(L.U[i], lo[i], hi[i], L.U[i]);
    }

    void lanes_attitude(LaneBlock& L) const noexcept
    {
        using V = lanes::V;
        lanes::sincos(L.X[idx::phi], L.sf, L.cf);
        lanes::sincos(L.X[idx::theta], L.st, L.ct);
        lanes::sincos(L.X[idx::psi], L.sp, L.cp);
        const Vec3& wn = env_.wind.steady_ned;
        const Vec3& gb = env_.wind.gust_body;
        const V &sf = L.sf, &cf = L.cf, &st = L.st, &ct = L.ct, &sp = L.sp, &cp = L.cp;
        L.R[0] = ct * cp, L.R[1] = sf * st * cp - cf * sp, L.R[2] = cf * st * cp + sf * sp;
        L.R[3] = ct * sp, L.R[4] = sf * st * sp + cf * cp, L.R[5] = cf * st * sp - sf * cp;
        L.R[6] = -st, L.R[7] = sf * ct, L.R[8] = cf * ct;
        // Still air (no steady wind: the paper's scenarios and most NMPC predictions): its body
        // components are zero, and the 9 multiply-adds that would rotate it sit between the
        // attitude's sin/cos and the air data on every derivative's critical path (skipping them
        // took BatchRollout/48 from 2.23 to 2.05 us per candidate). eval() does the same.
        if (still_air(wn)) {
            L.wsx = V{}, L.wsy = V{}, L.wsz = V{};
        } else {
            L.wsx = L.R[0] * wn.x() + L.R[3] * wn.y() + L.R[6] * wn.z();
            L.wsy = L.R[1] * wn.x() + L.R[4] * wn.y() + L.R[7] * wn.z();
            L.wsz = L.R[2] * wn.x() + L.R[5] * wn.y() + L.R[8] * wn.z();
        }
        L.ur = L.X[idx::u] - L.wsx - gb.x();
        L.vr = L.X[idx::v] - L.wsy - gb.y();
        L.wr = L.X[idx::w] - L.wsz - gb.z();
        L.vxz2 = L.ur * L.ur + L.wr * L.wr;
    }

    /// Airspeed, alpha, beta and their sines/cosines, saturated as eval() saturates them.
    void lanes_air_data(LaneBlock& L) const noexcept
    {
        using V = lanes::V;
        const V zero{}, one = zero + 1.0;
        V alpha, beta;
        lanes::sqrt(L.vxz2, L.vxz);
        lanes::sqrt(V(L.vxz2 + L.vr * L.vr), L.va);
        lanes::atan2(L.wr, L.ur, alpha);
        lanes::atan2(L.vr, L.vxz, beta); // = asin(v_r / V_a), better conditioned
        const lanes::Mask has_xz = L.vxz > 1e-9, has_v = L.va > 1e-9;
        const V inv = 1.0 / (has_xz ? L.vxz : one), inv_v = 1.0 / (has_v ? L.va : one);
        L.ca = has_xz ? L.ur * inv : one;
        L.sa = has_xz ? L.wr * inv : zero;
        alpha = has_xz ? alpha : zero;
        L.sb = has_v ? L.vr * inv_v : zero;
        L.cb = has_v ? L.vxz * inv_v : one;
        beta = has_v ? beta : zero;
        lanes::clamp(L.va, a_.va_min, a_.va_max, L.va_s);
        lanes::clamp(alpha, a_.alpha_min, a_.alpha_max, L.a_s);
        lanes::clamp(beta, a_.beta_min, a_.beta_max, L.b_s);
        const lanes::Mask below = alpha < a_.alpha_min, above = alpha > a_.alpha_max;
        L.sn = below ? zero + alpha_lim_.sin_min : (above ? zero + alpha_lim_.sin_max : L.sa);
        L.cs = below ? zero + alpha_lim_.cos_min : (above ? zero + alpha_lim_.cos_max : L.ca);
    }

    /// The propulsion policy's lanes form when it has one (PistonPropeller, QuasiSteadyMotor),
    /// else its scalar evaluate() per lane (a user's policy).
    void lanes_propulsion(LaneBlock& L) const noexcept
    {
        if constexpr (requires {
                          prop_.evaluate_lanes(L.va_s, L.X[idx::omega], L.U[idx::throttle], L.rho, L.pressure,
                                               L.temperature, L.thrust, L.roll_torque, L.omega_dot);
                      }) {
            prop_.evaluate_lanes(L.va_s, L.X[idx::omega], L.U[idx::throttle], L.rho, L.pressure, L.temperature,
                                 L.thrust, L.roll_torque, L.omega_dot);
        } else {
            for (int k = 0; k < lanes::width; ++k) {
                const AirState air{L.rho[k], L.pressure[k], L.temperature[k]};
                const PropulsionForces pf = prop_.evaluate(L.va_s[k], L.X[idx::omega][k], L.U[idx::throttle][k], air);
                L.thrust[k] = pf.thrust;
                L.roll_torque[k] = pf.roll_torque;
                L.omega_dot[k] = pf.omega_dot;
            }
        }
    }

    /// The static lift coefficient: linear, or blended into flat-plate lift past the stall.
    void lanes_lift(LaneBlock& L) const noexcept
    {
        using V = lanes::V;
        const auto& c = a_.aero;
        L.cl_static = c.lift0 + c.lift_alpha * L.a_s;
        if (a_.lift_model != LiftModel::sigmoid_stall) return;
        V e1, e2;
        lanes::exp(V(-a_.stall_rate * (L.a_s - a_.stall_alpha)), e1);
        lanes::exp(V(a_.stall_rate * (L.a_s + a_.stall_alpha)), e2);
        const V sigma = (1.0 + e1 + e2) / ((1.0 + e1) * (1.0 + e2));
        const V zero{};
        const V sign = L.a_s >= zero ? zero + 1.0 : zero - 1.0;
        L.cl_static = (1.0 - sigma) * L.cl_static + sigma * 2.0 * sign * L.sn * L.sn * L.cs;
    }

    /// Coefficients, forces, moments and the 13 state rates (eval()'s second half) on whole lanes:
    /// the airframe options are template arguments or uniform selects.
    template <bool WindAxes, bool AlphaDot>
    void lanes_forces(const LaneBlock& L, lanes::V (&xd)[13]) const noexcept
    {
        using V = lanes::V;
        const auto& c = a_.aero;
        const double g = a_.gravity;
        const V &u = L.X[idx::u], &v = L.X[idx::v], &w = L.X[idx::w];
        const V &p = L.X[idx::p], &q = L.X[idx::q], &r = L.X[idx::r];
        const V &de = L.U[idx::elevator], &da = L.U[idx::aileron], &dr = L.U[idx::rudder];
        const V qs = 0.5 * L.rho * L.va_s * L.va_s * a_.wing_area;
        const V inv_2va = 0.5 / L.va_s;
        const V c2v = a_.chord * inv_2va, b2v = a_.span * inv_2va;
        const V cl_nodot = L.cl_static + c.lift_de * de + c2v * c.lift_q * q;
        const V cy = c.side_beta * L.b_s + c.side_da * da + c.side_dr * dr + b2v * (c.side_p * p + c.side_r * r);
        const V &st = L.st, &ct = L.ct, &sf = L.sf, &cf = L.cf;
        const V gx = -g * st, gy = g * ct * sf, gz = g * ct * cf;
        const V &t = L.thrust;
        V alpha_dot{}, cl = cl_nodot, fx, fy, fz;
        if constexpr (AlphaDot) { // eval()'s closed form of the alpha_dot loop
            const V urk = r * v - q * w + gx + (q * L.wsz - r * L.wsy);
            const V wrk = q * u - p * v + gz + (p * L.wsy - q * L.wsx);
            const V vm = L.vxz * inv_m_;
            const V n0 = (L.ur * wrk - L.wr * urk) - (L.wr * inv_m_) * t;
            const V k_cl = c2v * c.lift_alphadot;
            const V inv_d = 1.0 / (L.vxz2 + qs * k_cl * vm);
            const lanes::Mask has_xz = L.vxz > 1e-9;
            alpha_dot = has_xz ? V((n0 - (qs * vm) * cl_nodot) * inv_d) : V{};
            cl = has_xz ? V((cl_nodot * L.vxz2 + k_cl * n0) * inv_d) : cl_nodot;
        }
        const V cl_lin = c.lift0 + c.lift_alpha * L.a_s;
        const V base = (a_.drag_polar == DragPolar::total_lift ? cl : cl_lin) - c.lift_min_drag;
        const V ed = c.drag_de * de, ea = c.drag_da * da, er = c.drag_dr * dr;
        const V cd_ctl = a_.signed_control_drag ? V(ed + ea + er)
                                                : V(lanes::abs(ed) + lanes::abs(ea) + lanes::abs(er));
        const V cd = c.drag_min + k_ * base * base + c.drag_q * c2v * q + cd_ctl;
        body_force_lanes<WindAxes>(V(qs * cl), V(qs * cd), V(qs * cy), L, fx, fy, fz);
        const V c_roll = c.roll_beta * L.b_s + c.roll_da * da + c.roll_dr * dr + b2v * (c.roll_p * p + c.roll_r * r);
        const V c_pitch = c.pitch0 + c.pitch_alpha * L.a_s + c.pitch_de * de +
                          c2v * (c.pitch_q * q + c.pitch_alphadot * alpha_dot);
        const V c_yaw = c.yaw_beta * L.b_s + c.yaw_da * da + c.yaw_dr * dr + b2v * (c.yaw_p * p + c.yaw_r * r);
        const V mx = qs * a_.span * c_roll + (r_ac_.y() * fz - r_ac_.z() * fy) + L.roll_torque;
        const V my = qs * a_.chord * c_pitch + (r_ac_.z() * fx - r_ac_.x() * fz) + r_hub_.z() * t;
        const V mz = qs * a_.span * c_yaw + (r_ac_.x() * fy - r_ac_.y() * fx) - r_hub_.y() * t;
        xd[idx::u] = r * v - q * w + (fx + t) * inv_m_ + gx;
        xd[idx::v] = p * w - r * u + fy * inv_m_ + gy;
        xd[idx::w] = q * u - p * v + fz * inv_m_ + gz;
        xd[idx::p] = (gam_.g1 * p - gam_.g2 * r) * q + gam_.g3 * mx + gam_.g4 * mz;
        xd[idx::q] = gam_.g5 * p * r - gam_.g6 * (p * p - r * r) + gam_.inv_jy * my;
        xd[idx::r] = (gam_.g7 * p - gam_.g1 * r) * q + gam_.g4 * mx + gam_.g8 * mz;
        const V qsr = q * sf + r * cf, inv_ct = 1.0 / ct;
        xd[idx::phi] = p + st * inv_ct * qsr;
        xd[idx::theta] = q * cf - r * sf;
        xd[idx::psi] = qsr * inv_ct;
        xd[idx::x] = L.R[0] * u + L.R[1] * v + L.R[2] * w;
        xd[idx::y] = L.R[3] * u + L.R[4] * v + L.R[5] * w;
        xd[idx::z] = L.R[6] * u + L.R[7] * v + L.R[8] * w;
        xd[idx::omega] = L.omega_dot;
    }

    /// body_force() on lanes (same arithmetic).
    template <bool WindAxes>
    static void body_force_lanes(const lanes::V& lift, const lanes::V& drag, const lanes::V& side, const LaneBlock& L,
                                 lanes::V& fx, lanes::V& fy, lanes::V& fz) noexcept
    {
        const lanes::V &ca = L.ca, &sa = L.sa, &cb = L.cb, &sb = L.sb;
        if constexpr (WindAxes) {
            fx = -drag * ca * cb - side * ca * sb + lift * sa;
            fy = -drag * sb + side * cb;
            fz = -drag * sa * cb - side * sa * sb - lift * ca;
        } else {
            fx = -drag * ca + lift * sa;
            fy = side;
            fz = -drag * sa - lift * ca;
        }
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

/// The paper's plant and prediction model: AeroSim's Aerosonde with its piston engine.
using Aerosonde = FixedWing<PistonPropeller>;
/// Beard & McLain's 2nd-edition Aerosonde with its quasi-steady electric motor.
using AerosondeBM2 = FixedWing<QuasiSteadyMotor>;

static_assert(Dynamics<Aerosonde> && BoundedControls<Aerosonde> && BatchDynamics<Aerosonde> && SafetyCommand<Aerosonde>);
static_assert(Dynamics<AerosondeBM2> && BoundedControls<AerosondeBM2> && SafetyCommand<AerosondeBM2>);

/// AeroSim Aerosonde with `fuel_kg` on board (2 kg: the AeroSim demos, m = 10.5 kg), ISA, still air.
inline Aerosonde make_aerosonde(double fuel_kg = 2.0, Environment env = {})
{
    return Aerosonde(aerosim_aerosonde_airframe(fuel_kg), PistonPropeller(), env);
}

/// Beard & McLain 2nd-ed. Aerosonde in their constant-density air (rho = 1.2682 kg/m^3).
inline AerosondeBM2 make_aerosonde_bm2()
{
    return AerosondeBM2(beard_mclain_aerosonde_airframe(), QuasiSteadyMotor(),
                        Environment{Atmosphere::constant_density(1.2682), Wind{}});
}

} // namespace mms::dynamics
