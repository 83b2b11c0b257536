// mms/dynamics/detail/batch_math_lanes.inl — the lane primitives of batch_math.hpp, compiled once
// per ISA inside namespace mms::dynamics::lanes::<isa> (detail/lanes_foreach_isa.hpp): the lane
// type at MMS_LANES_WIDTH doubles, sqrt, exp, clamps, any, gather, the column transposes, the
// table lookup, sincos and atan2. Intrinsics are chosen by MMS_LANES_WIDTH, never by __AVX__
// macros (clang does not redefine them inside a target region). The AVX-512 forms are the maskz
// ones with a full mask: the unmasked intrinsics pass GCC 12 an undefined source that its
// -Wuninitialized reports inside avx512fintrin.h.

/// The pass's lane forms of a model (atmosphere, propulsion, FixedWing), specialised beside each
/// model's header; the models befriend every pass's Kernels (MMS_LANES_FRIENDS).
template <class Model>
struct Kernels;

/// The pass's tag: lanes::on_active_isa() calls its functor with one.
struct tag {
    static constexpr Isa isa = Isa::MMS_LANES_ISA;
    template <class Model>
    using kernels = Kernels<Model>;
};
inline constexpr Isa isa = tag::isa;
/// Lanes processed together: one register's worth of doubles (AVX-512: 8, AVX: 4, SSE2: 2): the
/// force code keeps ~40 lanes live, and a lane wider than the registers allow spills them all
/// (measured on SSE2, BatchRollout/48 per candidate on one core: 8 lanes slower than the scalar
/// path, 4 lanes 32 us, 2 lanes 25.8 us against 25.2 us scalar).
inline constexpr int width = MMS_LANES_WIDTH;
static_assert(width == width_of(isa));
using Lane = double[width];
using LaneArray = Eigen::Array<double, width, 1>;
using V = double __attribute__((vector_size(width * sizeof(double))));
using Mask = long long __attribute__((vector_size(width * sizeof(double))));

// The bits of a lane as integers and back: a cast between vector types of one size reinterprets
// the bits (GCC/Clang vector extension), without the aliasing questions of a pointer cast.
inline Mask as_bits(const V& v) noexcept { return (Mask)v; }
inline V as_double(const Mask& m) noexcept { return (V)m; }

inline void load(const Lane& in, V& v) noexcept { std::memcpy(&v, in, sizeof v); }
inline void store(const V& v, Lane& out) noexcept { std::memcpy(out, &v, sizeof v); }

namespace impl {
using namespace lanes::detail;
template <class T>
inline void round_nearest(const T& v, T& out) noexcept
{
    out = (v + round_magic) - round_magic;
}

template <class T>
inline void sin_poly(const T& r, T& out) noexcept
{
    const T z = r * r;
    const T p = sin_c2 + z * (sin_c3 + z * (sin_c4 + z * (sin_c5 + z * sin_c6)));
    out = r + (z * r) * (sin_c1 + z * p);
}
template <class T>
inline void cos_poly(const T& r, T& out) noexcept
{
    const T z = r * r;
    const T p = z * (cos_c1 + z * (cos_c2 + z * (cos_c3 + z * (cos_c4 + z * (cos_c5 + z * cos_c6)))));
    // musl's __cos: w = 1 - z/2 rounded, plus the rounding error ((1 - w) - z/2) put back.
    const T hz = 0.5 * z, w = 1.0 - hz;
    out = w + (((1.0 - w) - hz) + z * p);
}

// atan r on |r| <= tan(pi/16) = 0.199 (atan2's reduced argument): Taylor to r^21, the first
// omitted term r^23/23 is below 1.6e-17 relative there. Estrin's scheme (pairs, then powers
// z^2, z^4, z^8): 5 dependent multiply-adds where Horner's has 10, on the air data's critical path.
template <class T>
inline void atan_poly(const T& r, T& out) noexcept
{
    const T z = r * r, z2 = z * z, z4 = z2 * z2, z8 = z4 * z4;
    const T q0 = -1.0 / 3.0 + z * (1.0 / 5.0), q1 = -1.0 / 7.0 + z * (1.0 / 9.0);
    const T q2 = -1.0 / 11.0 + z * (1.0 / 13.0), q3 = -1.0 / 15.0 + z * (1.0 / 17.0);
    const T q4 = -1.0 / 19.0 + z * (1.0 / 21.0);
    const T p = (q0 + z2 * q1) + z4 * (q2 + z2 * q3) + z8 * q4;
    out = r + r * z * p;
}
} // namespace impl

/// out = sqrt(in), vectorised (std::sqrt in a loop stays scalar under errno): the hardware
/// square root, correctly rounded like std::sqrt (Eigen's AVX-512 packet sqrt is a reciprocal
/// square root estimate and two Newton steps: ~1 ulp off and a longer dependency chain on the
/// air data's critical path).
inline void sqrt(const V& in, V& out) noexcept
{
#if MMS_LANES_WIDTH == 8
    out = _mm512_maskz_sqrt_pd(__mmask8(0xff), in);
#elif MMS_LANES_WIDTH == 4
    out = _mm256_sqrt_pd(in);
#elif MMS_LANES_WIDTH == 2 && defined(__SSE2__)
    out = _mm_sqrt_pd(in);
#else
    alignas(64) Lane t;
    store(in, t);
    Eigen::Map<LaneArray> m(t);
    m = m.sqrt();
    load(t, out);
#endif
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

// Clamps, maxima and magnitudes without comparisons: x86's max/min return their second operand
// when the first is not greater (less), NaN included, so max(lo, v) = lo > v ? lo : v exactly,
// in one instruction where a select takes a compare and a blend. The derivative has ~15 such
// selects per lane block: as compares and blends they cost 4.5 % of a batch rollout (measured
// side by side), on the pipes its multiply-adds need.

/// v on every lane (a broadcast; `V{} + v` would turn -0 into +0).
inline V splat(double v) noexcept
{
#if MMS_LANES_WIDTH == 8
    return _mm512_set1_pd(v);
#elif MMS_LANES_WIDTH == 4
    return _mm256_set1_pd(v);
#elif MMS_LANES_WIDTH == 2 && defined(__SSE2__)
    return _mm_set1_pd(v);
#else
    V out{}; // (a loop over the lanes: GCC compiled it as lane-by-lane inserts on AVX-512)
    for (int k = 0; k < width; ++k) out[k] = v;
    return out;
#endif
}

/// out = v < lo ? lo : (v > hi ? hi : v) (a NaN stays NaN), bit for bit.
inline void clamp(const V& v, double lo, double hi, V& out) noexcept
{
#if MMS_LANES_WIDTH == 8
    out = _mm512_maskz_min_pd(__mmask8(0xff), splat(hi), _mm512_maskz_max_pd(__mmask8(0xff), splat(lo), v));
#elif MMS_LANES_WIDTH == 4
    out = _mm256_min_pd(splat(hi), _mm256_max_pd(splat(lo), v));
#elif MMS_LANES_WIDTH == 2 && defined(__SSE2__)
    out = _mm_min_pd(splat(hi), _mm_max_pd(splat(lo), v));
#else
    out = v < lo ? splat(lo) : (v > hi ? splat(hi) : v);
#endif
}
/// v > lo ? v : lo (a NaN gives lo), bit for bit.
inline V max_of(const V& v, double lo) noexcept
{
#if MMS_LANES_WIDTH == 8
    return _mm512_maskz_max_pd(__mmask8(0xff), v, splat(lo));
#elif MMS_LANES_WIDTH == 4
    return _mm256_max_pd(v, splat(lo));
#elif MMS_LANES_WIDTH == 2 && defined(__SSE2__)
    return _mm_max_pd(v, splat(lo));
#else
    return v > lo ? v : splat(lo);
#endif
}
// The sign-bit operations typed as doubles, against splat(-0.0): GCC keeps a double constant
// as a broadcast memory operand, where it rebuilt the integer mask (a movabs and a broadcast)
// at each of its ~20 uses in a derivative. The same bits as the integer forms.

/// |v| by clearing the sign bit (std::abs: |-0| = +0).
inline V abs(const V& v) noexcept
{
#if MMS_LANES_WIDTH == 8
    return _mm512_andnot_pd(splat(-0.0), v);
#elif MMS_LANES_WIDTH == 4
    return _mm256_andnot_pd(splat(-0.0), v);
#elif MMS_LANES_WIDTH == 2 && defined(__SSE2__)
    return _mm_andnot_pd(splat(-0.0), v);
#else
    return as_double(as_bits(v) & ~detail::sign_bit);
#endif
}
/// v's sign bit alone (+0 or -0; a NaN's sign too).
inline V sign_of(const V& v) noexcept
{
#if MMS_LANES_WIDTH == 8
    return _mm512_and_pd(splat(-0.0), v);
#elif MMS_LANES_WIDTH == 4
    return _mm256_and_pd(splat(-0.0), v);
#elif MMS_LANES_WIDTH == 2 && defined(__SSE2__)
    return _mm_and_pd(splat(-0.0), v);
#else
    return as_double(as_bits(v) & detail::sign_bit);
#endif
}
/// a | b bit by bit.
inline V or_bits(const V& a, const V& b) noexcept
{
#if MMS_LANES_WIDTH == 8
    return _mm512_or_pd(a, b);
#elif MMS_LANES_WIDTH == 4
    return _mm256_or_pd(a, b);
#elif MMS_LANES_WIDTH == 2 && defined(__SSE2__)
    return _mm_or_pd(a, b);
#else
    return as_double(as_bits(a) | as_bits(b));
#endif
}

/// True when any lane of the comparison result m is set (one test instruction: GCC turns an OR
/// over the lanes into a dozen shuffles).
inline bool any(const Mask& m) noexcept
{
#if MMS_LANES_WIDTH == 8
    return _mm512_test_epi64_mask(m, m) != 0;
#elif MMS_LANES_WIDTH == 4
    return !_mm256_testz_si256(m, m);
#elif MMS_LANES_WIDTH == 2 && defined(__SSE2__)
    return _mm_movemask_pd((__m128d)m) != 0; // the sign bits: a set lane is -1
#else
    long long acc = 0;
    for (int k = 0; k < width; ++k) acc |= m[k];
    return acc != 0;
#endif
}

/// out[k] = base[i[k]] on every lane (GCC emits one gather instruction for this loop under
/// AVX-512). The caller keeps every index in range. `out` is cleared first: lane-by-lane writes
/// into an unset vector read as uses of it to GCC 12's -Wmaybe-uninitialized at -O1.
inline void gather(const double* base, const Mask& i, V& out) noexcept
{
    out = V{};
    for (int k = 0; k < width; ++k) out[k] = base[i[k]];
}

/// Whether all n doubles from `first` on are finite: x * 0 is NaN exactly where x is not finite,
/// and a sum of them is NaN if one is, here over four lanes of accumulators (FixedWing's input
/// check before every batch step: Eigen's sum of the 13 x 48 batch kept to 2 lanes outside the
/// pass, 3 % of an NMPC solve). The same answer as the scalar test for every input.
inline bool all_finite(const double* first, Eigen::Index n) noexcept
{
    V acc[4] = {};
    Eigen::Index i = 0;
    for (; i + 4 * width <= n; i += 4 * width)
        for (int a = 0; a < 4; ++a) {
            V v;
            std::memcpy(&v, first + i + a * width, sizeof v);
            acc[a] += v * 0.0;
        }
    double tail = 0.0;
    for (; i < n; ++i) tail += first[i] * 0.0;
    const V sum = (acc[0] + acc[1]) + (acc[2] + acc[3]);
    return !any(sum != sum) && tail == tail;
}

namespace impl {
// One round of the in-register transpose: rows i and i + S (bit S of i clear) exchange the
// elements whose column has bit S set, r[i][p] <-> r[i + S][p - S]. After the rounds S = 1, 2,
// ..., width / 2 every bit of the row and column index has been swapped: r[i][p] <-> r[p][i].
template <int S, int... P>
inline V transpose_lo(const V& a, const V& b, std::integer_sequence<int, P...>) noexcept
{
    return __builtin_shufflevector(a, b, ((P & S) == 0 ? P : width + P - S)...);
}
template <int S, int... P>
inline V transpose_hi(const V& a, const V& b, std::integer_sequence<int, P...>) noexcept
{
    return __builtin_shufflevector(a, b, ((P & S) == 0 ? P + S : width + P)...);
}
template <int S = 1>
inline void transpose_rounds(V* r) noexcept
{
    constexpr auto lanes_seq = std::make_integer_sequence<int, width>{};
    for (int i = 0; i < width; ++i)
        if ((i & S) == 0) {
            const V a = r[i], b = r[i + S];
            r[i] = transpose_lo<S>(a, b, lanes_seq);
            r[i + S] = transpose_hi<S>(a, b, lanes_seq);
        }
    if constexpr (2 * S < width) transpose_rounds<2 * S>(r);
}
// The first row of each width-row chunk of a column of `rows`: 0, width, 2 width, ..., the last
// moved back to rows - width (it overlaps its predecessor, which moves the same values).
constexpr int chunk_start(int c, int rows) noexcept { return std::min(c * width, rows - width); }
} // namespace impl

/// The lanes of `count` whole columns (1 <= count <= width): rows[i][k] = first[c * stride + i]
/// for i < Rows, with c = min(k, count - 1) (a short group repeats its last column, so every lane
/// holds a state the model can evaluate). A column is `Rows` contiguous doubles (an Eigen column
/// of a batch), so a full group is read width doubles at a time and transposed in registers
/// (log2(width) rounds of shuffles), not moved element by element: element moves of the 13 x 48
/// state batch in and out of the lanes cost 11 % of BatchRollout/48 (the time saved by not moving
/// it at all); the transpose saves 4 % of the rollout (1.99 -> 1.91 us per candidate, side by
/// side). A short group, or columns shorter than the lane width, takes the element moves.
template <int Rows>
inline void load_columns(const double* first, Eigen::Index stride, Eigen::Index count, V (&rows)[Rows]) noexcept
{
    if constexpr (Rows >= width)
        if (count == width) {
            for (int c = 0; c * width < Rows; ++c) {
                const int r0 = impl::chunk_start(c, Rows);
                V block[width];
                for (int k = 0; k < width; ++k) std::memcpy(&block[k], first + k * stride + r0, sizeof(V));
                impl::transpose_rounds(block);
                for (int i = 0; i < width; ++i) rows[r0 + i] = block[i];
            }
            return;
        }
    // Whole-vector loads from a Lane: lane-by-lane writes into a V read as uses of an unset vector
    // to GCC 12's -Wmaybe-uninitialized on 2-lane builds.
    for (int i = 0; i < Rows; ++i) {
        Lane in;
        for (int k = 0; k < width; ++k) in[k] = first[std::min<Eigen::Index>(k, count - 1) * stride + i];
        load(in, rows[i]);
    }
}

/// The inverse of load_columns: first[k * stride + i] = rows[i][k] for i < Rows, k < count; the
/// lanes past count (a short group's repeats) are not stored.
template <int Rows>
inline void store_columns(const V (&rows)[Rows], double* first, Eigen::Index stride, Eigen::Index count) noexcept
{
    if constexpr (Rows >= width)
        if (count == width) {
            for (int c = 0; c * width < Rows; ++c) {
                const int r0 = impl::chunk_start(c, Rows);
                V block[width];
                for (int i = 0; i < width; ++i) block[i] = rows[r0 + i];
                impl::transpose_rounds(block);
                for (int k = 0; k < width; ++k) std::memcpy(first + k * stride + r0, &block[k], sizeof(V));
            }
            return;
        }
    for (Eigen::Index k = 0; k < count; ++k)
        for (int i = 0; i < Rows; ++i) first[k * stride + i] = rows[i][k];
}

/// out[k] = t.v[i[k]] for indices in [0, 15]: under AVX-512 one two-register permute from
/// registers, else gather(). (With gathers from memory, the propeller tables cost a quarter of
/// a batch rollout, measured by replacing them; the permutes took 0.4 us off its 3.9.)
inline void lookup(const Table16& t, const Mask& i, V& out) noexcept
{
#if MMS_LANES_WIDTH == 8
    out = _mm512_permutex2var_pd(_mm512_loadu_pd(t.v), (__m512i)i, _mm512_loadu_pd(t.v + 8));
#else
    gather(t.v, i, out);
#endif
}

/// s = sin x, c = cos x: Cody-Waite reduction by n pi/2 to |r| <= pi/4, the fdlibm kernels, then
/// the quadrant n mod 4 read from the low bits of the rounded n (swap sin/cos, flip signs).
/// |x| > 1e5 rad (where the three-part pi/2 leaves more than ~1e-11 absolute of reduction error
/// relative to libm's exact one), infinities and NaN go to std::sin/std::cos lane by lane: a
/// branch never taken by an aircraft's Euler angles. NaN in, NaN out.
inline void sincos(const V& x, V& s, V& c) noexcept
{
    using namespace impl;
    constexpr double max_reduced = 1e5;
    // Every lane within +-0.78 rad (< pi/4: n = 0), as a block's roll and pitch angles mostly
    // are: the general path's arithmetic for n = 0 (r = x, no swap, no sign), without its
    // reduction and selects. Bit for bit the same result (tested).
    const V ax = abs(x);
    if (!any(!(ax <= first_quadrant))) [[likely]] {
        V sr, cr;
        sin_poly(x, sr);
        cos_poly(x, cr);
        // sin's sign is x's on |x| < pi/4, so x's sign bit on |sr| (sin(-0) = -0) needs no select.
        s = or_bits(abs(sr), sign_of(x));
        c = cr;
        return;
    }
    // q = round_magic + n exactly (|n| < 2^51): its mantissa's low bits are n mod 4.
    const V q = x * two_over_pi + round_magic;
    const V n = q - round_magic;
    const V r = ((x - n * pio2_hi) - n * pio2_mid) - n * pio2_tail;
    V sr, cr;
    sin_poly(r, sr);
    cos_poly(r, cr);
    const Mask bits = as_bits(q);
    const Mask swap = (bits & 1) != 0;                   // n = 1, 3 (mod 4): sin <-> cos
    const Mask sign_s = (bits & 2) << 62;                // n = 2, 3: -sin
    const Mask sign_c = ((bits + 1) & 2) << 62;          // n = 1, 2: -cos
    const V sv = swap ? cr : sr, cv = swap ? sr : cr;
    const Mask si = as_bits(sv) ^ sign_s, ci = as_bits(cv) ^ sign_c;
    s = x == 0.0 ? x : as_double(si); // sin(-0) = -0: the reduction's -0 - (+0 * -mid) gives +0
    c = as_double(ci);
    if (any(!(ax <= max_reduced))) [[unlikely]]
        for (int k = 0; k < width; ++k)
            if (!(ax[k] <= max_reduced)) s[k] = std::sin(x[k]), c[k] = std::cos(x[k]);
}

/// out = atan2(y, x) in [-pi, pi], as std::atan2 (to 3 ulp) for every finite or single infinite
/// argument, signed zeros included (atan2(+-0, +0) = +-0, atan2(+-0, -0) = +-pi): the octant by
/// |x| <-> |y|, one of three intervals by comparisons, one division for the reduced argument, one
/// polynomial; no square roots. NaN in, NaN out. Both arguments infinite give NaN (std::atan2:
/// +-pi/4, +-3 pi/4).
inline void atan2(const V& y, const V& x, V& out) noexcept
{
    using namespace impl;
    const V zero{}, one = zero + 1.0;
    const Mask xb = as_bits(x);
    const V ax = abs(x), ay = abs(y);
    // Every lane in the first interval of the right half-plane (|y| <= tan(pi/16) x, x neither
    // scaled below nor above), as a block's alpha and beta mostly are (|angle| < 11.25 deg): the
    // general path's arithmetic there (red = |y| / x, no offset, no reflection), without its
    // selects. Bit for bit the same result (tested).
    // x in [2^-900, 2^1000] as one unsigned compare of its bits (a negative x, a NaN or an infinity
    // falls outside, as the two floating-point compares had it).
    using Bits = unsigned long long __attribute__((vector_size(width * sizeof(double))));
    constexpr long long x_lo = 0x07B0000000000000ll, x_hi = 0x7E70000000000000ll; // 2^-900, 2^1000
    static_assert(std::bit_cast<double>(x_lo) == 0x1p-900 && std::bit_cast<double>(x_hi) == 0x1p+1000);
    // (In unsigned arithmetic: a negative x's bits minus x_lo would overflow a signed subtraction.)
    const Mask x_in = (Bits)xb - static_cast<unsigned long long>(x_lo) <= static_cast<unsigned long long>(x_hi - x_lo);
    if (!any(!((ay <= tan_pi_16 * x) & x_in))) [[likely]] {
        V a;
        atan_poly(V(ay / x), a);
        out = or_bits(a, sign_of(y));
        return;
    }
    const Mask y_big = ay > ax;
    V big = y_big ? ay : ax, small = y_big ? ax : ay; // a NaN lands in one of them
    // Subnormal or near-overflow magnitudes: both scaled by a power of two (exact), so the
    // interval tests and big + small keep full precision.
    const V scale = big < 0x1p-900 ? zero + 0x1p+200 : (big > 0x1p+1000 ? zero + 0x1p-200 : one);
    big *= scale;
    small *= scale;
    const Mask mid = small > tan_pi_16 * big, high = small > tan_3pi_16 * big;
    // (t - c) / (1 + t c) with t = small / big, as one quotient; c = 0 keeps small / big exact
    // (and small / inf = 0).
    const V num = high ? small - big : (mid ? small - tan_pi_8 * big : small);
    const V den = high ? big + small : (mid ? big + tan_pi_8 * small : big);
    const V red = num / den;
    V a;
    const Mask both_zero = (big == zero) & (small == zero);
    atan_poly(both_zero ? zero : red, a); // x = y = 0: atan 0, not 0/0
    a = (high ? zero + pi_4 : (mid ? zero + pi_8 : zero)) + a;
    a = y_big ? pio2 - a : a;
    a = xb < 0 ? pi_v - a : a; // the sign bit: -0 counts as negative, as in std::atan2
    out = or_bits(a, sign_of(y));
}

/// out[i] = atan2(y[i], x) for i < n, a lane at a time (a short last lane padded with zeros, not
/// stored): each value the same bits whatever n and its place in y. Called through
/// lanes::atan2_array() (the dispatch; `tag` selects this pass by argument-dependent lookup).
inline void atan2_array(tag, const double* y, double x, double* out, std::size_t n) noexcept
{
    const V xv = splat(x);
    for (std::size_t i0 = 0; i0 < n; i0 += width) {
        const std::size_t m = std::min<std::size_t>(width, n - i0);
        Lane in{}, res;
        std::memcpy(in, y + i0, m * sizeof(double));
        V yv, o;
        load(in, yv);
        atan2(yv, xv, o);
        store(o, res);
        std::memcpy(out + i0, res, m * sizeof(double));
    }
}

/// The same on plain arrays (tests, callers without the vector type).
inline void sqrt(const Lane& in, Lane& out) noexcept
{
    V v, o;
    load(in, v);
    sqrt(v, o);
    store(o, out);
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
