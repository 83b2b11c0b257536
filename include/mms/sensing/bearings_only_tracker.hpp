// mms/sensing/bearings_only_tracker.hpp — the intruder's relative position and velocity from the
// camera's noisy lines of sight over time (bearings-only tracking), with its covariance: what the
// NMPC's feature prediction and the mode logic use when the range source is `tracked`
// (sensing/detection.hpp, RangeSource::tracked).
//
// Why this filter: one image gives no range, and a single Cartesian EKF started at one guessed
// range diverges or collapses its covariance when the guess is far off (the known failure of
// bearings-only EKFs). The range-parametrised EKF (Peach 1995, "Bearings-only tracking using a set
// of range-parameterised extended Kalman filters", IEE Proc. Control Theory Appl. 142(1)) runs a
// bank of Cartesian EKFs, each started on one interval of the range prior, and weights them by
// their measurement likelihood: each EKF stays near its linearisation point, the bank carries the
// range uncertainty, and it is the known-robust Cartesian choice next to the modified polar /
// spherical coordinates (Aidala & Hammel 1983; Stallard 1991), which need their own motion model.
// A UKF would not remove the multimodality of the range prior; the bank does.
//
// State of every EKF (NED, metres, m/s): x = (p, v), p the intruder's centre minus the own CG,
// v the intruder's INERTIAL velocity. Motion: the intruder at nearly constant velocity (white
// acceleration of spectral density acceleration_psd [m^2/s^3]), the own ship's displacement a known
// input: p(t + dt) = p(t) + v dt - (own(t + dt) - own(t)). Own-ship manoeuvres make the range
// observable; at constant own velocity against a constant-velocity intruder the bearings fit a
// whole family of ranges and the range stays as uncertain as the prior (the covariance says so).
// Measurement: the unit line of sight u_m (NED). Residual z = (e1 . u_m, e2 . u_m) with e1, e2 the
// tangent basis of the predicted line of sight (predicted z = 0), H = (e1^T, e2^T) / |p| on p:
// singularity-free on the whole sphere (no azimuth wrap, no pole), noise bearing_sigma_rad per axis.
// Prior at the first detection: the range interval [min_range_m, max_range_m] cut into `filters`
// geometric intervals; each EKF is the moment-matched uniform on its interval (midpoint, width /
// sqrt(12) along the line of sight, the bearing noise across), all weights equal (a log-uniform,
// scale-free range prior: weights proportional to the intervals' widths, a prior uniform in range,
// pulled the straight-flight estimate to the far end, 1254 m for 600 m); the velocity 0 with
// velocity_sigma_h_mps / velocity_sigma_v_mps. Measured (the test's crossing intruder, 3 mrad at
// 10 Hz): with a +-45 deg weave the range is within 5 % after 60 s (1-sigma ~5 %); flying straight
// the 1-sigma stays above 40 % of the range and the estimate within ~1.5 sigma of the truth.
// The looming cue (update_size): the measured angular radius alpha of an obstacle of known physical
// radius a, h(p) = asin(a / |p|), H = -a / (|p|^2 sqrt(1 - a^2 / |p|^2)) u^T on p, noise
// size_sigma_rad: the range a camera measures in every frame, also on a constant bearing, where the
// bearings alone leave it unobservable (above). Its rate is the time to contact whatever the size
// (alpha / alpha-dot = -R / R-dot); here the size is taken as known (the obstacle's radius, as the
// passing distance already assumes), and a size error is a range error of the same fraction.
// Complexity: `filters` 6x6 EKFs per frame (bench/bench_sensing.cpp: TrackerStep).
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Eigenvalues>
#include <Eigen/LU>

#include "mms/core/angles.hpp"
#include "mms/core/error.hpp"
#include "mms/core/frames.hpp"
#include "mms/sensing/camera_measurement.hpp"
#include "mms/sensing/spherical_camera.hpp"

namespace mms::sensing {

struct TrackerSettings {
    int filters = 6;                      ///< range hypotheses of the bank
    double min_range_m = 100.0, max_range_m = 3000.0; ///< the range prior at the first detection
    double velocity_sigma_h_mps = 30.0;   ///< intruder velocity prior (mean 0), per horizontal axis
    double velocity_sigma_v_mps = 10.0;   ///< and vertical
    double acceleration_psd = 0.1;        ///< white acceleration [m^2/s^3]: nearly constant velocity
    double bearing_sigma_rad = 3e-3;      ///< as the camera's (CameraSettings::bearing_sigma_rad)
    double size_sigma_rad = 1e-3;         ///< as the camera's (CameraSettings::size_sigma_rad)
    double prune_weight = 1e-6;           ///< a hypothesis below this weight is dropped
    /// Each update's likelihood enters the weights to this power (1: Bayes' rule as it stands).
    /// Why below 1: frames at 10 Hz are not independent evidence about the range (each EKF's
    /// linearisation error repeats frame after frame), and with 1 the weights collapse onto one
    /// hypothesis where the range is unobservable: measured on a straight own ship against a
    /// crossing intruder (tests/sensing/bearings_only_tracker.test.cpp), 1254 m estimated for a
    /// true 600 m with a 1-sigma of 105 m. 0.1: one frame in ten counts, one a second at 10 Hz.
    double weight_exponent = 0.1;
    /// The same power for the angular size's likelihood (update_size). 1: the size's error is drawn
    /// afresh in each frame, and it is what rules out the bank's nearest hypotheses at a first
    /// detection: a 5 m sphere seen at 1.9 km measures 2.6 +- 1 mrad, where the hypotheses started
    /// at 243 and 430 m predict 20.6 and 11.6 mrad (5 and 4 of their innovation sigmas). At 0.1 (the
    /// bearings' power) the first frame left both credible (weights 0.07 and 0.11), moved outwards
    /// to 440 and 690 m by their EKF updates rather than down-weighted; at 1 the first is pruned
    /// (< 1e-6) and the second weighs 4e-5 (tests/sensing/bearings_only_tracker.test.cpp). Closing faster, such a
    /// hypothesis put the collision 4.6 s away: the aircraft turned 63 deg at once and, later, met
    /// the valley floor (campaign --encounters, mission 36 with the tracked source). The bank does
    /// not collapse onto a wrong range as it did on the bearings: the size makes the range observable.
    double size_weight_exponent = 1.0;

    void validate() const
    {
        MMS_CHECK(filters >= 1 && filters <= 64, "tracker filters must be in [1, 64], got ", filters);
        require_positive(min_range_m, "tracker min_range_m");
        MMS_CHECK(std::isfinite(max_range_m) && max_range_m > min_range_m,
                  "tracker max_range_m must be finite and > min_range_m, got ", max_range_m);
        require_positive(velocity_sigma_h_mps, "tracker velocity_sigma_h_mps");
        require_positive(velocity_sigma_v_mps, "tracker velocity_sigma_v_mps");
        MMS_CHECK(std::isfinite(acceleration_psd) && acceleration_psd >= 0.0,
                  "tracker acceleration_psd must be finite and >= 0, got ", acceleration_psd);
        require_positive(bearing_sigma_rad, "tracker bearing_sigma_rad");
        require_positive(size_sigma_rad, "tracker size_sigma_rad");
        MMS_CHECK(prune_weight >= 0.0 && prune_weight < 1.0, "tracker prune_weight must be in [0, 1), got ",
                  prune_weight);
        MMS_CHECK(weight_exponent > 0.0 && weight_exponent <= 1.0, "tracker weight_exponent must be in (0, 1], got ",
                  weight_exponent);
        MMS_CHECK(size_weight_exponent > 0.0 && size_weight_exponent <= 1.0,
                  "tracker size_weight_exponent must be in (0, 1], got ", size_weight_exponent);
    }
};

/// The bank's moment-matched estimate (a Gaussian mixture reduced to one Gaussian).
struct TrackEstimate {
    double t_s = 0.0;
    Vec3 relative_ned = Vec3::Zero();  ///< intruder centre minus own CG
    Vec3 velocity_ned = Vec3::Zero();  ///< intruder's inertial velocity
    Eigen::Matrix<double, 6, 6> covariance = Eigen::Matrix<double, 6, 6>::Zero(); ///< of (p, v)
    double range_m = 0.0;
    double range_sigma_m = 0.0;        ///< standard deviation along the line of sight
    double velocity_sigma_mps = 0.0;   ///< the velocity's standard deviation in its worst direction
    int hypotheses = 0;                ///< EKFs left in the bank
};

/// One EKF of the bank: its weight, mean, and the covariance of its velocity (how far the
/// velocity along the line of sight, which the bearings do not see, may be from the mean).
struct TrackHypothesis {
    double weight = 0.0;
    Vec3 relative_ned = Vec3::Zero();
    Vec3 velocity_ned = Vec3::Zero();
    Eigen::Matrix3d velocity_covariance = Eigen::Matrix3d::Zero();
};

class BearingsOnlyTracker {
public:
    using Vec6 = Eigen::Matrix<double, 6, 1>;
    using Mat6 = Eigen::Matrix<double, 6, 6>;

    explicit BearingsOnlyTracker(TrackerSettings s = {}) : s_(s) { s_.validate(); }

    [[nodiscard]] bool initialised() const noexcept { return !bank_.empty(); }
    [[nodiscard]] double time_s() const noexcept { return t_; }
    [[nodiscard]] const TrackerSettings& settings() const noexcept { return s_; }

    /// Starts the bank from the first detection: line of sight `unit_ned` at t, own CG there.
    void initialise(double t_s, const Vec3& unit_ned, const Vec3& own_position_ned)
    {
        require_finite(t_s, "tracker time [s]");
        detail::require_finite_vec(own_position_ned, "tracker own-ship position");
        const Vec3 u = checked_unit(unit_ned);
        bank_.clear();
        const double rho = std::pow(s_.max_range_m / s_.min_range_m, 1.0 / s_.filters);
        const auto [e1, e2] = tangent_basis(u);
        for (int i = 0; i < s_.filters; ++i) {
            const double lo = s_.min_range_m * std::pow(rho, i), hi = lo * rho;
            const double r = 0.5 * (lo + hi), sr = (hi - lo) / std::sqrt(12.0);
            const double across = r * s_.bearing_sigma_rad;
            Hypothesis h;
            h.x.setZero();
            h.x.head<3>() = r * u;
            h.P.setZero();
            h.P.topLeftCorner<3, 3>() =
                sr * sr * u * u.transpose() + across * across * (e1 * e1.transpose() + e2 * e2.transpose());
            h.P.bottomRightCorner<3, 3>().diagonal() << s_.velocity_sigma_h_mps * s_.velocity_sigma_h_mps,
                s_.velocity_sigma_h_mps * s_.velocity_sigma_h_mps, s_.velocity_sigma_v_mps * s_.velocity_sigma_v_mps;
            h.log_w = 0.0; // equal weights: a log-uniform range prior
            bank_.push_back(h);
        }
        normalise();
        t_ = t_s;
        own_ = own_position_ned;
    }

    /// Moves every EKF to time t (not before the last), the own CG now at own_position_ned.
    void predict(double t_s, const Vec3& own_position_ned)
    {
        require_initialised();
        require_finite(t_s, "tracker time [s]");
        detail::require_finite_vec(own_position_ned, "tracker own-ship position");
        const double dt = t_s - t_;
        MMS_CHECK(dt >= 0.0, "tracker time must not go backwards: ", t_s, " s after ", t_, " s");
        const Vec3 own_move = own_position_ned - own_;
        Mat6 f = Mat6::Identity();
        f.topRightCorner<3, 3>() = dt * Eigen::Matrix3d::Identity();
        const double q = s_.acceleration_psd;
        Mat6 qd = Mat6::Zero();
        qd.topLeftCorner<3, 3>().diagonal().setConstant(q * dt * dt * dt / 3.0);
        qd.topRightCorner<3, 3>().diagonal().setConstant(q * dt * dt / 2.0);
        qd.bottomLeftCorner<3, 3>().diagonal().setConstant(q * dt * dt / 2.0);
        qd.bottomRightCorner<3, 3>().diagonal().setConstant(q * dt);
        for (Hypothesis& h : bank_) {
            h.x.head<3>() += dt * h.x.tail<3>() - own_move;
            h.P = f * h.P * f.transpose() + qd;
        }
        t_ = t_s;
        own_ = own_position_ned;
    }

    /// Fuses one measured line of sight (unit, NED) at the current time.
    void update(const Vec3& unit_ned)
    {
        require_initialised();
        const Vec3 um = checked_unit(unit_ned);
        const double r2 = s_.bearing_sigma_rad * s_.bearing_sigma_rad;
        for (Hypothesis& h : bank_) {
            const double range = h.x.head<3>().norm();
            if (!(range > 1.0)) continue; // through the own ship: no line of sight to linearise about
            const Vec3 u = h.x.head<3>() / range;
            const auto [e1, e2] = tangent_basis(u);
            const Eigen::Vector2d z(e1.dot(um), e2.dot(um));
            Eigen::Matrix<double, 2, 6> hm = Eigen::Matrix<double, 2, 6>::Zero();
            hm.block<1, 3>(0, 0) = e1.transpose() / range;
            hm.block<1, 3>(1, 0) = e2.transpose() / range;
            const Eigen::Matrix<double, 6, 2> pht = h.P * hm.transpose();
            const Eigen::Matrix2d sm = hm * pht + r2 * Eigen::Matrix2d::Identity();
            const Eigen::Matrix2d si = sm.inverse();
            const Eigen::Matrix<double, 6, 2> k = pht * si;
            h.x += k * z;
            const Mat6 ikh = Mat6::Identity() - k * hm;
            h.P = ikh * h.P * ikh.transpose() + r2 * k * k.transpose(); // Joseph form: stays symmetric PSD
            h.log_w += s_.weight_exponent * (-0.5 * z.dot(si * z) - 0.5 * std::log(sm.determinant()));
        }
        normalise();
    }

    /// Fuses one measured angular radius [rad] (>= 0) of an obstacle of physical radius
    /// `radius_m` (> 0) at the current time: the looming cue (header).
    void update_size(double angular_radius_rad, double radius_m)
    {
        require_initialised();
        MMS_CHECK(std::isfinite(angular_radius_rad) && angular_radius_rad >= 0.0 && angular_radius_rad <= 0.5 * pi,
                  "tracker angular radius must be in [0, pi/2] rad, got ", angular_radius_rad);
        require_positive(radius_m, "tracker obstacle radius [m]");
        const double r2 = s_.size_sigma_rad * s_.size_sigma_rad;
        for (Hypothesis& h : bank_) {
            const double range = h.x.head<3>().norm();
            // Inside the sphere the size saturates at pi/2: no range left to linearise about.
            if (!(range > radius_m * 1.001)) continue;
            const Vec3 u = h.x.head<3>() / range;
            const double q = radius_m / range;
            const double z = angular_radius_rad - std::asin(q);
            Eigen::Matrix<double, 1, 6> hm = Eigen::Matrix<double, 1, 6>::Zero();
            hm.head<3>() = (-q / (range * std::sqrt(1.0 - q * q))) * u.transpose();
            const Vec6 pht = h.P * hm.transpose();
            const double sm = (hm * pht)(0) + r2;
            const Vec6 k = pht / sm;
            h.x += k * z;
            const Mat6 ikh = Mat6::Identity() - k * hm;
            h.P = ikh * h.P * ikh.transpose() + r2 * k * k.transpose();
            h.log_w += s_.size_weight_exponent * (-0.5 * z * z / sm - 0.5 * std::log(sm));
        }
        normalise();
    }

    /// The mixture reduced to one Gaussian, at the tracker's time.
    [[nodiscard]] TrackEstimate estimate() const
    {
        require_initialised();
        TrackEstimate e;
        e.t_s = t_;
        Vec6 mean = Vec6::Zero();
        for (const Hypothesis& h : bank_) mean += std::exp(h.log_w) * h.x;
        Mat6 cov = Mat6::Zero();
        for (const Hypothesis& h : bank_) {
            const Vec6 d = h.x - mean;
            cov += std::exp(h.log_w) * (h.P + d * d.transpose());
        }
        e.relative_ned = mean.head<3>();
        e.velocity_ned = mean.tail<3>();
        e.covariance = cov;
        e.range_m = e.relative_ned.norm();
        const Vec3 u = e.range_m > 0.0 ? Vec3(e.relative_ned / e.range_m) : Vec3::UnitX();
        e.range_sigma_m = std::sqrt(std::max(0.0, u.dot(cov.topLeftCorner<3, 3>() * u)));
        const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> vel(cov.bottomRightCorner<3, 3>(), Eigen::EigenvaluesOnly);
        e.velocity_sigma_mps = std::sqrt(std::max(0.0, vel.eigenvalues().maxCoeff()));
        e.hypotheses = static_cast<int>(bank_.size());
        return e;
    }

    /// The estimate carried to time t >= time_s() at constant velocity, the own CG at own_position_ned
    /// (the bank itself is not changed): what a controller uses between frames.
    [[nodiscard]] TrackEstimate estimate_at(double t_s, const Vec3& own_position_ned) const
    {
        BearingsOnlyTracker copy = *this;
        copy.predict(t_s, own_position_ned);
        return copy.estimate();
    }

    /// Every EKF's weight and mean carried to time t >= time_s() (as estimate_at): a consumer that
    /// must not miss a threat can test each credible range, not only the mean.
    [[nodiscard]] std::vector<TrackHypothesis> hypotheses_at(double t_s, const Vec3& own_position_ned) const
    {
        BearingsOnlyTracker copy = *this;
        copy.predict(t_s, own_position_ned);
        std::vector<TrackHypothesis> out;
        for (const Hypothesis& h : copy.bank_)
            out.push_back({std::exp(h.log_w), h.x.head<3>(), h.x.tail<3>(), h.P.bottomRightCorner<3, 3>()});
        return out;
    }

private:
    struct Hypothesis {
        Vec6 x;
        Mat6 P;
        double log_w = 0.0; ///< normalised: the weights sum to 1
    };

    void require_initialised() const
    {
        MMS_CHECK(initialised(), "tracker: no track yet (initialise it from a first detection)");
    }

    static Vec3 checked_unit(const Vec3& u)
    {
        detail::require_finite_vec(u, "tracker line of sight");
        const double n = u.norm();
        MMS_CHECK(std::abs(n - 1.0) < 1e-6, "tracker line of sight must be a unit vector, got norm ", n);
        return u / n;
    }

    /// Weights to sum 1 (log-sum-exp), hypotheses under prune_weight dropped (the best is kept).
    void normalise()
    {
        double top = -std::numeric_limits<double>::infinity();
        for (const Hypothesis& h : bank_) top = std::max(top, h.log_w);
        MMS_CHECK(std::isfinite(top), "tracker: every hypothesis lost its weight");
        double sum = 0.0;
        for (const Hypothesis& h : bank_) sum += std::exp(h.log_w - top);
        const double lse = top + std::log(sum);
        for (Hypothesis& h : bank_) h.log_w -= lse;
        const double floor = std::log(s_.prune_weight);
        std::erase_if(bank_, [&](const Hypothesis& h) { return h.log_w < floor && h.log_w < top - lse; });
        sum = 0.0;
        for (const Hypothesis& h : bank_) sum += std::exp(h.log_w);
        for (Hypothesis& h : bank_) h.log_w -= std::log(sum);
    }

    TrackerSettings s_;
    std::vector<Hypothesis> bank_;
    double t_ = 0.0;
    Vec3 own_ = Vec3::Zero();
};

} // namespace mms::sensing
