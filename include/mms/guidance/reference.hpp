// mms/guidance/reference.hpp — the receding reference window of the NMPC (paper section 2, "for
// each time step a receding fraction of the reference path is extracted"): the planning::Path
// sampled by time along the path over the prediction horizon, re-synced to the closest point of
// the path when the aircraft falls behind or runs ahead. This is the ONE place where the planner's
// local frame (x north, y east, z up) becomes the aircraft's NED frame (ned_from_local).
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <vector>

#include "mms/core/angles.hpp"
#include "mms/core/error.hpp"
#include "mms/core/frames.hpp"
#include "mms/planning/path.hpp"

namespace mms::guidance {

/// The reference at one instant, in the aircraft's NED frame (course from north towards east,
/// climb angle positive up, airspeed). `path_t_s` is the time along the path it was sampled at.
struct ReferencePoint {
    double t_s = 0.0;       ///< loop (simulation) time
    double path_t_s = 0.0;  ///< time along the planning::Path
    Vec3 position_ned = Vec3::Zero();
    double course = 0.0;    ///< chi, rad
    double climb = 0.0;     ///< gamma, rad
    double airspeed = 0.0;  ///< V, m/s
    double course_rate = 0.0; ///< chi_dot, rad/s (the path's turn rate: a coordinated bank reference)
};

/// The window one NMPC solve tracks: points[k] at t0 + k * dt, k = 0..steps (steps + 1 points).
/// A supervisor (sense & avoid) may overwrite the points before the solve.
struct ReferenceWindow {
    std::vector<ReferencePoint> points;
    double dt = 0.0;
    [[nodiscard]] int steps() const noexcept { return static_cast<int>(points.size()) - 1; }
};

/// Converts one planner waypoint (local frame) to a reference point (NED).
inline ReferencePoint reference_from_waypoint(const planning::Waypoint& w, double t_s) noexcept
{
    ReferencePoint r;
    r.t_s = t_s;
    r.path_t_s = w.t_s;
    r.position_ned = ned_from_local(w.position);
    r.course = w.chi;
    r.climb = w.gamma;
    r.airspeed = w.speed;
    return r;
}

struct ReferenceSettings {
    /// Re-sync when the aircraft is farther than this from the timed reference point and the
    /// closest point of the path is nearer: the reference then jumps to the closest point's time
    /// (the aircraft fell behind or ran ahead). A plain cross-track offset moves the closest
    /// point little, so it does not drift the timing.
    double resync_distance_m = 40.0;
    /// Half-width of the search for the closest point around the current path time, s.
    double search_window_s = 60.0;

    void validate() const
    {
        require_positive(resync_distance_m, "ReferenceSettings: resync_distance_m");
        require_positive(search_window_s, "ReferenceSettings: search_window_s");
    }
};

/// Time-along-path reference for a planning::Path: path time = loop time + offset, the offset
/// changed only by re-syncs. Throws mms::Error on an empty path or one with fewer than 2 samples.
class PathReference {
public:
    explicit PathReference(const planning::Path& path, ReferenceSettings settings = {}, double start_path_t_s = 0.0)
        : path_(&path), settings_(settings), offset_(start_path_t_s)
    {
        settings_.validate();
        MMS_CHECK(!path.empty(), "PathReference: the reference path is empty");
        MMS_CHECK(path.dense().size() >= 2 && path.duration() > 0.0,
                  "PathReference: the reference path needs >= 2 samples and a positive duration, got ",
                  path.dense().size(), " samples over ", path.duration(), " s");
        require_finite(start_path_t_s, "PathReference: start path time");
    }

    [[nodiscard]] const planning::Path& path() const noexcept { return *path_; }
    [[nodiscard]] double path_time(double t) const noexcept { return t + offset_; }
    [[nodiscard]] double offset() const noexcept { return offset_; }
    [[nodiscard]] int resyncs() const noexcept { return resyncs_; }
    /// True once the path time at t has reached the end of the path.
    [[nodiscard]] bool finished(double t) const noexcept { return path_time(t) >= path_->duration(); }

    /// The reference at loop time t (no re-sync); the course rate by a central difference over
    /// +-course_rate_half_span_s.
    [[nodiscard]] ReferencePoint at(double t) const
    {
        const double tp = path_time(t);
        ReferencePoint r = reference_from_waypoint(path_->sample(tp), t);
        const double h = course_rate_half_span_s;
        r.course_rate = angle_diff(path_->sample(tp + h).chi, path_->sample(tp - h).chi) / (2.0 * h);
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
        const bool moved = maybe_resync(t, aircraft_ned);
        out.points.resize(static_cast<std::size_t>(steps) + 1);
        out.dt = dt;
        for (int k = 0; k <= steps; ++k) out.points[static_cast<std::size_t>(k)] = at(t + k * dt);
        return moved;
    }

    /// Forces the path time at t to the closest point of the path near the current path time
    /// (used by a supervisor after an avoidance manoeuvre).
    void resync(double t, const Vec3& aircraft_ned)
    {
        offset_ = closest_path_time(aircraft_ned, path_time(t), settings_.search_window_s) - t;
        ++resyncs_;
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

private:
    struct Closest {
        double t = 0.0, d2 = std::numeric_limits<double>::infinity();
    };
    static Vec3 ned_to_local(const Vec3& p) noexcept { return local_from_ned(p); }

    Closest closest(const Vec3& p, double around, double window) const
    {
        const auto& d = path_->dense();
        const double lo = around - window, hi = around + window;
        auto first = std::lower_bound(d.begin(), d.end(), lo, [](const planning::Waypoint& w, double v) { return w.t_s < v; });
        std::size_t i0 = static_cast<std::size_t>(std::max<std::ptrdiff_t>(first - d.begin() - 1, 0));
        Closest best;
        for (std::size_t i = i0; i + 1 < d.size() && d[i].t_s <= hi; ++i) {
            const Vec3 a = d[i].position, ab = d[i + 1].position - a;
            const double l2 = ab.squaredNorm();
            const double s = l2 > 0.0 ? std::clamp((p - a).dot(ab) / l2, 0.0, 1.0) : 0.0;
            const double d2 = (a + s * ab - p).squaredNorm();
            if (d2 < best.d2) best = {d[i].t_s + s * (d[i + 1].t_s - d[i].t_s), d2};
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
        offset_ = c.t - t;
        ++resyncs_;
        return true;
    }

    const planning::Path* path_;
    ReferenceSettings settings_;
    double offset_ = 0.0;
    int resyncs_ = 0;
};

} // namespace mms::guidance
