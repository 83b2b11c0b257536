// Shared fixtures of the dynamics tests: a force-free rigid body built from the fixed-wing model
// (zero aero coefficients, zero propeller tables, zero gravity), and small numeric helpers.
#pragma once

#include <cmath>

#include "mms/dynamics.hpp"

namespace mms::test {

/// The Aerosonde's airframe with every force and moment switched off.
inline dynamics::Aerosonde free_body(double jx, double jy, double jz, double jxz)
{
    using namespace dynamics;
    AirframeParams a = aerosim_aerosonde_airframe(0.0);
    a.aero = AeroCoefficients{};
    a.gravity = 0.0;
    a.empty = {8.5, Vec3::Zero(), jx, jy, jz, jxz};
    a.gross = {13.5, Vec3::Zero(), jx, jy, jz, jxz};
    a.aero_center = Vec3::Zero();
    PistonPropellerParams p;
    p.thrust_coeff.fill(0.0);
    p.power_coeff.fill(0.0);
    for (auto& row : p.power_w) row.fill(0.0);
    return Aerosonde(a, PistonPropeller(p));
}

inline double rel_diff(double a, double b) { return std::abs(a - b) / std::abs(b); }

} // namespace mms::test
