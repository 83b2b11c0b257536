// mms/control/command_profile.hpp — the NMPC's command strategy (paper eq. 12-17): over the
// command horizon T_c split into n_c = T_c * f_c segments each control ramps linearly from the
// value applied now with a bounded slope (eq. 13-14, 16-17), is held from T_c to T_p (eq. 15),
// and is clamped to the command bounds (eq. 12). The decision vector is the slopes.
// CommandProfileBlock: the profiles of a block of candidates, one column each (the batch rollout).
#pragma once

#include <algorithm>
#include <cmath>

#include <Eigen/Core>

#include "mms/core/error.hpp"
#include "mms/optim/problem.hpp"

namespace mms::control {

/// The time grid of one NMPC solve: prediction horizon T_p, command horizon T_c, command
/// frequency f_c (n_c = T_c f_c segments) and the integration rate (steps of 1 / f_int over T_p).
/// Defaults: the paper's section 5 (T_p = T_c = 1 s, 1 Hz commands, 40 Hz integration).
struct Horizon {
    double prediction_s = 1.0;   ///< T_p
    double command_s = 1.0;      ///< T_c <= T_p
    double command_hz = 1.0;     ///< f_c: n_c = T_c * f_c must be a whole number >= 1
    double integration_hz = 40.0; ///< T_p * f_int must be a whole number >= 1

    /// Whole-number test with a relative tolerance (1.0 * 40.0 must count as 40).
    static bool whole(double v) noexcept { return std::abs(v - std::round(v)) <= 1e-9 * std::max(1.0, v); }

    void validate() const
    {
        for (double v : {prediction_s, command_s, command_hz, integration_hz})
            MMS_CHECK(std::isfinite(v) && v > 0.0,
                      "Horizon: T_p, T_c, f_c and f_int must be positive and finite, got T_p ", prediction_s,
                      " s, T_c ", command_s, " s, f_c ", command_hz, " Hz, f_int ", integration_hz, " Hz");
        MMS_CHECK(command_s <= prediction_s * (1.0 + 1e-12), "Horizon: T_c = ", command_s,
                  " s must not exceed T_p = ", prediction_s, " s (eq. 15 holds the last command from T_c to T_p)");
        MMS_CHECK(whole(command_s * command_hz) && std::round(command_s * command_hz) >= 1.0,
                  "Horizon: n_c = T_c * f_c must be a whole number >= 1, got ", command_s * command_hz);
        MMS_CHECK(whole(prediction_s * integration_hz) && std::round(prediction_s * integration_hz) >= 1.0,
                  "Horizon: T_p * f_int must be a whole number of steps >= 1, got ", prediction_s * integration_hz);
        MMS_CHECK(prediction_s * integration_hz <= 100000.0, "Horizon: more than 1e5 integration steps (",
                  prediction_s * integration_hz, ")");
    }
    [[nodiscard]] int segments() const noexcept { return static_cast<int>(std::lround(command_s * command_hz)); }
    [[nodiscard]] int steps() const noexcept { return static_cast<int>(std::lround(prediction_s * integration_hz)); }
    [[nodiscard]] double dt() const noexcept { return 1.0 / integration_hz; }
    [[nodiscard]] double segment_s() const noexcept { return command_s / segments(); }
};

/// Box bounds of the commands (eq. 12) and of their slopes (eq. 16-17), one entry per control.
template <int NU>
struct CommandLimits {
    using Control = Eigen::Matrix<double, NU, 1>;
    Control lower, upper;             ///< eq. 12, e.g. +-0.5 rad surfaces, throttle 0..1
    Control slope_lower, slope_upper; ///< eq. 16-17 per second, e.g. +-1 rad/s, +-1 /s

    void validate() const
    {
        for (int i = 0; i < NU; ++i) {
            MMS_CHECK(std::isfinite(lower[i]) && std::isfinite(upper[i]) && lower[i] <= upper[i],
                      "CommandLimits: control ", i, " bounds [", lower[i], ", ", upper[i],
                      "] are not a finite interval");
            MMS_CHECK(std::isfinite(slope_lower[i]) && std::isfinite(slope_upper[i]) && slope_lower[i] <= 0.0 &&
                          slope_upper[i] >= 0.0,
                      "CommandLimits: control ", i, " slope bounds [", slope_lower[i], ", ", slope_upper[i],
                      "] must be finite and contain 0 (holding a command is always allowed)");
        }
    }
};

/// One command profile: u(tau) for tau >= 0 from the solve time. With knots
/// U_0 = clamp(u_now), U_k = clamp(U_{k-1} + A_k * dT) (dT = T_c / n_c), segment k is
/// u(tau) = clamp(U_{k-1} + A_k (tau - (k-1) dT)) — continuous at every join, inside the bounds,
/// and never steeper than A_k (clamped to eq. 16) — and u(tau) = U_{n_c} for tau >= T_c.
/// Decision layout: slope of control i in segment k at index k * NU + i.
template <int NU>
class CommandProfile {
public:
    using Control = Eigen::Matrix<double, NU, 1>;
    using Knots = Eigen::Matrix<double, NU, Eigen::Dynamic>;

    CommandProfile(const CommandLimits<NU>& limits, const Horizon& horizon) : limits_(limits), horizon_(horizon)
    {
        limits_.validate();
        horizon_.validate();
        ds_ = horizon_.segment_s();
        knots_.setZero(NU, horizon_.segments() + 1);
        slopes_.setZero(NU, horizon_.segments());
    }

    [[nodiscard]] int segments() const noexcept { return static_cast<int>(slopes_.cols()); }
    [[nodiscard]] Eigen::Index decision_dim() const noexcept { return Eigen::Index{NU} * segments(); }
    [[nodiscard]] const CommandLimits<NU>& limits() const noexcept { return limits_; }
    [[nodiscard]] const Horizon& horizon() const noexcept { return horizon_; }
    [[nodiscard]] const Knots& knots() const noexcept { return knots_; }
    [[nodiscard]] const Knots& slopes() const noexcept { return slopes_; }

    /// The slope box of the decision vector (eq. 16-17 repeated over the n_c segments).
    [[nodiscard]] optim::Bounds decision_bounds() const
    {
        Eigen::VectorXd lo(decision_dim()), hi(decision_dim());
        for (int k = 0; k < segments(); ++k) {
            lo.segment<NU>(Eigen::Index{k} * NU) = limits_.slope_lower;
            hi.segment<NU>(Eigen::Index{k} * NU) = limits_.slope_upper;
        }
        return optim::Bounds(lo, hi);
    }

    /// Builds the profile from the command applied now and a decision vector (any finite values:
    /// slopes beyond eq. 16 are clamped). No allocation.
    template <class Derived>
    void set(const Control& u_now, const Eigen::MatrixBase<Derived>& decision)
    {
        MMS_CHECK(decision.size() == decision_dim(), "CommandProfile: decision vector has ", decision.size(),
                  " entries, expected n_c * controls = ", decision_dim());
        MMS_CHECK(u_now.allFinite() && decision.allFinite(), "CommandProfile: non-finite command or slope");
        const double ds = ds_;
        knots_.col(0) = u_now.cwiseMax(limits_.lower).cwiseMin(limits_.upper);
        for (int k = 0; k < segments(); ++k) {
            for (int i = 0; i < NU; ++i) {
                const double a =
                    std::clamp(decision[Eigen::Index{k} * NU + i], limits_.slope_lower[i], limits_.slope_upper[i]);
                slopes_(i, k) = a;
                knots_(i, k + 1) = std::clamp(knots_(i, k) + a * ds, limits_.lower[i], limits_.upper[i]);
            }
        }
    }

    /// Holds u_now over the whole horizon (all slopes zero).
    void hold(const Control& u_now)
    {
        knots_.col(0) = u_now.cwiseMax(limits_.lower).cwiseMin(limits_.upper);
        for (int k = 0; k < segments(); ++k) {
            slopes_.col(k).setZero();
            knots_.col(k + 1) = knots_.col(0);
        }
    }

    /// Where a time falls on the profile's grid: before the first ramp (tau <= 0, or NaN), on
    /// segment k at s seconds into it, or held after T_c. It depends on the horizon alone, so
    /// the NMPC locates each integration step once for a whole block of candidates.
    struct Place {
        enum class Phase { start, ramp, held } phase = Phase::start;
        int k = 0;
        double s = 0.0;
    };
    [[nodiscard]] Place locate(double tau) const noexcept
    {
        if (!(tau > 0.0)) return {};
        if (tau >= horizon_.command_s) return {Place::Phase::held, segments(), 0.0};
        const int k = std::min(static_cast<int>(tau / ds_), segments() - 1);
        return {Place::Phase::ramp, k, tau - k * ds_};
    }

    /// u(tau), tau in seconds from the solve (tau < 0 is treated as 0; tau >= T_c holds, eq. 15).
    [[nodiscard]] Control at(double tau) const noexcept { return at(locate(tau)); }
    [[nodiscard]] Control at(const Place& p) const noexcept
    {
        if (p.phase != Place::Phase::ramp) return knots_.col(p.k);
        Control u;
        for (int i = 0; i < NU; ++i) u[i] = ramp(knots_(i, p.k), slopes_(i, p.k), p.s, i);
        return u;
    }

    /// Control i on a ramp from `knot` at `slope`, s seconds into the segment (eq. 12-clamped):
    /// at()'s arithmetic, shared with CommandProfileBlock so both give the same bits.
    [[nodiscard]] double ramp(double knot, double slope, double s, int i) const noexcept
    {
        return std::clamp(knot + slope * s, limits_.lower[i], limits_.upper[i]);
    }

    /// The segment slope (eq. 16-clamped) in force at tau (the first one before it); zero after T_c.
    [[nodiscard]] Control slope_at(double tau) const noexcept { return slope_at(locate(tau)); }
    [[nodiscard]] Control slope_at(const Place& p) const noexcept
    {
        if (p.phase == Place::Phase::held) return Control::Zero();
        return slopes_.col(p.k);
    }

private:
    CommandLimits<NU> limits_;
    Horizon horizon_;
    double ds_ = 0.0; ///< horizon_.segment_s(), kept: at() runs per candidate per step
    Knots knots_;
    Knots slopes_;
};

/// The command profiles of a block of candidates, one column each, for the NMPC's batch rollout:
/// set() builds candidate c's profile with CommandProfile::set (the same checks and knots), and
/// at() / slope_at() give every candidate's value at one Place (the block shares the time grid)
/// as CommandProfile::at / slope_at give it, bit for bit. Kept as two matrices (segment k of
/// candidate c at rows k * NU .. k * NU + NU - 1 of column c) so the per-step loop runs over the
/// block's columns instead of one out-of-line call per candidate and step.
template <int NU>
class CommandProfileBlock {
public:
    using Profile = CommandProfile<NU>;
    using Control = typename Profile::Control;
    using Block = Eigen::Matrix<double, NU, Eigen::Dynamic>;
    using Place = typename Profile::Place;

    CommandProfileBlock(const Profile& proto, Eigen::Index candidates) : proto_(proto)
    {
        MMS_CHECK(candidates >= 1, "CommandProfileBlock: candidates must be >= 1, got ", candidates);
        const Eigen::Index nc = proto_.segments();
        knots_.setZero(NU * (nc + 1), candidates);
        slopes_.setZero(NU * nc, candidates);
    }

    [[nodiscard]] Eigen::Index candidates() const noexcept { return knots_.cols(); }
    [[nodiscard]] const Profile& profile() const noexcept { return proto_; }

    /// Candidate c's profile from the command applied now and its decision vector (as
    /// CommandProfile::set; the last one set is left in profile()).
    template <class Derived>
    void set(Eigen::Index c, const Control& u_now, const Eigen::MatrixBase<Derived>& decision)
    {
        MMS_CHECK(c >= 0 && c < candidates(), "CommandProfileBlock: candidate ", c, " outside [0, ", candidates(), ")");
        proto_.set(u_now, decision);
        knots_.col(c) = proto_.knots().reshaped();
        slopes_.col(c) = proto_.slopes().reshaped();
    }

    /// Every candidate's command at p (CommandProfile::at) into out's columns (NU x candidates()).
    void at(const Place& p, Block& out) const noexcept
    {
        const Eigen::Index b = candidates(), row = Eigen::Index{p.k} * NU;
        if (p.phase != Place::Phase::ramp) {
            out = knots_.middleRows(row, NU);
            return;
        }
        for (Eigen::Index c = 0; c < b; ++c)
            for (int i = 0; i < NU; ++i) out(i, c) = proto_.ramp(knots_(row + i, c), slopes_(row + i, c), p.s, i);
    }

    /// Every candidate's slope at p (CommandProfile::slope_at) into out's columns.
    void slope_at(const Place& p, Block& out) const noexcept
    {
        if (p.phase == Place::Phase::held)
            out.setZero();
        else
            out = slopes_.middleRows(Eigen::Index{p.k} * NU, NU);
    }

private:
    Profile proto_; ///< the limits and horizon; set()'s working copy
    Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic> knots_, slopes_;
};

} // namespace mms::control
