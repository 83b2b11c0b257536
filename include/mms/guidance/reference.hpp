// mms/guidance/reference.hpp — the receding reference window of the NMPC (paper section 2, "for
// each time step a receding fraction of the reference path is extracted"): the planning::Path
// sampled by time along the path over the prediction horizon, re-synced to the closest point of
// the path when the aircraft falls behind or runs ahead. This is the ONE place where the planner's
// local frame (x north, y east, z up) becomes the aircraft's NED frame (ned_from_local).
//
// The planner's times are ground times in the wind it planned with (still air by default; a
// wind-aware plan's waypoints carry their forecast wind, docs/planning.md). In another wind they cannot be
// kept: the reference is then re-timed by the ground speed the wind allows along the path at the
// planned airspeed (the wind triangle, ground_speed_in_wind) over the plan's ground speed, so it
// follows the aircraft's progress and a tailwind does not ask for a slower airspeed nor a
// headwind for a faster one; in the wind it was planned for, the plan's times stand.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <vector>

#include "mms/core/angles.hpp"
#include "mms/core/error.hpp"
#include "mms/control/reference_window.hpp"
#include "mms/core/frames.hpp"
#include "mms/planning/path.hpp"
#include "mms/planning/wind_field.hpp"

namespace mms::guidance {

// The reference types are control's (what a controller consumes); guidance fills them.
using control::ground_speed_of;
using control::ReferencePoint;
using control::ReferenceWindow;

/// Converts one planner waypoint (local frame) to a reference point (NED).
inline ReferencePoint reference_from_waypoint(const planning::Waypoint& w, double t_s) noexcept
{
    ReferencePoint r;
    r.t_s = t_s;
    r.path_t_s = w.t_s;
    r.position_ned = ned_from_local(w.position);
    r.course = w.chi;
    r.climb = w.gamma;
    r.airspeed = planning::airspeed(w);
    r.ground_speed = w.speed;
    return r;
}

struct ReferenceSettings {
    /// Re-sync when the aircraft is farther than this from the timed reference point and the
    /// closest point of the path is nearer: the reference then jumps to the closest point's time
    /// (the aircraft fell behind or ran ahead). A plain cross-track offset moves the closest
    /// point little, so it does not drift the timing. 4 m (0.2 s at the Aerosonde's 20 m/s): in
    /// turbulence the gusts move the aircraft along the path by more than the wind triangle's
    /// re-timing predicts, and a reference left 20-40 m behind on a turn asks for the turn where
    /// the aircraft has already been. tracking_task in 5 m/s + light MIL-F-8785C from 90 deg:
    /// 1.94 m RMS to the path at 40 m, 1.01 at 10, 0.90 at 4, 0.87 at 2 (docs/wind_matrix.md);
    /// steady wind and calm air are unchanged at 4 m (0.41 m at 8 m/s from 225 deg).
    double resync_distance_m = 4.0;
    /// Half-width of the search for the closest point around the current path time, s.
    double search_window_s = 60.0;
    /// Re-time the reference from the ground speed in the wind given by set_wind() (false: the
    /// path's still-air times, as the paper's).
    bool retime_in_wind = true;

    void validate() const
    {
        require_positive(resync_distance_m, "ReferenceSettings: resync_distance_m");
        require_positive(search_window_s, "ReferenceSettings: search_window_s");
    }
};

/// The ground speed along the unit direction `d` (NED) of an aircraft flying at `airspeed` in the
/// air mass moving at `wind_ned`: the positive root of |g d - w| = airspeed, never below 10 % of
/// the airspeed (a wind the aircraft cannot make headway against keeps a slow reference).
inline double ground_speed_in_wind(const Vec3& d, double airspeed, const Vec3& wind_ned) noexcept
{
    const double g = planning::ground_speed_along(d, airspeed, wind_ned);
    return g > 0.1 * airspeed ? g : 0.1 * airspeed; // NaN (no root) compares false: the floor
}

/// The unit direction (NED) of a course chi and climb angle gamma.
inline Vec3 direction_ned(double chi, double gamma) noexcept
{
    return {std::cos(gamma) * std::cos(chi), std::cos(gamma) * std::sin(chi), -std::sin(gamma)};
}

/// Time-along-path reference for a planning::Path. Path time advances at the rate
/// ground speed / planned ground speed (1 in the wind planned for): it is integrated from an anchor (t_a, path time
/// at t_a) that fill() moves to each solve, and re-syncs move the anchor to the closest point.
/// Throws mms::Error on an empty path or one with fewer than 2 samples.
class PathReference {
public:
    explicit PathReference(const planning::Path& path, ReferenceSettings settings = {}, double start_path_t_s = 0.0)
        : path_(&path), settings_(settings), anchor_path_t_(start_path_t_s)
    {
        settings_.validate();
        MMS_CHECK(!path.empty(), "PathReference: the reference path is empty");
        MMS_CHECK(path.dense().size() >= 2 && path.duration() > 0.0,
                  "PathReference: the reference path needs >= 2 samples and a positive duration, got ",
                  path.dense().size(), " samples over ", path.duration(), " s");
        require_finite(start_path_t_s, "PathReference: start path time");
        path_calm_ = std::all_of(path.dense().begin(), path.dense().end(),
                                 [](const planning::Waypoint& w) { return w.wind.isZero(0.0); });
    }

    [[nodiscard]] const planning::Path& path() const noexcept { return *path_; }

    /// From loop time t on, follows `path` (which must outlive this reference) from its path time
    /// `path_t_s`: a re-planned path (mission/replanning.hpp) takes over. The wind, the settings
    /// and the re-sync count carry over. Throws mms::Error as the constructor on a short path.
    void switch_path(const planning::Path& path, double t, double path_t_s = 0.0)
    {
        MMS_CHECK(!path.empty() && path.dense().size() >= 2 && path.duration() > 0.0,
                  "PathReference::switch_path: the new path needs >= 2 samples and a positive duration");
        MMS_CHECK(std::isfinite(t) && std::isfinite(path_t_s), "PathReference::switch_path: non-finite time");
        path_ = &path;
        path_calm_ = std::all_of(path.dense().begin(), path.dense().end(),
                                 [](const planning::Waypoint& w) { return w.wind.isZero(0.0); });
        set_anchor(t, path_t_s);
    }
    /// Path time at loop time t: exact at the anchor and along the last window; elsewhere
    /// extrapolated at the anchor's rate.
    [[nodiscard]] double path_time(double t) const noexcept
    {
        return still_air() ? t + (anchor_path_t_ - anchor_t_) : anchor_path_t_ + (t - anchor_t_) * rate(anchor_path_t_);
    }
    /// Path time minus loop time at the anchor, s (the re-syncs' and the wind's accumulated shift).
    [[nodiscard]] double offset() const noexcept { return anchor_path_t_ - anchor_t_; }
    /// From loop time t on, the reference is re-timed in this wind (NED, m/s; ignored unless
    /// settings.retime_in_wind). The path time up to t keeps the wind it was timed in.
    void set_wind(double t, const Vec3& wind_ned)
    {
        MMS_CHECK(wind_ned.allFinite() && std::isfinite(t), "PathReference::set_wind: non-finite wind or time");
        const Vec3 w = settings_.retime_in_wind ? wind_ned : Vec3::Zero();
        if (w == wind_ned_) return;
        if (still_air())
            set_anchor(t, path_time(t));
        else
            advance_anchor(t);
        wind_ned_ = w;
    }
    [[nodiscard]] const Vec3& wind() const noexcept { return wind_ned_; }
    /// d(path time)/d(loop time) at path time tp: the ground speed the wind allows at the planned
    /// airspeed over the planned ground speed.
    [[nodiscard]] double rate(double tp) const noexcept
    {
        if (still_air()) return 1.0;
        const planning::Waypoint w = path_->sample(tp);
        if (!(w.speed > 0.0)) return 1.0;
        return ground_speed_in_wind(ned_from_local(direction_ned_local(w)), planning::airspeed(w), wind_ned_) / w.speed;
    }
    [[nodiscard]] int resyncs() const noexcept { return resyncs_; }
    /// True once the path time at t has reached the end of the path.
    [[nodiscard]] bool finished(double t) const noexcept { return path_time(t) >= path_->duration(); }

    /// The reference at loop time t (no re-sync); the course rate by a central difference over
    /// +-course_rate_half_span_s.
    [[nodiscard]] ReferencePoint at(double t) const { return at_path_time(t, path_time(t)); }

    /// The reference at loop time t sampled at path time tp; its course rate is per loop second.
    [[nodiscard]] ReferencePoint at_path_time(double t, double tp) const
    {
        ReferencePoint r = reference_from_waypoint(path_->sample(tp), t);
        const double h = course_rate_half_span_s;
        const double k = rate(tp);
        r.course_rate = angle_diff(path_->sample(tp + h).chi, path_->sample(tp - h).chi) / (2.0 * h) * k;
        r.ground_speed *= k;
        return r;
    }

    /// Half-span of the course-rate difference: 1 s spans a few dense samples of a KA* path.
    static constexpr double course_rate_half_span_s = 1.0;

    /// Re-syncs on the aircraft's position (NED) if needed (see ReferenceSettings), then fills
    /// `out` with steps + 1 points from t at dt. Returns true when it re-synced. `out.points`
    /// is resized only when its size changes (no allocation per solve).
    bool fill(double t, const Vec3& aircraft_ned, int steps, double dt, ReferenceWindow& out)
    {
        MMS_CHECK(steps >= 1 && std::isfinite(dt) && dt > 0.0, "PathReference::fill: need steps >= 1 and dt > 0, got ",
                  steps, " steps of ", dt, " s");
        MMS_CHECK(aircraft_ned.allFinite() && std::isfinite(t), "PathReference::fill: non-finite time or position");
        advance_anchor(t);
        const bool moved = maybe_resync(t, aircraft_ned);
        out.points.resize(static_cast<std::size_t>(steps) + 1);
        out.dt = dt;
        if (still_air()) {
            for (int k = 0; k <= steps; ++k) out.points[static_cast<std::size_t>(k)] = at(t + k * dt);
        } else {
            double tp = anchor_path_t_;
            for (int k = 0; k <= steps; ++k) {
                out.points[static_cast<std::size_t>(k)] = at_path_time(t + k * dt, tp);
                tp += rate(tp) * dt;
            }
        }
        step_dt_ = dt;
        return moved;
    }

    /// Forces the path time at t to the closest point of the path near the current path time
    /// (used by a supervisor after an avoidance manoeuvre).
    void resync(double t, const Vec3& aircraft_ned)
    {
        advance_anchor(t);
        set_anchor(t, resync_path_time(t, aircraft_ned));
        ++resyncs_;
    }

    /// The path time resync(t, aircraft_ned) would set, without setting it (a supervisor predicting
    /// the rejoin it would start).
    [[nodiscard]] double resync_path_time(double t, const Vec3& aircraft_ned) const
    {
        return closest_path_time(aircraft_ned, path_time(t), settings_.search_window_s);
    }

    /// Time along the path of the point closest to `p_ned` among the dense segments whose time
    /// lies within +-window of `around` (window = +inf: the whole path).
    [[nodiscard]] double closest_path_time(const Vec3& p_ned, double around, double window) const
    {
        return closest(ned_to_local(p_ned), around, window).t;
    }

    /// Distance from `p_ned` to the path (closest point over the whole path), m.
    [[nodiscard]] double distance_to_path(const Vec3& p_ned) const
    {
        return std::sqrt(closest(ned_to_local(p_ned), 0.0, std::numeric_limits<double>::infinity()).d2);
    }

    /// Distance from `p_ned` to the path near path time `around` (within the search window), m.
    [[nodiscard]] double distance_near(const Vec3& p_ned, double around) const
    {
        return std::sqrt(closest(ned_to_local(p_ned), around, settings_.search_window_s).d2);
    }

    /// Where the path leads from its point closest to `p_ned` (searched near path time `around`):
    /// `out[k]` (NED) k * dt later at the re-timed pace, k = 0..steps, not past the path's end. The
    /// aircraft's intent: where it goes if it tracks the path, or rejoins it there and tracks it.
    void ahead_from_closest(const Vec3& p_ned, double around, double dt, int steps, std::vector<Vec3>& out) const
    {
        MMS_CHECK(steps >= 1 && std::isfinite(dt) && dt > 0.0, "PathReference::ahead_from_closest: steps ", steps,
                  " and dt ", dt, " s (need >= 1 and > 0)");
        double tp = closest(ned_to_local(p_ned), around, settings_.search_window_s).t;
        out.resize(static_cast<std::size_t>(steps) + 1);
        for (auto& q : out) {
            q = ned_from_local(path_->sample(std::min(tp, path_->duration())).position);
            tp += rate(tp) * dt;
        }
    }

    /// `p_ned` minus the closest point of the path near path time `around`, in the local frame
    /// (x north, y east, z up): its horizontal and vertical parts are the corridor's measures.
    /// Past either end the path is taken on along its end's direction: an aircraft ahead of its
    /// re-timed reference when that reaches the end is offset only across and vertically (as
    /// anywhere along the path), not by its lead. Measured before (the default mission, light
    /// turbulence, 5 m/s from 135 deg): 0.2 m across, then 10, 21, 31, 41, 49 m in the last 2 s,
    /// a corridor_violation that was the aircraft's lead past the goal.
    [[nodiscard]] Vec3 offset_near(const Vec3& p_ned, double around) const
    {
        const Vec3 p = ned_to_local(p_ned);
        const Closest c = closest(p, around, settings_.search_window_s);
        Vec3 e = p - c.point;
        const auto& d = path_->dense();
        if (c.t >= d.back().t_s) {
            const Vec3 u = direction_ned_local(d.back());
            e -= std::max(0.0, e.dot(u)) * u;
        } else if (c.t <= d.front().t_s) {
            const Vec3 u = direction_ned_local(d.front());
            e -= std::min(0.0, e.dot(u)) * u;
        }
        return e;
    }

private:
    struct Closest {
        double t = 0.0, d2 = std::numeric_limits<double>::infinity();
        Vec3 point = Vec3::Zero();
    };

    /// The path's own clock: no wind to re-time in (or re-timing off), and a still-air plan.
    [[nodiscard]] bool still_air() const noexcept
    {
        return wind_ned_.isZero(0.0) && (path_calm_ || !settings_.retime_in_wind);
    }

    static Vec3 direction_ned_local(const planning::Waypoint& w) noexcept
    {
        // The local frame's direction of (chi, gamma), to be mapped to NED by ned_from_local.
        return local_from_ned(direction_ned(w.chi, w.gamma));
    }

    void set_anchor(double t, double tp) noexcept
    {
        anchor_t_ = t;
        anchor_path_t_ = tp;
    }

    /// Moves the anchor to loop time t by the window's own recurrence (steps of the last window's
    /// dt), so a solve on the last window's grid starts where that window said it would.
    void advance_anchor(double t) noexcept
    {
        if (still_air()) return; // path time = t + offset, exactly as the paper's clock
        if (step_dt_ <= 0.0 || t - anchor_t_ > 1e5 * step_dt_) {
            set_anchor(t, path_time(t));
            return;
        }
        double ta = anchor_t_, tp = anchor_path_t_;
        while (ta + 0.5 * step_dt_ < t) {
            tp += rate(tp) * step_dt_;
            ta += step_dt_;
        }
        set_anchor(t, tp + (t - ta) * rate(tp));
    }
    static Vec3 ned_to_local(const Vec3& p) noexcept { return local_from_ned(p); }

    Closest closest(const Vec3& p, double around, double window) const
    {
        const auto& d = path_->dense();
        const double lo = around - window, hi = around + window;
        auto first =
            std::lower_bound(d.begin(), d.end(), lo, [](const planning::Waypoint& w, double v) { return w.t_s < v; });
        std::size_t i0 = static_cast<std::size_t>(std::max<std::ptrdiff_t>(first - d.begin() - 1, 0));
        Closest best;
        for (std::size_t i = i0; i + 1 < d.size() && d[i].t_s <= hi; ++i) {
            const Vec3 a = d[i].position, ab = d[i + 1].position - a;
            const double l2 = ab.squaredNorm();
            const double s = l2 > 0.0 ? std::clamp((p - a).dot(ab) / l2, 0.0, 1.0) : 0.0;
            const double d2 = (a + s * ab - p).squaredNorm();
            if (d2 < best.d2) best = {d[i].t_s + s * (d[i + 1].t_s - d[i].t_s), d2, a + s * ab};
        }
        return best;
    }

    bool maybe_resync(double t, const Vec3& aircraft_ned)
    {
        const Vec3 ref = ned_from_local(path_->sample(path_time(t)).position);
        const double d_ref = (ref - aircraft_ned).norm();
        if (d_ref <= settings_.resync_distance_m) return false;
        const Closest c = closest(ned_to_local(aircraft_ned), path_time(t), settings_.search_window_s);
        // Only re-time when the closest point is markedly nearer than the timed one.
        if (!(std::sqrt(c.d2) < 0.5 * d_ref)) return false;
        set_anchor(t, c.t);
        ++resyncs_;
        return true;
    }

    const planning::Path* path_;
    ReferenceSettings settings_;
    double anchor_t_ = 0.0, anchor_path_t_ = 0.0;
    double step_dt_ = 0.0;
    Vec3 wind_ned_ = Vec3::Zero();
    bool path_calm_ = true; ///< every sample planned in still air
    int resyncs_ = 0;
};

} // namespace mms::guidance
