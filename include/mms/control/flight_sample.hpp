// mms/control/flight_sample.hpp — what the NMPC's cost terms and the closed-loop logger read from
// a model state: position and velocity (NED), body speeds and rates, attitude, air data (paper
// Fig. 5-8 signals). A model plugs in by an ADL-found `flight_sample(model, state)`; the
// Aerosonde (FixedWing), its quaternion-attitude plant and the point mass have theirs here.
#pragma once

#include <algorithm>
#include <cmath>
#include <concepts>
#include <limits>
#include <utility>

#include "mms/core/frames.hpp"
#include "mms/dynamics/concepts.hpp"
#include "mms/dynamics/fixed_wing.hpp"
#include "mms/dynamics/point_mass.hpp"
#include "mms/dynamics/quaternion_fixed_wing.hpp"

namespace mms::control {

/// One state seen as an aircraft. Air data relative to the model's (frozen) wind.
struct FlightSample {
    Vec3 position_ned = Vec3::Zero();  ///< m
    Vec3 velocity_ned = Vec3::Zero();  ///< m/s, ground-relative
    Vec3 velocity_body = Vec3::Zero(); ///< u v w, m/s, ground-relative, body axes
    Vec3 rates_body = Vec3::Zero();    ///< p q r, rad/s
    double phi = 0.0, theta = 0.0, psi = 0.0; ///< rad, 3-2-1
    double airspeed = 0.0;             ///< m/s
    double alpha = 0.0, beta = 0.0;    ///< rad
    double propeller_radps = 0.0;      ///< 0 when the model has none
    /// Course atan2(v_e, v_n) and climb atan2(-v_d, |v_ne|) of velocity_ned, rad, when the
    /// producer computed them (the NMPC's batch sampler, through the lanes); NaN: not filled, and
    /// ground_course_climb() computes them. A user's flight_sample need not set them.
    double course = std::numeric_limits<double>::quiet_NaN();
    double climb = std::numeric_limits<double>::quiet_NaN();
    /// sin(phi), cos(phi) and cos(theta) when the producer computed them (the NMPC's batch
    /// sampler, from the lanes' attitude); NaN: not filled, and bank_sin_cos() and pitch_cos()
    /// take them from std::sin and std::cos. A user's flight_sample need not set them.
    double sin_phi = std::numeric_limits<double>::quiet_NaN();
    double cos_phi = std::numeric_limits<double>::quiet_NaN();
    double cos_theta = std::numeric_limits<double>::quiet_NaN();
};

/// The bank's sine and cosine: the sample's own when filled, else std::sin and std::cos of phi.
inline std::pair<double, double> bank_sin_cos(const FlightSample& f) noexcept
{
    if (!std::isnan(f.sin_phi) && !std::isnan(f.cos_phi)) return {f.sin_phi, f.cos_phi};
    return {std::sin(f.phi), std::cos(f.phi)};
}

/// The pitch's cosine: the sample's own when filled, else std::cos(theta).
inline double pitch_cos(const FlightSample& f) noexcept
{
    return std::isnan(f.cos_theta) ? std::cos(f.theta) : f.cos_theta;
}

/// The ground velocity's course and climb angle, rad: the sample's own when filled, else from
/// velocity_ned (std::atan2, std::hypot).
inline std::pair<double, double> ground_course_climb(const FlightSample& f) noexcept
{
    if (!std::isnan(f.course) && !std::isnan(f.climb)) return {f.course, f.climb};
    const Vec3& v = f.velocity_ned;
    return {std::atan2(v.y(), v.x()), std::atan2(-v.z(), std::hypot(v.x(), v.y()))};
}

namespace detail {
/// A 6-DOF state as a flight sample, given its body -> NED rotation and Euler angles (the Euler
/// and the quaternion fixed-wing states share it; the elements other than the attitude have the
/// same order in both: u v w p q r first, x y z omega_p last).
template <class X>
FlightSample rigid_body_sample(const dynamics::Wind& wind, const X& x, const Eigen::Matrix3d& r, const Vec3& euler)
{
    constexpr int n = X::RowsAtCompileTime;
    FlightSample f;
    f.position_ned = Vec3(x[n - 4], x[n - 3], x[n - 2]);
    f.velocity_body = Vec3(x[0], x[1], x[2]);
    f.velocity_ned = r * f.velocity_body;
    f.rates_body = Vec3(x[3], x[4], x[5]);
    f.phi = euler.x();
    f.theta = euler.y();
    f.psi = euler.z();
    const Vec3 va = f.velocity_body - r.transpose() * wind.steady_ned - wind.gust_body;
    f.airspeed = va.norm();
    f.alpha = std::atan2(va.z(), va.x());
    f.beta = f.airspeed > 0.0 ? std::asin(std::clamp(va.y() / f.airspeed, -1.0, 1.0)) : 0.0;
    f.propeller_radps = x[n - 1];
    return f;
}
} // namespace detail

/// The 6-DOF fixed-wing state (eq. 18) as a flight sample; air data against the model's wind.
template <class Prop>
FlightSample flight_sample(const dynamics::FixedWing<Prop>& m, const typename dynamics::FixedWing<Prop>::State& x)
{
    namespace ix = dynamics::idx;
    return detail::rigid_body_sample(m.environment().wind, x, ned_from_body(x[ix::phi], x[ix::theta], x[ix::psi]),
                                     Vec3(x[ix::phi], x[ix::theta], x[ix::psi]));
}

/// The quaternion plant's state as a flight sample: the same signals, the attitude as the paper's
/// 3-2-1 Euler angles of the quaternion (theta = +-pi/2 included: euler_from_quaternion).
template <class Prop>
FlightSample flight_sample(const dynamics::QuaternionFixedWing<Prop>& m, const dynamics::QuaternionState& x)
{
    const dynamics::Quaternion q = x.segment<4>(dynamics::qidx::q0);
    return detail::rigid_body_sample(m.environment().wind, x, dynamics::ned_from_body_quaternion(q),
                                     dynamics::euler_from_quaternion(q));
}

/// The 3-DOF point mass (x y z V chi gamma) as a flight sample: attitude (0, gamma, chi), no rates.
inline FlightSample flight_sample(const dynamics::PointMass&, const dynamics::PointMass::State& x)
{
    FlightSample f;
    f.position_ned = Vec3(x[0], x[1], x[2]);
    const double v = x[3], chi = x[4], gamma = x[5];
    f.velocity_ned =
        Vec3(v * std::cos(gamma) * std::cos(chi), v * std::cos(gamma) * std::sin(chi), -v * std::sin(gamma));
    f.velocity_body = Vec3(v, 0.0, 0.0);
    f.theta = gamma;
    f.psi = chi;
    f.airspeed = v;
    return f;
}

/// A model the cost terms and the logger can read: `flight_sample(model, state)` found by ADL
/// (declare yours in your model's namespace, returning mms::control::FlightSample).
template <class M>
concept FlightObservable = dynamics::Dynamics<M> && requires(const M& m, const typename M::State& x) {
    { flight_sample(m, x) } -> std::same_as<FlightSample>;
};

static_assert(FlightObservable<dynamics::Aerosonde> && FlightObservable<dynamics::PointMass> &&
              FlightObservable<dynamics::QuaternionAerosonde>);

} // namespace mms::control
