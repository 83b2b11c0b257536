// mms/dynamics/atmosphere.hpp — the air the airframe flies in: the ISA troposphere (the flat-earth
// stand-in for AeroSim's 1976 standard atmosphere, aerosonde.md §2.8) or a constant density
// (Beard & McLain's rho = 1.2682 kg/m^3).
#pragma once

#include <cmath>

#include "mms/core/error.hpp"

namespace mms::dynamics {

/// Static air state at one altitude.
struct AirState {
    double density;     ///< kg/m^3
    double pressure;    ///< Pa
    double temperature; ///< K
};

/// ISA troposphere (T = 288.15 - 0.0065 h, p = 101325 (T/288.15)^5.2559, rho = p/(287.05 T)),
/// valid for h in [-1000, 11000] m (the altitude is clamped to that range: the aircraft never
/// leaves it in mms, and a clamp keeps the model finite if a prediction diverges). Or a constant
/// density with sea-level pressure and temperature.
class Atmosphere {
public:
    static constexpr double sea_level_temperature = 288.15;  // K
    static constexpr double sea_level_pressure = 101325.0;   // Pa
    static constexpr double lapse_rate = 0.0065;             // K/m
    static constexpr double gas_constant = 287.05;           // J/(kg K)
    static constexpr double pressure_exponent = 5.2559;      // g / (R L)
    static constexpr double min_altitude = -1000.0, max_altitude = 11000.0;

    /// The ISA troposphere (the default).
    static Atmosphere isa() noexcept { return Atmosphere(); }

    /// A constant density at every altitude (pressure and temperature stay at ISA sea level).
    static Atmosphere constant_density(double rho)
    {
        require_positive(rho, "Atmosphere::constant_density: density [kg/m^3]");
        Atmosphere a;
        a.constant_ = true;
        a.rho_ = rho;
        return a;
    }

    bool is_constant() const noexcept { return constant_; }

    /// Air state at geometric altitude h [m] above mean sea level.
    AirState at(double h) const noexcept
    {
        if (constant_) return {rho_, sea_level_pressure, sea_level_temperature};
        h = std::fmin(std::fmax(h, min_altitude), max_altitude);
        const double t = sea_level_temperature - lapse_rate * h;
        const double p = sea_level_pressure * std::pow(t / sea_level_temperature, pressure_exponent);
        return {p / (gas_constant * t), p, t};
    }

private:
    Atmosphere() = default;
    bool constant_ = false;
    double rho_ = 1.225;
};

} // namespace mms::dynamics
