// Shared fixtures of the control/mission tests: analytic reference paths (straight line,
// constant-radius turn), a point-mass NMPC at the paper's horizon settings and the Aerosonde in a
// column of sinking or rising air.
#pragma once

#include <cmath>
#include <vector>

#include "mms/control.hpp"
#include "mms/dynamics.hpp"
#include "mms/optim.hpp"
#include "mms/planning/path.hpp"

namespace mms::test {

/// A straight path from `start` (local frame) along course chi, climb gamma, speed v, `duration` s.
inline planning::Path straight_path(const Vec3& start, double chi, double gamma, double v, double duration,
                                    double step = 0.25)
{
    std::vector<planning::Waypoint> w;
    for (double t = 0.0; t <= duration + 1e-9; t += step)
        w.push_back({t, start + v * t * direction_local(chi, gamma), chi, gamma, v});
    return planning::Path(w, w);
}

/// A level constant-radius turn (radius r > 0: right turn) starting at `start` on course chi0.
inline planning::Path turn_path(const Vec3& start, double chi0, double r, double v, double duration, double step = 0.25)
{
    const double sgn = r > 0 ? 1.0 : -1.0, rad = std::abs(r);
    // Centre to the right (right turn) of the initial course.
    const Vec3 c = start + rad * Vec3(std::cos(chi0 + sgn * 0.5 * pi), std::sin(chi0 + sgn * 0.5 * pi), 0.0);
    std::vector<planning::Waypoint> w;
    for (double t = 0.0; t <= duration + 1e-9; t += step) {
        const double chi = chi0 + sgn * v * t / rad;
        const double ang = chi - sgn * 0.5 * pi; // from the centre to the aircraft
        w.push_back({t, c + rad * Vec3(std::cos(ang), std::sin(ang), 0.0), wrap_pi(chi), 0.0, v});
    }
    return planning::Path(w, w);
}

/// Point-mass state (NED position, V, chi, gamma) from a local position.
inline dynamics::PointMass::State point_mass_state(const Vec3& local, double v, double chi)
{
    dynamics::PointMass::State x;
    x << local.x(), local.y(), -local.z(), v, chi, 0.0;
    return x;
}

/// Level-flight throttle of the point mass at speed v and altitude h (n = 1, bank 0).
inline double point_mass_level_throttle(const dynamics::PointMass& m, double v, double h)
{
    const auto& p = m.params();
    const double rho = dynamics::Atmosphere::isa().at(h).density;
    const double qs = 0.5 * rho * v * v * p.wing_area;
    const double cl = p.mass * p.gravity / qs;
    return qs * (p.drag_zero + p.induced_drag * cl * cl) / p.max_thrust;
}

/// Position (eq. 11) as the "P" and course/climb as the "D" of the tracking; weights from a small
/// sweep on the straight-line and turn cases of tests/mission.
using PointMassCost = control::CostSum<control::PositionTracking, control::CourseClimbTracking, control::AirspeedHold,
                                       control::CommandEffort, control::SlopeEffort>;

inline PointMassCost point_mass_cost(double slope_weight = 0.5)
{
    PointMassCost c;
    c.get<control::PositionTracking>().weight = Vec3(0.5, 0.5, 0.5);
    c.get<control::CourseClimbTracking>() = {50.0, 50.0};
    c.get<control::AirspeedHold>().weight = 1.0;
    c.get<control::CommandEffort>() = {Eigen::Vector3d(1.0, 1.0, 0.0), Eigen::Vector3d(0.0, 1.0, 0.0), false};
    c.get<control::SlopeEffort>().weight = Eigen::Vector3d::Constant(slope_weight);
    return c;
}

/// Point-mass NMPC: T_p = 3 s, T_c = 1 s in n_c = 2 segments, 40 Hz; slopes: bank 1 rad/s, load
/// 2 /s, throttle 1 /s. (With the paper's T_p = 1 s the point mass, whose bank acts on position
/// only through the course, is too myopic: it banks to the limit and overshoots; measured RMS
/// 9-25 m on the straight-line case against 0.3 m with T_p = 3 s.)
inline control::NmpcSettings point_mass_settings(int generations = 20)
{
    control::NmpcSettings s;
    s.horizon = control::Horizon{3.0, 1.0, 2.0, 40.0};
    s.slope_lower = Eigen::Vector3d(-1.0, -2.0, -1.0);
    s.slope_upper = -s.slope_lower;
    s.budget = optim::Budget::generations(generations);
    return s;
}

inline optim::GeneticAlgorithm<> small_ga(Eigen::Index population = 24, std::uint64_t seed = 7)
{
    optim::GeneticAlgorithmSettings g;
    g.population = population;
    g.seed = seed;
    return optim::GeneticAlgorithm<>(g);
}

/// The Aerosonde in a column of vertically moving air: between two north positions the air moves
/// down at `down_mps` (< 0: rising; a sharp-edged downdraft or updraft the aircraft flies into),
/// elsewhere it is still. The controller is not told: it sees it as the plant's response.
struct VerticalAirColumn : dynamics::Aerosonde {
    double north_begin_m = 0.0, north_end_m = 0.0, down_mps = 0.0;
    State derivative(const State& x, const Control& u) const
    {
        const double north = x[dynamics::idx::x];
        if (north < north_begin_m || north >= north_end_m) return dynamics::Aerosonde::derivative(x, u);
        dynamics::Aerosonde in_column(*this);
        in_column.set_wind(dynamics::Wind{Vec3(0.0, 0.0, down_mps), Vec3::Zero()});
        return in_column.derivative(x, u);
    }
};

} // namespace mms::test
