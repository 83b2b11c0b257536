// mms/dynamics/batch_math.hpp — elementary functions over a fixed-width lane of doubles for the
// structure-of-arrays batch derivative (FixedWing::derivative_batch): sin/cos and atan2 written
// as branch-free polynomial code that the compiler vectorises (libm's are scalar calls), sqrt/exp
// through Eigen's packet math. Accuracy: a few ulp (the batch-vs-scalar test checks 1e-12 relative).
#pragma once

#include <Eigen/Core>

namespace mms::dynamics::lanes {

/// Lanes processed together: 8 doubles = 4 SSE2 / 2 AVX packets, small enough for registers/L1.
inline constexpr int width = 8;
using Lane = double[width];
using LaneArray = Eigen::Array<double, width, 1>;

namespace detail {
// 1.5 * 2^52: (v + magic) - magic rounds v to the nearest integer (|v| < 2^51, round-to-nearest).
inline constexpr double round_magic = 6755399441055744.0;
inline constexpr double two_over_pi = 0.63661977236758134308;
// pi/2 = pio2_hi + pio2_mid + pio2_lo: pio2_hi holds the top 26 bits (Veltkamp split at 2^27 + 1),
// so n * pio2_hi and n * pio2_mid are exact for |n| < 2^26 (Cody-Waite reduction).
inline constexpr double pio2 = 1.5707963267948966;       // double(pi/2)
inline constexpr double pio2_tail = 6.123233995736766e-17; // pi/2 - double(pi/2)
inline constexpr double veltkamp = 134217729.0;           // 2^27 + 1
inline constexpr double pio2_hi = veltkamp * pio2 - (veltkamp * pio2 - pio2);
inline constexpr double pio2_mid = pio2 - pio2_hi;
inline constexpr double pi_v = 3.141592653589793;

inline double round_nearest(double v) noexcept { return (v + round_magic) - round_magic; }

// Taylor series of sin r / r and (cos r - 1 + r^2/2) / r^4 on |r| <= pi/4: the first omitted terms
// are r^19/19! < 1e-19 and r^20/20! < 1e-20 relative.
inline double sin_poly(double r) noexcept
{
    const double z = r * r;
    double p = 1.0 / 355687428096000.0;            // 1/17!
    p = p * z - 1.0 / 1307674368000.0;             // 1/15!
    p = p * z + 1.0 / 6227020800.0;                // 1/13!
    p = p * z - 1.0 / 39916800.0;                  // 1/11!
    p = p * z + 1.0 / 362880.0;                    // 1/9!
    p = p * z - 1.0 / 5040.0;                      // 1/7!
    p = p * z + 1.0 / 120.0;                       // 1/5!
    p = p * z - 1.0 / 6.0;                         // 1/3!
    return r + r * z * p;
}
inline double cos_poly(double r) noexcept
{
    const double z = r * r;
    double p = 1.0 / 6402373705728000.0;           // 1/18!
    p = p * z - 1.0 / 20922789888000.0;            // 1/16!
    p = p * z + 1.0 / 87178291200.0;               // 1/14!
    p = p * z - 1.0 / 479001600.0;                 // 1/12!
    p = p * z + 1.0 / 3628800.0;                   // 1/10!
    p = p * z - 1.0 / 40320.0;                     // 1/8!
    p = p * z + 1.0 / 720.0;                       // 1/6!
    p = p * z - 1.0 / 24.0;                        // 1/4!
    return 1.0 - 0.5 * z - z * z * p;
}
// atan t for t in [0, tan(pi/16)] after the half-angle steps: Taylor to t^25 (omitted: t^27/27).
inline double atan_poly(double t) noexcept
{
    const double z = t * t;
    double p = 1.0 / 25.0;
    p = p * z - 1.0 / 23.0;
    p = p * z + 1.0 / 21.0;
    p = p * z - 1.0 / 19.0;
    p = p * z + 1.0 / 17.0;
    p = p * z - 1.0 / 15.0;
    p = p * z + 1.0 / 13.0;
    p = p * z - 1.0 / 11.0;
    p = p * z + 1.0 / 9.0;
    p = p * z - 1.0 / 7.0;
    p = p * z + 1.0 / 5.0;
    p = p * z - 1.0 / 3.0;
    return t + t * z * p;
}

} // namespace detail

/// out = sqrt(in), vectorised (Eigen's packet sqrt; std::sqrt in a loop stays scalar under errno).
inline void sqrt(const Lane& in, Lane& out) noexcept
{
    Eigen::Map<LaneArray> o(out);
    o = Eigen::Map<const LaneArray>(in).sqrt();
}
/// out = exp(in), vectorised (Eigen's packet exp).
inline void exp(const Lane& in, Lane& out) noexcept
{
    Eigen::Map<LaneArray> o(out);
    o = Eigen::Map<const LaneArray>(in).exp();
}

/// s = sin x, c = cos x, for |x| < 1e5 rad (Cody-Waite reduction by n pi/2, then quadrant swap).
inline void sincos(const Lane& x, Lane& s, Lane& c) noexcept
{
    using namespace detail;
    for (int k = 0; k < width; ++k) {
        const double n = round_nearest(x[k] * two_over_pi);
        const double r = ((x[k] - n * pio2_hi) - n * pio2_mid) - n * pio2_tail;
        const double sr = sin_poly(r), cr = cos_poly(r);
        // Quadrant bits as 0/1 doubles, no comparison (so the loop vectorises): floor(v / 2) =
        // round(v / 2 - 1/4) for an integer v; products with 0/1 and sums with 0 are exact.
        const double half = round_nearest(0.5 * n - 0.25);
        const double odd = n - 2.0 * half;                               // n = 1, 3 (mod 4)
        const double upper = half - 2.0 * round_nearest(0.5 * half - 0.25); // n = 2, 3 (mod 4)
        const double flip_c = odd + upper - 2.0 * odd * upper;          // n = 1, 2 (mod 4)
        const double sv = sr * (1.0 - odd) + cr * odd, cv = cr * (1.0 - odd) + sr * odd;
        s[k] = sv * (1.0 - 2.0 * upper);
        c[k] = cv * (1.0 - 2.0 * flip_c);
    }
}

/// out = atan2(y, x) in [-pi, pi] (a signed zero y with x < 0 gives +pi, not -pi).
inline void atan2(const Lane& y, const Lane& x, Lane& out) noexcept
{
    using namespace detail;
    Lane t, root;
    for (int k = 0; k < width; ++k) {
        const double ax = x[k] < 0.0 ? -x[k] : x[k], ay = y[k] < 0.0 ? -y[k] : y[k];
        const double big = ax > ay ? ax : ay, small = ax > ay ? ay : ax;
        t[k] = big > 0.0 ? small / big : 0.0;
        root[k] = 1.0 + t[k] * t[k];
    }
    // Two half-angle steps, atan t = 2 atan(t / (1 + sqrt(1 + t^2))): t <= tan(pi/16) < 0.2.
    for (int step = 0; step < 2; ++step) {
        sqrt(root, root);
        for (int k = 0; k < width; ++k) {
            t[k] = t[k] / (1.0 + root[k]);
            root[k] = 1.0 + t[k] * t[k];
        }
    }
    for (int k = 0; k < width; ++k) {
        double a = 4.0 * atan_poly(t[k]);
        const double ax = x[k] < 0.0 ? -x[k] : x[k], ay = y[k] < 0.0 ? -y[k] : y[k];
        a = ay > ax ? 0.5 * pi_v - a : a;
        a = x[k] < 0.0 ? pi_v - a : a;
        out[k] = y[k] < 0.0 ? -a : a;
    }
}

} // namespace mms::dynamics::lanes
