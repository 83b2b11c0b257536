// mms/planning/kinematic_model.hpp — the paper's kinematic aircraft model (section 2, eq. 1):
// constant speed V, turn rate chi_dot = (V/R) u, climb angle gamma = gamma_max w, with the
// commands u, w in [-1, 1] taken from a finite set. Integrated exactly over a step.
// Climb and descent limits may differ (an aircraft climbs on excess thrust but descends at idle,
// dynamics/performance_envelope.hpp): w in [0, 1] scales gamma_max, w in [-1, 0) scales the
// descent limit, so w keeps eq. 1's form and its range [-1, 1] maps onto [gamma_min, gamma_max].
//
// Convention pinned here (eq. 1 read with the text under it): w scales the climb ANGLE, not the
// speed, so Xdot = V cos(chi) cos(gamma), Ydot = V sin(chi) cos(gamma), Zdot = V sin(gamma).
// The turn rate is the paper's (V/R) u, so the horizontal radius of a climbing turn is
// R cos(gamma) / |u| (the verifier checks the turn RATE against V/R).
#pragma once

#include <cmath>
#include <optional>
#include <span>
#include <vector>

#include "mms/core/angles.hpp"
#include "mms/core/error.hpp"
#include "mms/core/frames.hpp"
#include "mms/planning/concepts.hpp"

namespace mms::planning {

struct KinematicModelSettings {
    double speed_mps = 25.0;                     ///< V, constant
    double turn_radius_m = 150.0;                ///< R, minimum turn radius (u = +-1)
    double max_climb_rad = deg_to_rad(6.0);      ///< gamma_max, in (0, pi/2)
    /// Steepest descent angle as a positive number, in (0, pi/2); gamma_min = -max_descent_rad.
    /// Unset: equal to max_climb_rad (eq. 1's symmetric limits).
    std::optional<double> max_descent_rad;
    double step_s = 4.0;                         ///< duration of one search step (our choice)
    std::vector<double> turn_commands{-1.0, -0.5, 0.0, 0.5, 1.0};  ///< values of u
    std::vector<double> climb_commands{-1.0, -0.5, 0.0, 0.5, 1.0}; ///< values of w
};

namespace detail {
/// sin(x)/x, accurate near 0.
inline double sinc(double x) noexcept
{
    if (std::abs(x) < 1e-4) return 1.0 - x * x / 6.0;
    return std::sin(x) / x;
}
} // namespace detail

/// Eq. 1 with commands held over a step. Satisfies VehicleModel and BoundedAcceleration.
class KinematicModel {
public:
    struct State {
        Vec3 position = Vec3::Zero(); ///< x north, y east, z up, m
        double chi = 0.0;             ///< course, rad
        double gamma = 0.0;           ///< climb angle flown over the last step, rad
    };
    struct Command {
        double u = 0.0; ///< turn command in [-1, 1]
        double w = 0.0; ///< climb command in [-1, 1]
        friend bool operator==(const Command&, const Command&) = default;
    };

    /// Throws mms::Error on non-positive V, R or step, gamma_max or the descent limit outside
    /// (0, pi/2), an empty command list, a command outside [-1, 1] or NaN.
    explicit KinematicModel(const KinematicModelSettings& s = {}) : settings_(s)
    {
        require_positive(s.speed_mps, "kinematic model speed_mps");
        require_positive(s.turn_radius_m, "kinematic model turn_radius_m");
        require_positive(s.step_s, "kinematic model step_s");
        MMS_CHECK(s.max_climb_rad > 0.0 && s.max_climb_rad < pi / 2,
                  "kinematic model max_climb_rad must be in (0, pi/2), got ", s.max_climb_rad);
        descent_ = s.max_descent_rad.value_or(s.max_climb_rad);
        MMS_CHECK(descent_ > 0.0 && descent_ < pi / 2,
                  "kinematic model max_descent_rad must be in (0, pi/2), got ", descent_);
        MMS_CHECK(!s.turn_commands.empty(), "kinematic model: empty turn command set");
        MMS_CHECK(!s.climb_commands.empty(), "kinematic model: empty climb command set");
        for (double u : s.turn_commands)
            MMS_CHECK(u >= -1.0 && u <= 1.0, "kinematic model turn command u must be in [-1, 1], got ", u);
        for (double w : s.climb_commands)
            MMS_CHECK(w >= -1.0 && w <= 1.0, "kinematic model climb command w must be in [-1, 1], got ", w);
        commands_.reserve(s.turn_commands.size() * s.climb_commands.size());
        for (double u : s.turn_commands)
            for (double w : s.climb_commands) commands_.push_back({u, w});
        turn_rate_max_ = s.speed_mps / s.turn_radius_m;
    }

    const KinematicModelSettings& settings() const noexcept { return settings_; }
    std::span<const Command> commands() const noexcept { return commands_; }
    double step_time() const noexcept { return settings_.step_s; }
    double max_turn_rate() const noexcept { return turn_rate_max_; } ///< V/R, rad/s
    double max_climb_angle() const noexcept { return settings_.max_climb_rad; } ///< gamma_max > 0
    double min_climb_angle() const noexcept { return -descent_; }              ///< gamma_min < 0
    /// The climb angle flown under climb command w (eq. 1: w >= 0 scales gamma_max, w < 0 the
    /// descent limit).
    double climb_angle_of(double w) const noexcept { return w >= 0.0 ? settings_.max_climb_rad * w : descent_ * w; }

    /// The state after t seconds under c, in closed form: constant turn rate and climb angle
    /// give a helix whose horizontal chord has length V cos(gamma) t sinc(dchi/2) along the
    /// mean course chi + dchi/2.
    State propagate(const State& s, const Command& c, double t) const noexcept
    {
        const double v = settings_.speed_mps;
        const double gamma = climb_angle_of(c.w);
        const double dchi = turn_rate_max_ * c.u * t;
        const double chord = v * std::cos(gamma) * t * detail::sinc(0.5 * dchi);
        const double mid = s.chi + 0.5 * dchi;
        State n;
        n.position = s.position + Vec3{chord * std::cos(mid), chord * std::sin(mid),
                                       v * std::sin(gamma) * t};
        n.chi = wrap_pi(s.chi + dchi);
        n.gamma = gamma;
        return n;
    }
    State step(const State& s, const Command& c) const noexcept
    {
        return propagate(s, c, settings_.step_s);
    }

    Vec3 position(const State& s) const noexcept { return s.position; }
    double heading(const State& s) const noexcept { return s.chi; }
    double climb_angle(const State& s) const noexcept { return s.gamma; }
    double speed(const State&) const noexcept { return settings_.speed_mps; }

    /// |d^2 p/dt^2| within a step: horizontal centripetal V cos(gamma) * (V/R)|u| <= V^2/R |u|.
    double max_acceleration(const Command& c) const noexcept
    {
        return settings_.speed_mps * turn_rate_max_ * std::abs(c.u);
    }

private:
    KinematicModelSettings settings_;
    std::vector<Command> commands_;
    double turn_rate_max_ = 0.0;
    double descent_ = 0.0; ///< positive: the descent limit
};

static_assert(VehicleModel<KinematicModel>);
static_assert(BoundedAcceleration<KinematicModel>);

} // namespace mms::planning
