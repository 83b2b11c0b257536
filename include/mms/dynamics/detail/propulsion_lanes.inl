// mms/dynamics/detail/propulsion_lanes.inl — the propulsion policies' evaluate() over a lane,
// compiled per ISA (detail/lanes_foreach_isa.hpp), and the table interpolation on lanes they use.

namespace impl {
/// segment() over a lane, as a count of the interior breakpoints below x (equal to the scalar
/// search for increasing breakpoints; a NaN gives 0 in both): branch-free.
template <std::size_t N>
inline void segment_lanes(const std::array<double, N>& xs, const V& x, Mask& i) noexcept
{
    i = Mask{};
    for (std::size_t m = 1; m + 1 < N; ++m) i -= x > xs[m]; // a true comparison is -1
}

/// segment()'s result when it is the same on every lane (found by the scalar search on lane 0,
/// then each lane checked against that segment's ends by segment()'s own comparisons), else -1.
template <std::size_t N>
inline long long common_segment(const std::array<double, N>& xs, const V& x) noexcept
{
    const std::size_t k = dynamics::detail::segment(xs, x[0]);
    Mask out{}; // lanes outside segment k
    if (k > 0) out |= !(x > xs[k]);
    if (k + 2 < N) out |= x > xs[k + 1];
    return any(out) ? -1 : static_cast<long long>(k);
}

/// interp1()'s fraction t = (x - xs[i]) / (xs[i+1] - xs[i]) over a lane given its segments, by
/// the segment's reciprocal width (within an ulp of the quotient: the batch path agrees with the
/// scalar one to 1e-12, not bit for bit).
inline void lerp_t_lanes(const dynamics::detail::BreakpointTable& xs, const Mask& i, const V& x, V& t) noexcept
{
    V x0, w;
    lookup(xs.lo, i, x0);
    lookup(xs.inv_width, i, w);
    t = (x - x0) * w;
}

/// interp1()'s ys[i] + t (ys[i+1] - ys[i]) over a lane (one t for every table on the same
/// breakpoints, as the scalar path shares it).
inline void lerp_lanes(const dynamics::detail::SegmentTable& ys, const Mask& i, const V& t, V& out) noexcept
{
    V y0, y1;
    lookup(ys.lo, i, y0);
    lookup(ys.hi, i, y1);
    out = y0 + t * (y1 - y0);
}

/// interp2() over a lane, the table given row-major as one array (`flat`, R x C) and as rows
/// for lookup(): the same arithmetic, the fractions by reciprocal widths. When every lane falls
/// in one row segment (a block's candidates turn the engine at about one speed: 89 % of the
/// calls in BatchRollout/48, 54 % in an NMPC solve), the cell's corners come from the two rows
/// by lookup(); else each corner is gathered by one flat index (GCC left the two-index form as
/// eight masked loads per value). That row is found as the advance ratio's segment is
/// (common_segment: lane 0's search, every lane checked against the row's ends), not by the
/// per-lane count: its branches are predicted where the count's compares and subtractions
/// (four instructions a breakpoint) are executed on every derivative.
template <std::size_t R, std::size_t C>
inline void interp2_lanes(const std::array<double, R>& xs, const std::array<double, C>& ys,
                          const dynamics::detail::BreakpointTable& xs_t, const dynamics::detail::BreakpointTable& ys_t,
                          const std::array<double, R * C>& flat,
                          const std::array<dynamics::detail::SegmentTable, R>& rows, const V& x, const V& y,
                          V& out) noexcept
{
    Mask j;
    segment_lanes(ys, y, j);
    V tx, ty, t00, t01, t10, t11;
    lerp_t_lanes(ys_t, j, y, ty);
    if (const long long k = common_segment(xs, x); k >= 0) [[likely]] {
        const auto r = static_cast<std::size_t>(k);
        tx = (x - xs[r]) * xs_t.inv_width.v[r];
        lookup(rows[r].lo, j, t00);
        lookup(rows[r].hi, j, t01);
        lookup(rows[r + 1].lo, j, t10);
        lookup(rows[r + 1].hi, j, t11);
    } else {
        Mask i;
        segment_lanes(xs, x, i);
        const Mask cell = i * static_cast<long long>(C) + j;
        lerp_t_lanes(xs_t, i, x, tx);
        gather(flat.data(), cell, t00);
        gather(flat.data() + 1, cell, t01);
        gather(flat.data() + C, cell, t10);
        gather(flat.data() + C + 1, cell, t11);
    }
    const V lo = t00 + ty * (t01 - t00);
    const V hi = t10 + ty * (t11 - t10);
    out = lo + tx * (hi - lo);
}

} // namespace impl

template <>
struct Kernels<PistonPropeller> {
    /// evaluate() over a lane (FixedWing::derivative_batch): thrust, roll torque and omega_dot
    /// only, with evaluate()'s arithmetic (the same table cells, the advance-ratio fraction shared
    /// by CT and CP as there) but for the fractions by reciprocal widths and one division fewer
    /// in the engine torque, so equal lane by lane to an ulp or two.
    static void evaluate(const PistonPropeller& prop, const V& va, const V& omega, const V& throttle, const V& rho,
                         const V& pressure, const V& temperature, V& thrust, V& roll_torque, V& omega_dot) noexcept
    {
        const V zero{};
        const V om = max_of(omega, prop.p_.min_omega);
        const V j = pi * va / (om * prop.p_.prop_radius);
        const double lo = prop.p_.map_kpa[0];
        const V m = throttle * (pressure * 1e-3 - lo) + lo;
        const V map = max_of(m, lo);
        V tj, ct, cp, power, sqrt_t;
        // One advance-ratio segment for every lane (the usual case for a block of candidates):
        // its ends read once as scalars, the same lerp as the permuted form.
        if (const long long k = impl::common_segment(prop.p_.advance_ratio, j); k >= 0) [[likely]] {
            const auto& xs = prop.p_.advance_ratio;
            const auto& a = prop.p_.thrust_coeff;
            const auto& b = prop.p_.power_coeff;
            const auto i = static_cast<std::size_t>(k);
            tj = (j - xs[i]) * prop.advance_ratio_.inv_width.v[i];
            ct = a[i] + tj * (a[i + 1] - a[i]);
            cp = b[i] + tj * (b[i + 1] - b[i]);
        } else {
            Mask seg;
            impl::segment_lanes(prop.p_.advance_ratio, j, seg); // shared by CT and CP
            impl::lerp_t_lanes(prop.advance_ratio_, seg, j, tj);
            impl::lerp_lanes(prop.thrust_coeff_, seg, tj, ct);
            impl::lerp_lanes(prop.power_coeff_, seg, tj, cp);
        }
        impl::interp2_lanes(prop.p_.rpm, prop.p_.map_kpa, prop.rpm_, prop.map_kpa_, prop.power_flat_, prop.power_rows_,
                            V(om * (30.0 / pi)), map, power);
        sqrt(temperature, sqrt_t);
        const V rho_om2 = rho * om * om;
        thrust = prop.thrust_k_ * rho_om2 * ct;
        const V q_prop = -prop.torque_k_ * rho_om2 * cp;
        // One division where evaluate() takes two (power / sqrt(T), then / omega): the engine's
        // torque is on the chain to omega_dot and the roll torque. With the tables' reciprocal
        // widths, BatchRollout/48 2.01 -> 1.96 us per candidate (medians of 6 alternating runs).
        const V q_eng = power * prop.sqrt_tsl_ / (sqrt_t * om);
        const V od = (q_eng + q_prop) * prop.inv_inertia_;
        omega_dot = ((omega <= zero) & (od < zero)) ? zero : od; // AeroSim's integrator floor at 0
        roll_torque = -q_eng;
    }
};

template <>
struct Kernels<QuasiSteadyMotor> {
    /// evaluate() over a lane (FixedWing::derivative_batch): thrust, roll torque and omega_dot,
    /// evaluate()'s arithmetic (fmax as a select, Eigen's packet sqrt), so equal lane by lane.
    static void evaluate(const QuasiSteadyMotor& m, const V& va, const V& omega, const V& throttle, const V& rho,
                         const V&, const V&, V& thrust, V& roll_torque, V& omega_dot) noexcept
    {
        const QuasiSteadyMotorParams& p = m.params();
        const V zero{};
        const double d = p.prop_diameter;
        const double d3 = d * d * d, d4 = d3 * d, d5 = d4 * d;
        const V v_in = p.max_voltage * throttle;
        const V a = rho * d5 * p.cq0 / (two_pi * two_pi);
        const V b = rho * d4 * p.cq1 * va / two_pi + p.motor_kq * p.motor_kv / p.resistance;
        const V c = rho * d3 * p.cq2 * va * va - p.motor_kq * v_in / p.resistance + p.motor_kq * p.no_load_current;
        const V disc = b * b - 4.0 * a * c;
        V root;
        sqrt(V(disc > zero ? disc : zero), root);
        const V eq = (-b + root) / (2.0 * a);
        const V om = eq > 1e-3 ? eq : zero + 1e-3;
        const V j = two_pi * va / (om * d);
        const V ct = (p.ct2 * j + p.ct1) * j + p.ct0;
        const V cq = (p.cq2 * j + p.cq1) * j + p.cq0;
        const V n = om / two_pi;
        const V rho_n2 = rho * n * n;
        thrust = rho_n2 * d * d * d * d * ct;
        roll_torque = -(rho_n2 * d * d * d * d * d * cq);
        omega_dot = (om - omega) / p.time_constant;
    }
};
