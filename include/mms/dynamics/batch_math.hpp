// mms/dynamics/batch_math.hpp — elementary functions over a fixed-width lane of doubles for the
// structure-of-arrays batch derivative (FixedWing::derivative_batch): sin/cos and atan2 written
// as branch-free polynomial code (libm's are scalar calls), sqrt/exp through Eigen's packet math.
// Accuracy: a few ulp (the batch-vs-scalar test checks 1e-12 relative).
//
// The lane type V is a GCC/Clang vector of `width` doubles (vector_size): arithmetic, comparisons
// (a Mask of -1/0 per lane) and `mask ? a : b` act on every lane and compile to the target's SIMD
// (2 SSE2 / 1 AVX-512 register ops per 8 lanes ...). Auto-vectorising plain loops was not enough:
// GCC threads the clamps' branches into copies of the loop body and, under the default
// -ftrapping-math, may not if-convert them back, so the loops stayed scalar. V values are passed
// by reference only: a by-value 64-byte vector changes the calling convention with the ISA
// (-Wpsabi), and these functions are inlined anyway.
#pragma once

#include <cstring>

#include <Eigen/Core>

namespace mms::dynamics::lanes {

/// Lanes processed together: one register's worth of doubles (AVX-512: 8, AVX: 4, SSE2: 2): the
/// force code keeps ~40 lanes live, and a lane wider than the registers allow spills them all
/// (measured on SSE2, BatchRollout/48 per candidate on one core: 8 lanes slower than the scalar
/// path, 4 lanes 32 us, 2 lanes 25.8 us against 25.2 us scalar). The width is a property of the build: every translation unit of one program
/// must be compiled for the same ISA (as for any -march choice).
#if defined(__AVX512F__)
inline constexpr int width = 8;
#elif defined(__AVX__)
inline constexpr int width = 4;
#else
inline constexpr int width = 2; // SSE2 (x86-64's baseline): 4 lanes there ran 25% slower than 2
#endif
using Lane = double[width];
using LaneArray = Eigen::Array<double, width, 1>;
using V = double __attribute__((vector_size(width * sizeof(double))));
using Mask = long long __attribute__((vector_size(width * sizeof(double))));

inline void load(const Lane& in, V& v) noexcept { std::memcpy(&v, in, sizeof v); }
inline void store(const V& v, Lane& out) noexcept { std::memcpy(out, &v, sizeof v); }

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

template <class T>
inline void round_nearest(const T& v, T& out) noexcept { out = (v + round_magic) - round_magic; }

// Taylor series of sin r / r and (cos r - 1 + r^2/2) / r^4 on |r| <= pi/4: the first omitted terms
// are r^19/19! < 1e-19 and r^20/20! < 1e-20 relative.
template <class T>
inline void sin_poly(const T& r, T& out) noexcept
{
    const T z = r * r;
    T p = z * 0.0 + 1.0 / 355687428096000.0;            // 1/17!
    p = p * z - 1.0 / 1307674368000.0;             // 1/15!
    p = p * z + 1.0 / 6227020800.0;                // 1/13!
    p = p * z - 1.0 / 39916800.0;                  // 1/11!
    p = p * z + 1.0 / 362880.0;                    // 1/9!
    p = p * z - 1.0 / 5040.0;                      // 1/7!
    p = p * z + 1.0 / 120.0;                       // 1/5!
    p = p * z - 1.0 / 6.0;                         // 1/3!
    out = r + r * z * p;
}
template <class T>
inline void cos_poly(const T& r, T& out) noexcept
{
    const T z = r * r;
    T p = z * 0.0 + 1.0 / 6402373705728000.0;           // 1/18!
    p = p * z - 1.0 / 20922789888000.0;            // 1/16!
    p = p * z + 1.0 / 87178291200.0;               // 1/14!
    p = p * z - 1.0 / 479001600.0;                 // 1/12!
    p = p * z + 1.0 / 3628800.0;                   // 1/10!
    p = p * z - 1.0 / 40320.0;                     // 1/8!
    p = p * z + 1.0 / 720.0;                       // 1/6!
    p = p * z - 1.0 / 24.0;                        // 1/4!
    out = 1.0 - 0.5 * z - z * z * p;
}
// atan t for t in [0, tan(pi/16)] after the half-angle steps: Taylor to t^25 (omitted: t^27/27).
template <class T>
inline void atan_poly(const T& t, T& out) noexcept
{
    const T z = t * t;
    T p = z * 0.0 + 1.0 / 25.0;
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
    out = t + t * z * p;
}

} // namespace detail

/// out = sqrt(in), vectorised (Eigen's packet sqrt; std::sqrt in a loop stays scalar under errno).
inline void sqrt(const V& in, V& out) noexcept
{
    alignas(64) Lane t;
    store(in, t);
    Eigen::Map<LaneArray> m(t);
    m = m.sqrt();
    load(t, out);
}
/// out = exp(in), vectorised (Eigen's packet exp).
inline void exp(const V& in, V& out) noexcept
{
    alignas(64) Lane t;
    store(in, t);
    Eigen::Map<LaneArray> m(t);
    m = m.exp();
    load(t, out);
}

/// s = sin x, c = cos x, for |x| < 1e5 rad (Cody-Waite reduction by n pi/2, then quadrant swap).
inline void sincos(const V& x, V& s, V& c) noexcept
{
    using namespace detail;
    V n, sr, cr, half, h2;
    round_nearest(V(x * two_over_pi), n);
    const V r = ((x - n * pio2_hi) - n * pio2_mid) - n * pio2_tail;
    sin_poly(r, sr);
    cos_poly(r, cr);
    // Quadrant bits as 0/1 doubles: floor(v / 2) = round(v / 2 - 1/4) for an integer v; products
    // with 0/1 and sums with 0 are exact.
    round_nearest(V(0.5 * n - 0.25), half);
    round_nearest(V(0.5 * half - 0.25), h2);
    const V odd = n - 2.0 * half;                      // n = 1, 3 (mod 4)
    const V upper = half - 2.0 * h2;                   // n = 2, 3 (mod 4)
    const V flip_c = odd + upper - 2.0 * odd * upper;  // n = 1, 2 (mod 4)
    const V sv = sr * (1.0 - odd) + cr * odd, cv = cr * (1.0 - odd) + sr * odd;
    s = sv * (1.0 - 2.0 * upper);
    c = cv * (1.0 - 2.0 * flip_c);
}

/// out = atan2(y, x) in [-pi, pi] (a signed zero y with x < 0 gives +pi, not -pi).
inline void atan2(const V& y, const V& x, V& out) noexcept
{
    using namespace detail;
    const V zero{};
    const V ax = x < zero ? -x : x, ay = y < zero ? -y : y;
    const Mask x_big = ax > ay;
    const V big = x_big ? ax : ay, small = x_big ? ay : ax;
    const Mask nonzero = big > zero;
    V t = small / (nonzero ? big : zero + 1.0);
    t = nonzero ? t : zero;
    V root = 1.0 + t * t;
    // Two half-angle steps, atan t = 2 atan(t / (1 + sqrt(1 + t^2))): t <= tan(pi/16) < 0.2.
    for (int step = 0; step < 2; ++step) {
        sqrt(root, root);
        t = t / (1.0 + root);
        root = 1.0 + t * t;
    }
    V a;
    atan_poly(t, a);
    a = 4.0 * a;
    a = ay > ax ? 0.5 * pi_v - a : a;
    a = x < zero ? pi_v - a : a;
    out = y < zero ? -a : a;
}

/// The same on plain arrays (tests, callers without the vector type).
inline void sqrt(const Lane& in, Lane& out) noexcept
{
    Eigen::Map<LaneArray> o(out);
    o = Eigen::Map<const LaneArray>(in).sqrt();
}
inline void exp(const Lane& in, Lane& out) noexcept
{
    Eigen::Map<LaneArray> o(out);
    o = Eigen::Map<const LaneArray>(in).exp();
}
inline void sincos(const Lane& x, Lane& s, Lane& c) noexcept
{
    V xv, sv, cv;
    load(x, xv);
    sincos(xv, sv, cv);
    store(sv, s);
    store(cv, c);
}
inline void atan2(const Lane& y, const Lane& x, Lane& out) noexcept
{
    V yv, xv, o;
    load(y, yv);
    load(x, xv);
    atan2(yv, xv, o);
    store(o, out);
}

} // namespace mms::dynamics::lanes
