// mms/dynamics/turbulence_mil_f_8785c.hpp — the Dryden parameters MIL-F-8785C (and MIL-HDBK-1797)
// give at a height above the terrain for a severity: the low-altitude model below 1000 ft, the
// medium/high-altitude one from 2000 ft, interpolated between; and DrydenModel, what sets the
// parameters of every step: a fixed set or the specification's at the aircraft's height; and the
// one table of the flying programs' turbulence names. The formulas, the chart's values and the
// choices made are in docs/turbulence.md.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <optional>
#include <string>
#include <string_view>
#include <variant>

#include "mms/core/error.hpp"
#include "mms/dynamics/wind.hpp"

namespace mms::dynamics {

/// The specification's severities: the wind at 20 ft (low altitude) and the probability of
/// exceedance of the intensity (medium/high altitude).
enum class TurbulenceSeverity : int {
    light = 0,    ///< W20 = 15 kt; 10^-2
    moderate = 1, ///< W20 = 30 kt; 10^-3
    severe = 2,   ///< W20 = 45 kt; 10^-5
};

inline std::string_view to_string(TurbulenceSeverity s) noexcept
{
    switch (s) {
    case TurbulenceSeverity::light: return "light";
    case TurbulenceSeverity::moderate: return "moderate";
    case TurbulenceSeverity::severe: return "severe";
    }
    return "?";
}

namespace mil_f_8785c {

inline constexpr double foot_m = 0.3048;
inline constexpr double knot_mps = 1852.0 / 3600.0;
/// Below this height the parameters are those at it (the specification's 10 ft minimum: L_w = h
/// goes to zero at the ground).
inline constexpr double min_height_m = 10.0 * foot_m;
inline constexpr double low_altitude_top_m = 1000.0 * foot_m;
inline constexpr double high_altitude_bottom_m = 2000.0 * foot_m;
/// The medium/high-altitude scale length (all three components).
inline constexpr double high_altitude_length_m = 1750.0 * foot_m;

/// Wind speed at 20 ft of a severity [m/s].
constexpr double wind_at_20ft_mps(TurbulenceSeverity s) noexcept
{
    switch (s) {
    case TurbulenceSeverity::light: return 15.0 * knot_mps;
    case TurbulenceSeverity::moderate: return 30.0 * knot_mps;
    case TurbulenceSeverity::severe: return 45.0 * knot_mps;
    }
    return 0.0;
}

/// Low altitude (h below 1000 ft, h in ft inside): L_w = h, L_u = L_v = h / (0.177 + 0.000823 h)^1.2,
/// sigma_w = 0.1 W20, sigma_u = sigma_v = sigma_w / (0.177 + 0.000823 h)^0.4.
inline DrydenParams low_altitude(TurbulenceSeverity s, double height_m)
{
    const double h_ft = std::max(height_m, min_height_m) / foot_m;
    const double k = 0.177 + 0.000823 * h_ft;
    const double sigma_w = 0.1 * wind_at_20ft_mps(s);
    const double sigma_uv = sigma_w / std::pow(k, 0.4);
    const double length_uv = h_ft / std::pow(k, 1.2) * foot_m;
    return {sigma_uv, sigma_uv, sigma_w, length_uv, length_uv, h_ft * foot_m};
}

/// Medium/high altitude (from 2000 ft): L = 1750 ft, sigma_u = sigma_v = sigma_w from the
/// specification's probability-of-exceedance chart against altitude, linear between its points
/// and held beyond the last (ft and ft/s: docs/turbulence.md).
inline DrydenParams high_altitude(TurbulenceSeverity s, double height_m)
{
    static constexpr std::array<double, 12> altitude_ft{500.0,   1750.0,  3750.0,  7500.0,  15000.0, 25000.0,
                                                        35000.0, 45000.0, 55000.0, 65000.0, 75000.0, 80000.0};
    static constexpr std::array<std::array<double, 12>, 3> sigma_ftps{{
        {6.6, 6.9, 7.4, 6.7, 4.6, 2.7, 0.4, 0.0, 0.0, 0.0, 0.0, 0.0},       // 10^-2: light
        {8.6, 9.6, 10.6, 10.1, 8.0, 6.6, 5.0, 4.2, 2.7, 0.0, 0.0, 0.0},     // 10^-3: moderate
        {15.6, 17.6, 23.0, 23.6, 22.1, 20.0, 16.0, 15.1, 12.1, 7.9, 6.2, 5.1} // 10^-5: severe
    }};
    const auto& row = sigma_ftps[static_cast<std::size_t>(s)];
    const double h_ft = std::clamp(height_m / foot_m, altitude_ft.front(), altitude_ft.back());
    std::size_t i = 0;
    while (i + 2 < altitude_ft.size() && h_ft > altitude_ft[i + 1]) ++i;
    const double f = (h_ft - altitude_ft[i]) / (altitude_ft[i + 1] - altitude_ft[i]);
    const double sigma = (row[i] + f * (row[i + 1] - row[i])) * foot_m;
    return {sigma, sigma, sigma, high_altitude_length_m, high_altitude_length_m, high_altitude_length_m};
}

/// The parameters at a height above the terrain [m]: low altitude up to 1000 ft, high altitude
/// from 2000 ft, each sigma and L linear in height between the two models' values at 1000 and
/// 2000 ft. Heights below 10 ft (and below the terrain) are taken at 10 ft. mms::Error on NaN.
inline DrydenParams params_at(TurbulenceSeverity s, double height_m)
{
    MMS_CHECK(!std::isnan(height_m), "MIL-F-8785C turbulence: the height above the terrain is NaN");
    if (height_m <= low_altitude_top_m) return low_altitude(s, height_m);
    if (height_m >= high_altitude_bottom_m) return high_altitude(s, height_m);
    const DrydenParams lo = low_altitude(s, low_altitude_top_m), hi = high_altitude(s, high_altitude_bottom_m);
    const double f = (height_m - low_altitude_top_m) / (high_altitude_bottom_m - low_altitude_top_m);
    const auto mix = [f](double a, double b) { return a + f * (b - a); };
    return {mix(lo.sigma_u, hi.sigma_u),   mix(lo.sigma_v, hi.sigma_v),   mix(lo.sigma_w, hi.sigma_w),
            mix(lo.length_u, hi.length_u), mix(lo.length_v, hi.length_v), mix(lo.length_w, hi.length_w)};
}

} // namespace mil_f_8785c

/// What sets the Dryden parameters of every step: a fixed set (DrydenParams converts to one), or
/// MIL-F-8785C at the aircraft's height above the terrain for a severity.
class DrydenModel {
public:
    DrydenModel(DrydenParams fixed) : model_(fixed) {} // NOLINT: a fixed set is a model

    static DrydenModel mil_f_8785c(TurbulenceSeverity s) { return DrydenModel(s); }

    [[nodiscard]] bool height_dependent() const noexcept { return std::holds_alternative<TurbulenceSeverity>(model_); }

    /// The parameters at a height above the terrain [m] (a fixed set ignores it).
    [[nodiscard]] DrydenParams at(double height_m) const
    {
        if (const auto* s = std::get_if<TurbulenceSeverity>(&model_)) return mil_f_8785c::params_at(*s, height_m);
        return std::get<DrydenParams>(model_);
    }

    /// How the summaries name it: "MIL-F-8785C moderate" or "fixed".
    [[nodiscard]] std::string name() const
    {
        if (const auto* s = std::get_if<TurbulenceSeverity>(&model_))
            return "MIL-F-8785C " + std::string(to_string(*s));
        return "fixed";
    }

    void validate() const
    {
        if (const auto* p = std::get_if<DrydenParams>(&model_)) {
            p->validate();
        } else {
            const auto s = static_cast<int>(std::get<TurbulenceSeverity>(model_));
            MMS_CHECK(s >= 0 && s <= 2, "DrydenModel: unknown MIL-F-8785C severity ", s);
        }
    }

private:
    explicit DrydenModel(TurbulenceSeverity s) : model_(s) {}
    std::variant<DrydenParams, TurbulenceSeverity> model_;
};

/// The turbulence of a flight by name, the one table of the flying programs (--turbulence, the
/// campaign's conditions): none, or light | moderate | severe, MIL-F-8785C at the aircraft's height
/// above the terrain (W20 = 15, 30, 45 kt below 1000 ft). mms::Error on any other name.
inline std::optional<DrydenModel> turbulence_from_name(std::string_view name)
{
    // The names are to_string's, so the table and the summary's spelling cannot drift apart.
    for (const auto s : {TurbulenceSeverity::light, TurbulenceSeverity::moderate, TurbulenceSeverity::severe})
        if (name == to_string(s)) return DrydenModel::mil_f_8785c(s);
    MMS_CHECK(name == "none", "turbulence must be none, light, moderate or severe, got '", std::string(name), "'");
    return std::nullopt;
}

} // namespace mms::dynamics
