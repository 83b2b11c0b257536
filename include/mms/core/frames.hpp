// mms/core/frames.hpp — the frame conventions of mms, written down once, and their conversions.
//
// Aircraft (dynamics, sensing): NED earth frame (x north, y east, z down) and body axes (x forward,
//   y right wing, z down); Euler angles 3-2-1 (psi yaw, theta pitch, phi roll).
// Terrain and planning: the local frame, x north, y east, z UP (altitude above the datum, metres).
//   It is NED with z negated, so the planner's course chi (from north towards east, radians) is
//   the aircraft's heading psi and its climb angle gamma (positive up) is the flight-path angle.
//   Its link to lat/lon is explicit: a terrain/geodesy origin on WGS84 (see mms/terrain).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>

#include "mms/core/angles.hpp"

namespace mms {

using Vec3 = Eigen::Vector3d;

/// Local (north, east, up) position to NED (north, east, down).
inline Vec3 ned_from_local(const Vec3& p) noexcept { return {p.x(), p.y(), -p.z()}; }
/// NED (north, east, down) position to local (north, east, up).
inline Vec3 local_from_ned(const Vec3& p) noexcept { return {p.x(), p.y(), -p.z()}; }

/// Unit velocity direction in the local frame for course chi (from north, towards east) and
/// climb angle gamma (positive up).
inline Vec3 direction_local(double chi, double gamma) noexcept
{
    return {std::cos(gamma) * std::cos(chi), std::cos(gamma) * std::sin(chi), std::sin(gamma)};
}

/// The velocity of the air in a wind of `speed_mps` blowing FROM `from_deg` (degrees from north
/// towards east, as weather reports give it): towards the opposite direction, horizontal, so the
/// same vector in NED and in the local frame. The one meaning of a wind's direction in mms.
inline Vec3 wind_from(double speed_mps, double from_deg) noexcept
{
    const double from = deg_to_rad(from_deg);
    return {-speed_mps * std::cos(from), -speed_mps * std::sin(from), 0.0};
}

/// Rotation matrix body -> NED for 3-2-1 Euler angles (phi roll, theta pitch, psi yaw).
inline Eigen::Matrix3d ned_from_body(double phi, double theta, double psi) noexcept
{
    const double cf = std::cos(phi), sf = std::sin(phi);
    const double ct = std::cos(theta), st = std::sin(theta);
    const double cp = std::cos(psi), sp = std::sin(psi);
    Eigen::Matrix3d r;
    r << ct * cp, sf * st * cp - cf * sp, cf * st * cp + sf * sp, ct * sp, sf * st * sp + cf * cp,
        cf * st * sp - sf * cp, -st, sf * ct, cf * ct;
    return r;
}

} // namespace mms
