// mms/dynamics/wind.hpp — wind as a model input: a steady wind in NED plus a body-axis gust, and
// Dryden turbulence (MIL-F-8785C shaping filters, Beard & McLain §4.4) whose filter state the plant
// simulator advances once per step with a seeded mms::Rng.
#pragma once

#include <cmath>

#include "mms/core/error.hpp"
#include "mms/core/frames.hpp"
#include "mms/core/random.hpp"

namespace mms::dynamics {

/// Wind seen by the airframe: air velocity relative to the ground, steady part in NED and gust in
/// body axes (held constant over an integration step: zero-order hold).
struct Wind {
    Vec3 steady_ned = Vec3::Zero(); ///< m/s, NED (a wind *from* the west blows towards +y east)
    Vec3 gust_body = Vec3::Zero();  ///< m/s, body axes

    void validate() const
    {
        for (int i = 0; i < 3; ++i) {
            MMS_CHECK(std::isfinite(steady_ned[i]), "Wind: steady_ned[", i, "] must be finite, got ",
                      steady_ned[i]);
            MMS_CHECK(std::isfinite(gust_body[i]), "Wind: gust_body[", i, "] must be finite, got ",
                      gust_body[i]);
        }
    }
};

/// Dryden gust intensities (m/s) and scale lengths (m).
struct DrydenParams {
    double sigma_u = 1.06, sigma_v = 1.06, sigma_w = 0.7;
    double length_u = 200.0, length_v = 200.0, length_w = 50.0;

    /// Beard & McLain Table 4.1: low altitude (50 m), light turbulence.
    static DrydenParams low_altitude_light() { return {1.06, 1.06, 0.7, 200.0, 200.0, 50.0}; }
    /// Low altitude, moderate turbulence.
    static DrydenParams low_altitude_moderate() { return {2.12, 2.12, 1.4, 200.0, 200.0, 50.0}; }
    /// Medium altitude (600 m), light turbulence.
    static DrydenParams medium_altitude_light() { return {1.5, 1.5, 1.5, 533.0, 533.0, 533.0}; }
    /// Medium altitude, moderate turbulence.
    static DrydenParams medium_altitude_moderate() { return {3.0, 3.0, 3.0, 533.0, 533.0, 533.0}; }

    void validate() const
    {
        MMS_CHECK(std::isfinite(sigma_u) && sigma_u >= 0.0, "DrydenParams: sigma_u must be >= 0, got ", sigma_u);
        MMS_CHECK(std::isfinite(sigma_v) && sigma_v >= 0.0, "DrydenParams: sigma_v must be >= 0, got ", sigma_v);
        MMS_CHECK(std::isfinite(sigma_w) && sigma_w >= 0.0, "DrydenParams: sigma_w must be >= 0, got ", sigma_w);
        require_positive(length_u, "DrydenParams: length_u [m]");
        require_positive(length_v, "DrydenParams: length_v [m]");
        require_positive(length_w, "DrydenParams: length_w [m]");
    }
};

/// Dryden turbulence: H_u(s) = sigma_u sqrt(2 Va/L_u) / (s + Va/L_u) and
/// H_v(s) = sigma_v sqrt(3 Va/L_v) (s + Va/(sqrt3 L_v)) / (s + Va/L_v)^2 (same for w), driven
/// by unit white noise. The first-order filter is discretised exactly (so its stationary variance
/// is sigma_u^2 at any step); the second-order ones are advanced in controllable canonical form
/// by an Euler-Maruyama step (variance error O(dt Va / L): ~0.3 % at 40 Hz, 25 m/s, L = 200 m).
class DrydenTurbulence {
public:
    explicit DrydenTurbulence(DrydenParams p = {}, std::uint64_t seed = 0) : p_(p), rng_(seed)
    {
        p_.validate();
    }

    /// Advances the filters by dt at airspeed va and returns the gust in body axes.
    Vec3 step(double dt, double va)
    {
        require_positive(dt, "DrydenTurbulence::step: dt [s]");
        require_positive(va, "DrydenTurbulence::step: airspeed [m/s]");
        // u: exact discretisation of the first-order Gauss-Markov process.
        const double a = std::exp(-va * dt / p_.length_u);
        xu_ = a * xu_ + p_.sigma_u * std::sqrt(1.0 - a * a) * rng_.normal();
        const double gv = second_order(sv_, dt, va, p_.sigma_v, p_.length_v);
        const double gw = second_order(sw_, dt, va, p_.sigma_w, p_.length_w);
        return {xu_, gv, gw};
    }

    const DrydenParams& params() const noexcept { return p_; }

private:
    // State x = [x1, x2] of  x1' = x2,  x2' = -w^2 x1 - 2 w x2 + n,  y = K (x2 + w/sqrt3 x1) with
    // w = Va/L, K = sigma sqrt(3 w) and n unit white noise (intensity 1).
    double second_order(double (&s)[2], double dt, double va, double sigma, double length_scale)
    {
        const double w = va / length_scale;
        const double n = rng_.normal() / std::sqrt(dt); // white noise of unit intensity, sampled
        const double x1 = s[0], x2 = s[1];
        s[0] = x1 + dt * x2;
        s[1] = x2 + dt * (-w * w * x1 - 2.0 * w * x2 + n);
        return sigma * std::sqrt(3.0 * w) * (s[1] + w / std::sqrt(3.0) * s[0]);
    }

    DrydenParams p_;
    Rng rng_;
    double xu_ = 0.0;
    double sv_[2] = {0.0, 0.0};
    double sw_[2] = {0.0, 0.0};
};

} // namespace mms::dynamics
