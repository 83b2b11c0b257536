// mms/dynamics/batch_math.hpp — elementary functions over a fixed-width lane of doubles for the
// structure-of-arrays batch derivative (FixedWing::derivative_batch): sin/cos and atan2 written
// as polynomial code (libm's are scalar calls), sqrt the hardware's, exp Eigen's packet exp.
// Accuracy: sin/cos 1 ulp, atan2 3 ulp (tests/dynamics/batch_math.test.cpp; the batch-vs-scalar
// test checks 1e-12 relative). sincos and atan2 branch once per call to a short form when every
// lane is in the common case (small angles): the candidates of one block fly close to one another,
// so the branch is predictable, and the short form is the general one's arithmetic for that case,
// bit for bit. load_columns / store_columns move a batch's columns in and out of the lanes.
//
// Runtime ISA dispatch. The lane code (detail/batch_math_lanes.inl here, and the lane forms of
// the atmosphere, the propulsion policies and FixedWing) is compiled once per instruction set,
// each copy in its own namespace: lanes::sse2 (2 lanes, x86-64's baseline), lanes::avx2 (4 lanes,
// AVX2 + FMA) and lanes::avx512 (8 lanes), whatever flags the user's program is compiled with
// (detail/lanes_foreach_isa.hpp). active_isa() picks the widest the CPU supports once per process
// (__builtin_cpu_supports), or the one the environment variable MMS_ISA names (sse2, avx2, avx512:
// results reproducible across machines; a value the CPU lacks is an mms::Error), or set_isa()'s.
// Per machine and ISA the results are deterministic and independent of the thread count; across
// ISAs they agree to the batch tests' tolerances (FMA contracts differently:
// tests/dynamics/lanes_dispatch.test.cpp). Off x86 (or with MMS_LANES_DISPATCH=0) only the
// generic 2-lane pass exists. Alternatives weighed: target_clones / ifunc cannot change the lane
// width (a type) per clone and clang 14's support is partial; Highway's dynamic dispatch is the
// same per-target re-inclusion but a dependency with its own vector types, where these kernels
// are written on GCC/Clang vector extensions already.
//
// The lane type V is a GCC/Clang vector of `width` doubles (vector_size): arithmetic, comparisons
// (a Mask of -1/0 per lane) and `mask ? a : b` act on every lane and compile to the target's SIMD
// (2 SSE2 / 1 AVX-512 register ops per 8 lanes ...). Auto-vectorising plain loops was not enough:
// GCC threads the clamps' branches into copies of the loop body and, under the default
// -ftrapping-math, may not if-convert them back, so the loops stayed scalar. V values are passed
// by reference only: a by-value 64-byte vector changes the calling convention with the ISA
// (-Wpsabi), and these functions are inlined anyway (as_bits/as_double, one cast each, return
// by value).
#pragma once

#include <algorithm>
#include <array>
#include <atomic>
#include <bit>
#include <cmath>
#include <cstddef>
#include <cstdlib>
#include <cstring>
#include <string_view>
#include <utility>

#if !defined(MMS_LANES_DISPATCH)
#if defined(__x86_64__) || defined(__i386__)
#define MMS_LANES_DISPATCH 1
#else
#define MMS_LANES_DISPATCH 0
#endif
#endif

#if MMS_LANES_DISPATCH || defined(__SSE2__)
#include <immintrin.h> // every ISA's intrinsics (g++ and clang declare them whatever the flags)
#endif

#include <Eigen/Core>

#include "mms/core/error.hpp"

namespace mms::dynamics::lanes {

/// The instruction sets the lane code is compiled for, narrowest first.
enum class Isa { sse2, avx2, avx512 };

inline constexpr const char* to_string(Isa isa) noexcept
{
    return isa == Isa::avx512 ? "avx512" : (isa == Isa::avx2 ? "avx2" : "sse2");
}
/// Lanes per vector under isa: one register's worth of doubles.
inline constexpr int width_of(Isa isa) noexcept { return isa == Isa::avx512 ? 8 : (isa == Isa::avx2 ? 4 : 2); }

/// Whether this CPU (and its OS: the AVX state saved) runs isa's pass. sse2 always.
inline bool cpu_supports(Isa isa) noexcept
{
#if MMS_LANES_DISPATCH
    __builtin_cpu_init(); // (idempotent; needed before main, e.g. from a static initialiser)
    const bool v3 = __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma") && __builtin_cpu_supports("bmi") &&
                    __builtin_cpu_supports("bmi2") && __builtin_cpu_supports("popcnt");
    if (isa == Isa::avx2) return v3;
    if (isa == Isa::avx512)
        return v3 && __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512dq") &&
               __builtin_cpu_supports("avx512bw") && __builtin_cpu_supports("avx512vl") &&
               __builtin_cpu_supports("avx512cd");
    return true;
#else
    return isa == Isa::sse2;
#endif
}

/// The widest ISA this CPU supports.
inline Isa widest_supported() noexcept
{
    if (cpu_supports(Isa::avx512)) return Isa::avx512;
    if (cpu_supports(Isa::avx2)) return Isa::avx2;
    return Isa::sse2;
}

/// The ISA named `name` (sse2, avx2, avx512); an unknown name or one this CPU does not support
/// throws mms::Error naming `what` and the value.
inline Isa parse_isa(std::string_view name, const char* what)
{
    Isa isa = Isa::sse2;
    if (name == "avx512")
        isa = Isa::avx512;
    else if (name == "avx2")
        isa = Isa::avx2;
    else if (name != "sse2")
        fail(what, " must be sse2, avx2 or avx512, got '", name, "'");
    if (!cpu_supports(isa))
        fail(what, " = ", name, ": this CPU does not support it (widest: ", to_string(widest_supported()), ")");
    return isa;
}

namespace detail {
/// set_isa()'s choice, or -1: the process default.
inline std::atomic<int> isa_override{-1};
/// The process default, decided once: MMS_ISA if set (and not empty), else the widest supported.
inline Isa default_isa()
{
    static const Isa isa = [] {
        const char* env = std::getenv("MMS_ISA");
        return env && *env ? parse_isa(env, "environment variable MMS_ISA") : widest_supported();
    }();
    return isa;
}
} // namespace detail

/// The ISA whose lane code the batch kernels run: set_isa()'s, else MMS_ISA's, else the widest
/// the CPU supports. Read at each batch call (one relaxed atomic load).
inline Isa active_isa()
{
    const int forced = detail::isa_override.load(std::memory_order_relaxed);
    return forced >= 0 ? static_cast<Isa>(forced) : detail::default_isa();
}
/// Lanes per vector of the active ISA (the NMPC rounds its blocks to it).
inline int active_width() { return width_of(active_isa()); }

/// Forces the batch kernels of the whole process onto `isa` (tests; programs that must give the
/// same bits on every machine); throws mms::Error if this CPU does not support it. Not meant to be
/// switched while a batch runs on another thread (each batch call reads it once).
inline void set_isa(Isa isa)
{
    if (!cpu_supports(isa)) fail("lanes::set_isa(", to_string(isa), "): this CPU does not support it");
    detail::isa_override.store(static_cast<int>(isa), std::memory_order_relaxed);
}
/// Back to the process default (MMS_ISA, else the widest supported).
inline void reset_isa() noexcept { detail::isa_override.store(-1, std::memory_order_relaxed); }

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
// |x| below which x * 2/pi rounds to n = 0 with margin (pi/4 = 0.785398...).
inline constexpr double first_quadrant = 0.78;

// sin r and cos r on |r| <= pi/4: the minimax kernels of fdlibm's k_sin.c and k_cos.c (Sun
// Microsystems 1993; the same coefficients in glibc and musl), error < 2^-58 before rounding.
// 6 Horner steps each where the Taylor series needs 8 for the same accuracy.
inline constexpr double sin_c1 = -1.66666666666666324348e-01, sin_c2 = 8.33333333332248946124e-03,
                        sin_c3 = -1.98412698298579493134e-04, sin_c4 = 2.75573137070700676789e-06,
                        sin_c5 = -2.50507602534068634195e-08, sin_c6 = 1.58969099521155010221e-10;
inline constexpr double cos_c1 = 4.16666666666666019037e-02, cos_c2 = -1.38888888888741095749e-03,
                        cos_c3 = 2.48015872894767294178e-05, cos_c4 = -2.75573143513906633035e-07,
                        cos_c5 = 2.08757232129817482790e-09, cos_c6 = -1.13596475577881948265e-11;

// atan2's three intervals of t = min(|x|, |y|) / max(|x|, |y|) in [0, 1], split at tan(pi/16)
// and tan(3 pi/16): atan t = atan c + atan((t - c) / (1 + t c)) with c = 0, tan(pi/8), 1, which
// leaves |reduced| <= tan(pi/16). atan(double(tan(pi/8))) rounds to double(pi/8).
inline constexpr double tan_pi_16 = 0.19891236737965800691, tan_3pi_16 = 0.66817863791929891999;
inline constexpr double tan_pi_8 = 0.41421356237309504880; // sqrt(2) - 1
inline constexpr double pi_8 = 0.39269908169872415481, pi_4 = 0.78539816339744830962;

inline constexpr long long sign_bit = static_cast<long long>(0x8000000000000000ull);

} // namespace detail

/// A table of at most 16 doubles for lookup(), padded with its last value. Not over-aligned: a
/// 64-byte aligned member would change how a propulsion policy holding one is passed by value
/// (GCC's -Wpsabi note), and the unaligned loads cost the same.
struct Table16 {
    double v[16]{};
};
/// xs[first], xs[first + 1], ... as a Table16 (a table's entries from `first` on: first = 1
/// gives the upper end of every segment, so a lerp needs no index arithmetic).
template <std::size_t N>
inline Table16 table16(const std::array<double, N>& xs, std::size_t first = 0) noexcept
{
    static_assert(N >= 1 && N <= 16, "lanes::table16: at most 16 entries");
    Table16 t;
    for (std::size_t k = 0; k < 16; ++k) t.v[k] = xs[std::min(first + k, N - 1)];
    return t;
}
} // namespace mms::dynamics::lanes

#define MMS_LANES_PASS "mms/dynamics/detail/batch_math_lanes.inl"
#include "mms/dynamics/detail/lanes_foreach_isa.hpp"

/// In a model class: every pass's Kernels<Model> (its lane forms) may read the model's members.
#if MMS_LANES_DISPATCH
#define MMS_LANES_FRIENDS                                                                                              \
    template <class>                                                                                                   \
    friend struct ::mms::dynamics::lanes::sse2::Kernels;                                                               \
    template <class>                                                                                                   \
    friend struct ::mms::dynamics::lanes::avx2::Kernels;                                                               \
    template <class>                                                                                                   \
    friend struct ::mms::dynamics::lanes::avx512::Kernels;
#else
#define MMS_LANES_FRIENDS                                                                                              \
    template <class>                                                                                                   \
    friend struct ::mms::dynamics::lanes::sse2::Kernels;
#endif

namespace mms::dynamics::lanes {

/// f(tag) with the active ISA's tag (sse2::tag, avx2::tag, avx512::tag): the dispatch point of
/// every batch kernel. Only plain references and pointers cross it.
template <class F>
decltype(auto) on_active_isa(F&& f)
{
#if MMS_LANES_DISPATCH
    switch (active_isa()) {
    case Isa::avx512: return f(avx512::tag{});
    case Isa::avx2: return f(avx2::tag{});
    case Isa::sse2: break;
    }
#endif
    return f(sse2::tag{});
}

/// out[i] = atan2(y[i], x) for i < n (to 3 ulp of std::atan2, as atan2() on the lanes), on the
/// active ISA's lanes: for scalar code with a run of them (the NMPC cost terms' converging
/// bends, one per candidate and stage: libm's atan was 13 % of a solve with the receding
/// weights). Each value has the same bits whatever n and its place in y, so one value taken alone
/// equals the same value taken in a block (for a given ISA).
inline void atan2_array(const double* y, double x, double* out, std::size_t n)
{
    on_active_isa([&](auto isa) { atan2_array(isa, y, x, out, n); });
}

// The build's own ISA (what the compile flags give: -march=native on this machine is avx512) under
// the plain lanes:: names (lanes::V, lanes::sincos, ...), for tests and code outside the dispatch.
#if MMS_LANES_DISPATCH && defined(__AVX512F__) && defined(__AVX512DQ__) && defined(__AVX512BW__) &&                    \
    defined(__AVX512VL__) && defined(__FMA__)
using namespace avx512;
#elif MMS_LANES_DISPATCH && defined(__AVX2__) && defined(__FMA__)
using namespace avx2;
#else
using namespace sse2;
#endif

} // namespace mms::dynamics::lanes
