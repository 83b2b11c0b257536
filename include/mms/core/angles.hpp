// mms/core/angles.hpp — angle helpers: degree/radian conversion and wrapping.
//
// Code works in radians everywhere; degrees appear only at the CLI/CSV edges (named `_deg`).
// NaN and infinities pass through unchanged (NaN): inputs are validated where they enter.
#pragma once

#include <cmath>
#include <numbers>

namespace mms {

inline constexpr double pi = std::numbers::pi;
inline constexpr double two_pi = 2.0 * std::numbers::pi;

constexpr double deg_to_rad(double deg) noexcept { return deg * (pi / 180.0); }
constexpr double rad_to_deg(double rad) noexcept { return rad * (180.0 / pi); }

/// Wraps to (-pi, pi]: +pi stays +pi and -pi maps to +pi, so the result is unique.
inline double wrap_pi(double a) noexcept
{
    if (a > -pi && a <= pi) return a; // the common case costs one comparison pair
    double r = std::remainder(a, two_pi); // in [-pi, pi], exact (IEEE remainder)
    if (r <= -pi) r += two_pi;
    return r;
}

/// Wraps to [0, 2 pi).
inline double wrap_two_pi(double a) noexcept
{
    if (a >= 0.0 && a < two_pi) return a;
    double r = std::fmod(a, two_pi);
    if (r < 0.0) r += two_pi;
    if (r >= two_pi) r -= two_pi; // fmod of a tiny negative number can round up to 2 pi
    return r;
}

/// Signed smallest rotation from `from` to `to`, in (-pi, pi].
inline double angle_diff(double to, double from) noexcept { return wrap_pi(to - from); }

} // namespace mms
