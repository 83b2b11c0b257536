// mms/mission/encounter_metrics.hpp — how close an encounter came, as airspace standards count it:
// the near mid-air collision (NMAC: < 500 ft horizontal and < 100 ft vertical at the same time)
// and the loss of well clear (DO-365B non-cooperative: 2200 ft / 450 ft, guidance::WellClear),
// accumulated step by step from the true relative position of each obstacle's centre. Used by
// the sense & avoid supervisor's collision stop (every integration step) and the encounter
// campaign (examples/campaign.cpp --encounters).
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>

#include "mms/core/error.hpp"
#include "mms/core/frames.hpp"
#include "mms/guidance/avoidance_modes.hpp"

namespace mms::mission {

/// The volumes an encounter is judged by (centre to centre).
struct EncounterThresholds {
    double nmac_horizontal_m = 500.0 * 0.3048;
    double nmac_vertical_m = 100.0 * 0.3048;
    guidance::WellClear well_clear{};

    void validate() const
    {
        require_positive(nmac_horizontal_m, "NMAC horizontal_m");
        require_positive(nmac_vertical_m, "NMAC vertical_m");
        well_clear.validate();
    }
};

/// One obstacle's encounter: the closest it came and whether it was an NMAC or a loss of well
/// clear. add() takes every step; a step of dt inside the well-clear volume adds dt to the loss.
struct EncounterRecord {
    int obstacle_id = 0;
    double min_range_m = std::numeric_limits<double>::infinity(); ///< 3-D, centre to CG
    double min_range_t_s = 0.0;
    double horizontal_at_min_m = 0.0, vertical_at_min_m = 0.0;    ///< at the closest 3-D point
    /// The smallest horizontal separation while vertically inside the NMAC height (what decides
    /// an NMAC), infinity when never that close vertically.
    double min_horizontal_in_nmac_band_m = std::numeric_limits<double>::infinity();
    bool nmac = false;
    /// When the NMAC volume was first entered (NaN: never); with the first estimate's time
    /// (SensingRecord) it is the warning a sensor gave: the campaign's sensor-limited encounters.
    double nmac_entry_t_s = std::numeric_limits<double>::quiet_NaN();
    bool lost_well_clear = false;
    double well_clear_loss_s = 0.0;

    void add(double t_s, double dt_s, const Vec3& relative_ned, const EncounterThresholds& th) noexcept
    {
        const double h = relative_ned.head<2>().norm(), v = std::abs(relative_ned.z()), r = relative_ned.norm();
        if (r < min_range_m) {
            min_range_m = r;
            min_range_t_s = t_s;
            horizontal_at_min_m = h;
            vertical_at_min_m = v;
        }
        if (v < th.nmac_vertical_m) min_horizontal_in_nmac_band_m = std::min(min_horizontal_in_nmac_band_m, h);
        if (h < th.nmac_horizontal_m && v < th.nmac_vertical_m && !nmac) {
            nmac = true;
            nmac_entry_t_s = t_s;
        }
        if (th.well_clear.inside(relative_ned)) {
            lost_well_clear = true;
            well_clear_loss_s += dt_s;
        }
    }
};

} // namespace mms::mission
