// mms/dynamics/detail/atmosphere_lanes.inl — Atmosphere::at() over a lane, compiled per ISA
// (detail/lanes_foreach_isa.hpp).

/// at() over a lane of altitudes (the batch derivative): the same clamp and series arithmetic on
/// every lane, so equal to at() lane by lane.
template <>
struct Kernels<Atmosphere> {
    static void at(const Atmosphere& a, const V& h, V& rho, V& pressure, V& temperature) noexcept
    {
        const V zero{};
        if (a.constant_) {
            rho = zero + a.rho_, pressure = zero + Atmosphere::sea_level_pressure;
            temperature = zero + Atmosphere::sea_level_temperature;
            return;
        }
        V hc;
        clamp(h, Atmosphere::min_altitude, Atmosphere::max_altitude, hc);
        a.series(hc, rho, pressure, temperature);
    }
};
