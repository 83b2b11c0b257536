// mms/sensing/camera_measurement.hpp — what a real camera gives of an obstacle the geometry lets
// it see (sensing/detection.hpp's observe): frames at the camera's frame rate, each one a detection
// or a miss, and a detected obstacle's bearing with noise. The paper's camera is noise-free and
// sees every frame; this is the sensor the bearings-only tracker (sensing/bearings_only_tracker.hpp)
// is fed with.
//
// The model (stated, every number configurable in CameraSettings):
//  - frames at frame_rate_hz (default 10 Hz); a whole frame is lost with frame_drop_probability;
//  - in a frame that arrives, an obstacle the geometry lets the camera see is detected with
//        p_d(R) = p_max / (1 + exp((R - range_50_m) / range_width_m)),
//    R the range to its surface [m]: a logistic fall-off, p_d ~ p_max up close, 1/2 p_max at
//    range_50_m (default 1600 m, so ~0.06 at the paper's 2 km limit with width 150 m);
//  - a detected obstacle's line of sight is the true one rotated by two independent Gaussian angles
//    of bearing_sigma_rad (default 3 mrad: a centroid of ~1 pixel of a 1.7 mrad-IFOV camera with
//    the attitude's error folded in) about two axes normal to it: isotropic on the sphere, no
//    singularity at the poles (the feature's zeta is undefined there, the unit vector is not);
//  - and its angular size (the looming cue): the angular radius asin(radius / range) of its disc,
//    plus a Gaussian error of size_sigma_rad (default 1 mrad: the disc's edges to about half a
//    pixel of a 1.7 mrad-IFOV camera), cut to [0, pi/2]. A camera measures it in every frame; with
//    the obstacle's physical size it gives the range, and it grows on a constant bearing, where
//    the bearings alone leave the range unobservable.
// Determinism: the draws of frame k for obstacle `id` come only from Rng::stream of (seed, id, k),
// so the result never depends on the order or the number of calls (nor on threads).
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <utility>

#include <Eigen/Core>

#include "mms/core/error.hpp"
#include "mms/core/frames.hpp"
#include "mms/core/random.hpp"
#include "mms/sensing/detection.hpp"
#include "mms/sensing/spherical_camera.hpp"

namespace mms::sensing {

/// The camera as a real sensor: frame rate, detection probability by range, bearing noise.
struct CameraSettings {
    double frame_rate_hz = 10.0;
    double bearing_sigma_rad = 3e-3; ///< per axis normal to the line of sight
    double p_max = 0.99;             ///< detection probability up close
    double range_50_m = 1600.0;      ///< range (to the surface) of half p_max
    double range_width_m = 150.0;    ///< the logistic's width
    double frame_drop_probability = 0.02;
    double size_sigma_rad = 1e-3; ///< error of the measured angular radius (the looming cue)

    void validate() const
    {
        MMS_CHECK(std::isfinite(frame_rate_hz) && frame_rate_hz > 0.0 && frame_rate_hz <= 1000.0,
                  "camera frame_rate_hz must be in (0, 1000], got ", frame_rate_hz);
        MMS_CHECK(std::isfinite(bearing_sigma_rad) && bearing_sigma_rad >= 0.0 && bearing_sigma_rad <= 0.5,
                  "camera bearing_sigma_rad must be in [0, 0.5] rad, got ", bearing_sigma_rad);
        MMS_CHECK(p_max >= 0.0 && p_max <= 1.0, "camera p_max must be a probability in [0, 1], got ", p_max);
        MMS_CHECK(frame_drop_probability >= 0.0 && frame_drop_probability <= 1.0,
                  "camera frame_drop_probability must be a probability in [0, 1], got ", frame_drop_probability);
        MMS_CHECK(std::isfinite(size_sigma_rad) && size_sigma_rad >= 0.0 && size_sigma_rad <= 0.5,
                  "camera size_sigma_rad must be in [0, 0.5] rad, got ", size_sigma_rad);
        require_positive(range_50_m, "camera range_50_m");
        require_positive(range_width_m, "camera range_width_m");
    }

    /// p_d at range R to the surface (the header's logistic); p_max inside the surface.
    [[nodiscard]] double detection_probability(double range_m) const
    {
        require_finite(range_m, "camera detection range [m]");
        return p_max / (1.0 + std::exp((std::max(range_m, 0.0) - range_50_m) / range_width_m));
    }
};

/// One frame's outcome for one obstacle.
struct BearingMeasurement {
    double t_s = 0.0;
    bool detected = false;
    Vec3 unit_ned = Vec3::UnitX(); ///< the measured line of sight (NED), unit; valid when detected
    Feature feature{};             ///< the same in the camera's features (body axes)
    double angular_radius_rad = 0.0; ///< the measured angular radius of its disc (>= 0); valid when detected
};

/// The true angular radius [rad] of a sphere of `radius_m` whose centre is `range_m` away (pi/2
/// from inside it). Throws mms::Error on a negative or non-finite size or range.
inline double angular_radius(double radius_m, double range_m)
{
    MMS_CHECK(std::isfinite(radius_m) && radius_m >= 0.0, "angular size: radius must be finite and >= 0 m, got ",
              radius_m);
    MMS_CHECK(std::isfinite(range_m) && range_m > 0.0, "angular size: range must be finite and > 0 m, got ", range_m);
    return radius_m >= range_m ? 0.5 * pi : std::asin(radius_m / range_m);
}

/// The frame index of time t at the camera's rate (frame k is taken at k / frame_rate_hz).
inline std::int64_t frame_index(double t_s, const CameraSettings& c)
{
    require_finite(t_s, "camera frame time [s]");
    return static_cast<std::int64_t>(std::floor(t_s * c.frame_rate_hz + 1e-9));
}

/// Two unit vectors normal to u and to each other (any u, unit).
inline std::pair<Vec3, Vec3> tangent_basis(const Vec3& u) noexcept
{
    // The axis least aligned with u gives a well-conditioned cross product.
    const Vec3 a = std::abs(u.x()) < 0.6 ? Vec3::UnitX() : (std::abs(u.y()) < 0.6 ? Vec3::UnitY() : Vec3::UnitZ());
    const Vec3 e1 = u.cross(a).normalized();
    return {e1, u.cross(e1)};
}

/// Frame `frame` of the camera for one obstacle: `d` is the geometry's verdict and truth (observe()),
/// `own` the aircraft that took it. Throws mms::Error on bad settings or a NaN in the input.
inline BearingMeasurement measure_bearing(const Detection& d, const OwnShip& own, std::int64_t frame,
                                          const CameraSettings& c, std::uint64_t seed)
{
    c.validate();
    own.validate();
    detail::require_finite_vec(d.true_relative_ned, "camera: obstacle relative position");
    MMS_CHECK(frame >= 0, "camera frame index must be >= 0, got ", frame);
    const double range = d.true_relative_ned.norm();
    MMS_CHECK(range > 0.0, "camera: obstacle ", d.obstacle_id, " at the camera centre (range 0) has no bearing");
    BearingMeasurement m;
    m.t_s = static_cast<double>(frame) / c.frame_rate_hz;
    if (!d.detected()) return m;
    // (seed, id) picks the obstacle's stream family, the frame its member: order-free draws.
    Rng rng = Rng::stream(Rng::stream(seed, static_cast<std::uint64_t>(d.obstacle_id) + 1)(),
                          static_cast<std::uint64_t>(frame));
    if (rng.uniform() < c.frame_drop_probability) return m;
    if (!(rng.uniform() < c.detection_probability(d.true_separation_m))) return m;
    const Vec3 u = d.true_relative_ned / range;
    const auto [e1, e2] = tangent_basis(u);
    const double a = c.bearing_sigma_rad * rng.normal(), b = c.bearing_sigma_rad * rng.normal();
    m.unit_ned = (u + a * e1 + b * e2).normalized();
    // Drawn after the bearing's: the bearing noise of a seed is the same with or without it.
    const double radius = std::max(0.0, range - d.true_separation_m);
    // Cut to [0, pi/2]: a disc is never negative, nor more than the half sphere (the camera inside
    // the obstacle, at the step that ends the flight as a collision).
    m.angular_radius_rad = std::clamp(angular_radius(radius, range) + c.size_sigma_rad * rng.normal(), 0.0, 0.5 * pi);
    m.detected = true;
    m.feature = project(own.ned_from_body_matrix().transpose() * m.unit_ned);
    return m;
}

} // namespace mms::sensing
