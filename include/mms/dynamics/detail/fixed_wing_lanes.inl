// mms/dynamics/detail/fixed_wing_lanes.inl — FixedWing's batch kernels (derivative_batch,
// rk4_step_batch, air_data_batch) on lanes, compiled per ISA (detail/lanes_foreach_isa.hpp): the
// same equations as FixedWing::eval() on `width` columns at a time. FixedWing's public batch
// functions check their inputs, then call the active ISA's Kernels<FixedWing<Prop>> through
// lanes::on_active_isa(); everything below runs in the pass's ISA.

template <class Prop>
struct Kernels<FixedWing<Prop>> {
    using Model = FixedWing<Prop>;
    using State = typename Model::State;
    using Control = typename Model::Control;
    using StateBatch = typename Model::StateBatch;
    using ControlBatch = typename Model::ControlBatch;
    using AirDataBatch = typename Model::AirDataBatch;
    using air_row = typename Model::air_row;

    /// Every entry of a batch finite (its storage is contiguous: a plain Eigen matrix).
    template <class Mat>
    static bool all_finite(const Mat& m) noexcept
    {
        return lanes::MMS_LANES_ISA::all_finite(m.data(), m.size());
    }

    /// derivative_batch() on inputs already checked.
    static void derivative_batch(const Model& m, const StateBatch& x, const ControlBatch& u, StateBatch& xdot)
    {
        const LanesFn fn = lanes_fn(m);
        for (Eigen::Index j0 = 0; j0 < x.cols(); j0 += width)
            fn(m, x, u, j0, std::min<Eigen::Index>(width, x.cols() - j0), xdot);
    }

    /// rk4_step_batch() on inputs already checked, from x into x_next (x itself, or another batch
    /// of its size); `air_before` (sized, or null) gets the air data of x, taken from the first
    /// stage's lanes.
    static void rk4_step_batch(const Model& m, const StateBatch& x, StateBatch& x_next, const ControlBatch& u,
                               double dt, AirDataBatch* air_before)
    {
        const Rk4LanesFn fn = rk4_lanes_fn(m);
        constexpr Eigen::Index group = rk4_group * width;
        for (Eigen::Index j0 = 0; j0 < x.cols(); j0 += group)
            fn(m, x, u, j0, std::min<Eigen::Index>(group, x.cols() - j0), dt, false, air_before, x_next);
    }

    /// air_data_batch() (sizes checked): flattened, as derive_lanes().
    [[gnu::flatten]] static void air_data_batch(const Model& m, const StateBatch& x, AirDataBatch& out)
    {
        for (Eigen::Index j0 = 0; j0 < x.cols(); j0 += width) {
            const Eigen::Index count = std::min<Eigen::Index>(width, x.cols() - j0);
            LaneBlock L;
            load_columns(x.col(j0).data(), x.outerStride(), count, L.X);
            lanes_attitude(m, L);
            V alpha, beta;
            sqrt(L.vxz2, L.vxz);
            sqrt(V(L.vxz2 + L.vr * L.vr), L.va);
            atan2(L.wr, L.ur, alpha);
            atan2(L.vr, L.vxz, beta);
            V rows[air_row::count];
            air_rows(L, alpha, beta, rows);
            store_columns(rows, out.col(j0).data(), out.outerStride(), count);
        }
    }

    /// The lanes of one block of columns: inputs, air data and propulsion, in the order eval()
    /// computes them. Lanes past the block's count repeat its last column (computed, not stored).
    struct LaneBlock {
        V X[13], U[4];
        V sf, cf, st, ct, sp, cp, R[9], wsx, wsy, wsz;
        V ur, vr, wr, vxz2, vxz, va, ca, sa, cb, sb;
        V va_s, a_s, b_s, sn, cs, cl_static;
        V rho, pressure, temperature, thrust, roll_torque, omega_dot;
    };

    /// air_data_batch()'s rows from L's attitude and airspeed (L.va set) and alpha = atan2(w_r,
    /// u_r), beta = atan2(v_r, V_xz) (before eval()'s guards): the NED velocity, airspeed, alpha,
    /// beta, course and climb, and the attitude's sin(phi), cos(phi), cos(theta). Shared by air_data_batch() and the
    /// rollout's first stage (lanes_air_data), so both give the same bits.
    static void air_rows(const LaneBlock& L, const V& alpha, const V& beta, V (&rows)[air_row::count]) noexcept
    {
        const V zero{};
        const V &u = L.X[idx::u], &v = L.X[idx::v], &w = L.X[idx::w];
        const V vn = L.R[0] * u + L.R[1] * v + L.R[2] * w;
        const V ve = L.R[3] * u + L.R[4] * v + L.R[5] * w;
        const V vd = L.R[6] * u + L.R[7] * v + L.R[8] * w;
        V vne, course, climb;
        sqrt(V(vn * vn + ve * ve), vne);
        atan2(ve, vn, course);
        atan2(V(zero - vd), vne, climb);
        rows[air_row::vn] = vn, rows[air_row::ve] = ve, rows[air_row::vd] = vd, rows[air_row::airspeed] = L.va;
        rows[air_row::alpha] = alpha, rows[air_row::beta] = L.va > zero ? beta : zero;
        rows[air_row::course] = course, rows[air_row::climb] = climb;
        rows[air_row::sin_phi] = L.sf, rows[air_row::cos_phi] = L.cf, rows[air_row::cos_theta] = L.ct;
    }

    /// Which eval_lanes instantiation the airframe needs: the force axes and the alpha_dot loop
    /// change the shape of the force code, so they are template arguments decided once per batch.
    using LanesFn = void (*)(const Model&, const StateBatch&, const ControlBatch&, Eigen::Index, Eigen::Index,
                             StateBatch&);
    static LanesFn lanes_fn(const Model& m) noexcept
    {
        const bool wind = m.a_.force_axes == ForceAxes::wind;
        const bool ad = m.a_.aero.lift_alphadot != 0.0 || m.a_.aero.pitch_alphadot != 0.0;
        if (wind) return ad ? &eval_lanes<true, true> : &eval_lanes<true, false>;
        return ad ? &eval_lanes<false, true> : &eval_lanes<false, false>;
    }

    /// Columns j0 .. j0 + count - 1 through eval()'s equations, one lane per column (lanes past
    /// `count` repeat the last column and are not stored). Same arithmetic as eval() except the
    /// transcendentals (this pass's sincos, atan2, sqrt, exp) and sin/cos of the unsaturated alpha taken as w_r/V_xz,
    /// u_r/V_xz.
    template <bool WindAxes, bool AlphaDot>
    static void eval_lanes(const Model& m, const StateBatch& xb, const ControlBatch& ub, Eigen::Index j0,
                           Eigen::Index count, StateBatch& xdot)
    {
        LaneBlock L;
        load_lanes(m, xb, ub, j0, count, L);
        V xd[13];
        derive_lanes<WindAxes, AlphaDot>(m, L, count, "FixedWing::derivative_batch", xd);
        store_columns(xd, xdot.col(j0).data(), xdot.outerStride(), count);
    }

    /// eval()'s equations on the lanes already loaded in L.X, L.U (controls clamped): the state
    /// rates into xd. Throws as derivative() does at the Euler-angle singularity. Flattened: with
    /// the air data, sincos and atmosphere as calls, every intermediate crossed memory and the
    /// core could not overlap one part's divisions with the next part's work (7 % of a rollout).
    /// But not inlined into rk4_lanes: one copy called per stage ran BatchRollout/48 5 % faster
    /// than four inlined copies (75 KB of code), measured side by side.
    /// Where the time goes (BatchRollout/48, AVX-512, 1.83 us per candidate, each part removed
    /// in turn and timed side by side): a third outside this function (rk4_lanes' loads,
    /// transposes, stage sums and stores: a trivial derivative leaves 0.60 us), the propulsion
    /// 12 %, the three sincos 6 %. Neither the divider nor one block's latency is the limit:
    /// three divisions and the density series (13 multiply-adds) taken off changed nothing, and
    /// two blocks interleaved phase by phase in one call ran 2 % slower. What it does follow is the
    /// instruction count (later removals, AVX-512 on this 2-core machine, side by side): three
    /// more independent atmosphere evaluations (~100 instructions) +20 %; the propeller's two
    /// divisions made multiplies, the alpha_dot closed form left out, one square root off the
    /// airspeed's chain: 0 to 3 %; the scalar segment search replaced by vector compares and a
    /// popcount (fewer instructions, but a data dependence where the search's branches are
    /// predicted) 3 % slower; the intermediates in a local LaneBlock (so no call could clobber
    /// them) 6 % slower: GCC kept it in memory; rho = p / (R T) for the density series (13
    /// multiply-adds fewer) 1.5 % faster, not taken: an ulp of density (at() shares the series)
    /// moves every tracking_task flight. About 130 of the ~600 instructions a derivative executes
    /// broadcast a scalar (the model's coefficients, literals) into a vector.
    /// `air` (null, or the rows to fill): air_data_batch()'s rows of the state evaluated, from this
    /// derivative's own attitude and air data.
    template <bool WindAxes, bool AlphaDot>
    [[gnu::flatten, gnu::noinline]] static void derive_lanes(const Model& m, LaneBlock& L, Eigen::Index count,
                                                             const char* where, V (&xd)[13],
                                                             V (*air)[air_row::count] = nullptr)
    {
        lanes_attitude(m, L);
        const V act = abs(L.ct);
        if (any(!(act > 2e-6))) [[unlikely]] // |cos theta| > 2e-6 is clear of the scalar check's 1e-6
            for (Eigen::Index k = 0; k < count; ++k)
                if (!(std::abs(L.ct[k]) > 2e-6)) check_lane(L, k, where);
        lanes_air_data(m, L, air);
        Kernels<Atmosphere>::at(m.env_.atmosphere, V(-L.X[idx::z]), L.rho, L.pressure, L.temperature);
        lanes_propulsion(m, L);
        lanes_lift(m, L);
        lanes_forces<WindAxes, AlphaDot>(m, L, xd);
    }

    /// FixedWing::check_inputs() on lane k of L (the state being evaluated, the clamped controls).
    [[gnu::cold, gnu::noinline]] static void check_lane(const LaneBlock& L, Eigen::Index k, const char* where)
    {
        State x;
        Control u;
        for (int i = 0; i < 13; ++i) x[i] = L.X[i][k];
        for (int i = 0; i < 4; ++i) u[i] = L.U[i][k];
        Model::check_inputs(x, u, where);
    }

    /// Lane blocks one rk4_lanes call steps together, stage by stage: the derivatives of two blocks
    /// are independent, so the core overlaps one's dependency chain with the other's.
    static constexpr int rk4_group = 2;

    /// Rk4::step (held controls) on columns j0 .. j0 + count - 1 of xb (count <= rk4_group lane
    /// blocks) into the same columns of xb_next, which may be xb itself (a group is loaded whole
    /// before it is stored), the four stages on the lanes: k1 = f(x), k2 = f(x + dt/2 k1),
    /// k3 = f(x + dt/2 k2), k4 = f(x + dt k3), x += dt/6 (k1 + 2 (k2 + k3) + k4), the expressions
    /// of Rk4Batch::step. `checked` tests every stage state as derivative_batch() tests its input
    /// (the re-run after a non-finite step). `air_before` (null, or sized): the first stage's air
    /// data rows of xb's columns (air_data_batch()'s, the same bits). Flattened too (loads, stage
    /// sums, stores), but the derivative stays a call (derive_lanes).
    template <bool WindAxes, bool AlphaDot>
    [[gnu::flatten]] static void rk4_lanes(const Model& m, const StateBatch& xb, const ControlBatch& ub,
                                           Eigen::Index j0, Eigen::Index count, double dt, bool checked,
                                           AirDataBatch* air_before, StateBatch& xb_next)
    {
        constexpr const char* where = "FixedWing::rk4_step_batch";
        constexpr int G = rk4_group;
        const int nb = static_cast<int>((count + width - 1) / width);
        Eigen::Index n[G];
        LaneBlock L[G];
        V x0[G][13], k1[G][13], k2[G][13], k[G][13];
        for (int b = 0; b < nb; ++b) {
            n[b] = std::min<Eigen::Index>(width, count - b * width);
            load_lanes(m, xb, ub, j0 + b * width, n[b], L[b]);
            for (int i = 0; i < 13; ++i) x0[b][i] = L[b].X[i];
        }
        const double h = 0.5 * dt;
        V air[G][air_row::count];
        for (int b = 0; b < nb; ++b)
            derive_lanes<WindAxes, AlphaDot>(m, L[b], n[b], where, k1[b], air_before ? &air[b] : nullptr);
        for (int b = 0; b < nb; ++b) {
            for (int i = 0; i < 13; ++i) L[b].X[i] = x0[b][i] + h * k1[b][i];
            if (checked) check_finite_lanes(L[b], n[b], where);
        }
        for (int b = 0; b < nb; ++b) derive_lanes<WindAxes, AlphaDot>(m, L[b], n[b], where, k2[b]);
        for (int b = 0; b < nb; ++b) {
            for (int i = 0; i < 13; ++i) L[b].X[i] = x0[b][i] + h * k2[b][i];
            if (checked) check_finite_lanes(L[b], n[b], where);
        }
        for (int b = 0; b < nb; ++b) derive_lanes<WindAxes, AlphaDot>(m, L[b], n[b], where, k[b]);
        for (int b = 0; b < nb; ++b) {
            for (int i = 0; i < 13; ++i) {
                k1[b][i] = k1[b][i] + 2.0 * (k2[b][i] + k[b][i]);
                L[b].X[i] = x0[b][i] + dt * k[b][i];
            }
            if (checked) check_finite_lanes(L[b], n[b], where);
        }
        for (int b = 0; b < nb; ++b) derive_lanes<WindAxes, AlphaDot>(m, L[b], n[b], where, k[b]);
        const double h6 = dt / 6.0;
        V bad{};
        for (int b = 0; b < nb; ++b)
            for (int i = 0; i < 13; ++i) {
                x0[b][i] = x0[b][i] + h6 * (k1[b][i] + k[b][i]);
                bad += x0[b][i] * 0.0; // NaN where a result is not finite
            }
        // A stage state that was not finite leaves the result not finite: only then re-run the
        // step with derivative_batch()'s per-stage checks, so the same stage throws the same error
        // (a result that merely overflows is stored: the next step's input check throws).
        if (!checked && any(bad != 0.0)) [[unlikely]] {
            rk4_lanes<WindAxes, AlphaDot>(m, xb, ub, j0, count, dt, true, air_before, xb_next);
            return;
        }
        for (int b = 0; b < nb; ++b) {
            const Eigen::Index jb = j0 + b * width;
            store_columns(x0[b], xb_next.col(jb).data(), xb_next.outerStride(), n[b]);
            if (air_before) store_columns(air[b], air_before->col(jb).data(), air_before->outerStride(), n[b]);
        }
    }

    [[gnu::cold, gnu::noinline]] static void check_finite_lanes(const LaneBlock& L, Eigen::Index count,
                                                                const char* where)
    {
        for (Eigen::Index k = 0; k < count; ++k)
            for (int i = 0; i < 13; ++i)
                if (!std::isfinite(L.X[i][k])) check_lane(L, k, where);
    }

    using Rk4LanesFn = void (*)(const Model&, const StateBatch&, const ControlBatch&, Eigen::Index, Eigen::Index,
                                double, bool, AirDataBatch*, StateBatch&);
    static Rk4LanesFn rk4_lanes_fn(const Model& m) noexcept
    {
        const bool wind = m.a_.force_axes == ForceAxes::wind;
        const bool ad = m.a_.aero.lift_alphadot != 0.0 || m.a_.aero.pitch_alphadot != 0.0;
        if (wind) return ad ? &rk4_lanes<true, true> : &rk4_lanes<true, false>;
        return ad ? &rk4_lanes<false, true> : &rk4_lanes<false, false>;
    }

    /// Columns j0 .. j0 + count - 1 of the state and control batches into L's lanes (a short group
    /// repeats its last column: load_columns), the controls clamped as derivative() clamps.
    static void load_lanes(const Model& m, const StateBatch& xb, const ControlBatch& ub, Eigen::Index j0,
                           Eigen::Index count, LaneBlock& L) noexcept
    {
        load_columns(xb.col(j0).data(), xb.outerStride(), count, L.X);
        load_columns(ub.col(j0).data(), ub.outerStride(), count, L.U);
        const Control lo = m.control_lower(), hi = m.control_upper();
        for (int i = 0; i < 4; ++i) clamp(L.U[i], lo[i], hi[i], L.U[i]);
    }

    static void lanes_attitude(const Model& m, LaneBlock& L) noexcept
    {
        sincos(L.X[idx::phi], L.sf, L.cf);
        sincos(L.X[idx::theta], L.st, L.ct);
        sincos(L.X[idx::psi], L.sp, L.cp);
        const Vec3& wn = m.env_.wind.steady_ned;
        const Vec3& gb = m.env_.wind.gust_body;
        const V &sf = L.sf, &cf = L.cf, &st = L.st, &ct = L.ct, &sp = L.sp, &cp = L.cp;
        L.R[0] = ct * cp, L.R[1] = sf * st * cp - cf * sp, L.R[2] = cf * st * cp + sf * sp;
        L.R[3] = ct * sp, L.R[4] = sf * st * sp + cf * cp, L.R[5] = cf * st * sp - sf * cp;
        L.R[6] = -st, L.R[7] = sf * ct, L.R[8] = cf * ct;
        // Still air (no steady wind: the paper's scenarios and most NMPC predictions): its body
        // components are zero, and the 9 multiply-adds that would rotate it sit between the
        // attitude's sin/cos and the air data on every derivative's critical path (skipping them
        // took BatchRollout/48 from 2.23 to 2.05 us per candidate). eval() does the same.
        if (Model::still_air(wn)) {
            L.wsx = V{}, L.wsy = V{}, L.wsz = V{};
        } else {
            L.wsx = L.R[0] * wn.x() + L.R[3] * wn.y() + L.R[6] * wn.z();
            L.wsy = L.R[1] * wn.x() + L.R[4] * wn.y() + L.R[7] * wn.z();
            L.wsz = L.R[2] * wn.x() + L.R[5] * wn.y() + L.R[8] * wn.z();
        }
        L.ur = L.X[idx::u] - L.wsx - gb.x();
        L.vr = L.X[idx::v] - L.wsy - gb.y();
        L.wr = L.X[idx::w] - L.wsz - gb.z();
        L.vxz2 = L.ur * L.ur + L.wr * L.wr;
    }

    /// Airspeed, alpha, beta and their sines/cosines, saturated as eval() saturates them; `air`
    /// (null, or the rows to fill) gets air_data_batch()'s rows of the state.
    static void lanes_air_data(const Model& m, LaneBlock& L, V (*air)[air_row::count] = nullptr) noexcept
    {
        const V zero{}, one = zero + 1.0;
        V alpha, beta;
        sqrt(L.vxz2, L.vxz);
        sqrt(V(L.vxz2 + L.vr * L.vr), L.va);
        atan2(L.wr, L.ur, alpha);
        atan2(L.vr, L.vxz, beta); // = asin(v_r / V_a), better conditioned
        if (air) air_rows(L, alpha, beta, *air);
        const Mask has_xz = L.vxz > 1e-9, has_v = L.va > 1e-9;
        const V inv = 1.0 / (has_xz ? L.vxz : one), inv_v = 1.0 / (has_v ? L.va : one);
        L.ca = has_xz ? L.ur * inv : one;
        L.sa = has_xz ? L.wr * inv : zero;
        alpha = has_xz ? alpha : zero;
        L.sb = has_v ? L.vr * inv_v : zero;
        L.cb = has_v ? L.vxz * inv_v : one;
        beta = has_v ? beta : zero;
        clamp(L.va, m.a_.va_min, m.a_.va_max, L.va_s);
        clamp(alpha, m.a_.alpha_min, m.a_.alpha_max, L.a_s);
        clamp(beta, m.a_.beta_min, m.a_.beta_max, L.b_s);
        const Mask below = alpha<m.a_.alpha_min, above = alpha> m.a_.alpha_max;
        L.sn = below ? zero + m.alpha_lim_.sin_min : (above ? zero + m.alpha_lim_.sin_max : L.sa);
        L.cs = below ? zero + m.alpha_lim_.cos_min : (above ? zero + m.alpha_lim_.cos_max : L.ca);
    }

    /// The propulsion policy's lane form: the library's (Kernels<PistonPropeller>,
    /// Kernels<QuasiSteadyMotor>), else the policy's own evaluate_lanes() if it has one for this
    /// pass's lane type (a member template over the lane type suits every pass), else its scalar
    /// evaluate() per lane (a user's policy).
    static void lanes_propulsion(const Model& m, LaneBlock& L) noexcept
    {
        if constexpr (requires {
                          Kernels<Prop>::evaluate(m.prop_, L.va_s, L.X[idx::omega], L.U[idx::throttle], L.rho,
                                                  L.pressure, L.temperature, L.thrust, L.roll_torque, L.omega_dot);
                      }) {
            Kernels<Prop>::evaluate(m.prop_, L.va_s, L.X[idx::omega], L.U[idx::throttle], L.rho, L.pressure,
                                    L.temperature, L.thrust, L.roll_torque, L.omega_dot);
        } else if constexpr (requires {
                                 m.prop_.evaluate_lanes(L.va_s, L.X[idx::omega], L.U[idx::throttle], L.rho, L.pressure,
                                                        L.temperature, L.thrust, L.roll_torque, L.omega_dot);
                             }) {
            m.prop_.evaluate_lanes(L.va_s, L.X[idx::omega], L.U[idx::throttle], L.rho, L.pressure, L.temperature,
                                   L.thrust, L.roll_torque, L.omega_dot);
        } else {
            for (int k = 0; k < width; ++k) {
                const AirState air{L.rho[k], L.pressure[k], L.temperature[k]};
                const PropulsionForces pf = m.prop_.evaluate(L.va_s[k], L.X[idx::omega][k], L.U[idx::throttle][k], air);
                L.thrust[k] = pf.thrust;
                L.roll_torque[k] = pf.roll_torque;
                L.omega_dot[k] = pf.omega_dot;
            }
        }
    }

    /// The static lift coefficient: linear, or blended into flat-plate lift past the stall.
    static void lanes_lift(const Model& m, LaneBlock& L) noexcept
    {
        const auto& c = m.a_.aero;
        L.cl_static = c.lift0 + c.lift_alpha * L.a_s;
        if (m.a_.lift_model != LiftModel::sigmoid_stall) return;
        V e1, e2;
        exp(V(-m.a_.stall_rate * (L.a_s - m.a_.stall_alpha)), e1);
        exp(V(m.a_.stall_rate * (L.a_s + m.a_.stall_alpha)), e2);
        const V sigma = (1.0 + e1 + e2) / ((1.0 + e1) * (1.0 + e2));
        const V zero{};
        const V sign = L.a_s >= zero ? zero + 1.0 : zero - 1.0;
        L.cl_static = (1.0 - sigma) * L.cl_static + sigma * 2.0 * sign * L.sn * L.sn * L.cs;
    }

    /// Coefficients, forces, moments and the 13 state rates (eval()'s second half) on whole lanes:
    /// the airframe options are template arguments or uniform selects.
    template <bool WindAxes, bool AlphaDot>
    static void lanes_forces(const Model& m, const LaneBlock& L, V (&xd)[13]) noexcept
    {
        const auto& c = m.a_.aero;
        const double g = m.a_.gravity;
        const V &u = L.X[idx::u], &v = L.X[idx::v], &w = L.X[idx::w];
        const V &p = L.X[idx::p], &q = L.X[idx::q], &r = L.X[idx::r];
        const V &de = L.U[idx::elevator], &da = L.U[idx::aileron], &dr = L.U[idx::rudder];
        const V qs = 0.5 * L.rho * L.va_s * L.va_s * m.a_.wing_area;
        const V inv_2va = 0.5 / L.va_s;
        const V c2v = m.a_.chord * inv_2va, b2v = m.a_.span * inv_2va;
        const V cl_nodot = L.cl_static + c.lift_de * de + c2v * c.lift_q * q;
        const V cy = c.side_beta * L.b_s + c.side_da * da + c.side_dr * dr + b2v * (c.side_p * p + c.side_r * r);
        const V &st = L.st, &ct = L.ct, &sf = L.sf, &cf = L.cf;
        const V gx = -g * st, gy = g * ct * sf, gz = g * ct * cf;
        const V& t = L.thrust;
        V alpha_dot{}, cl = cl_nodot, fx, fy, fz;
        if constexpr (AlphaDot) { // eval()'s closed form of the alpha_dot loop
            const V urk = r * v - q * w + gx + (q * L.wsz - r * L.wsy);
            const V wrk = q * u - p * v + gz + (p * L.wsy - q * L.wsx);
            const V vm = L.vxz * m.inv_m_;
            const V n0 = (L.ur * wrk - L.wr * urk) - (L.wr * m.inv_m_) * t;
            const V k_cl = c2v * c.lift_alphadot;
            const V inv_d = 1.0 / (L.vxz2 + qs * k_cl * vm);
            const Mask has_xz = L.vxz > 1e-9;
            alpha_dot = has_xz ? V((n0 - (qs * vm) * cl_nodot) * inv_d) : V{};
            cl = has_xz ? V((cl_nodot * L.vxz2 + k_cl * n0) * inv_d) : cl_nodot;
        }
        const V cl_lin = c.lift0 + c.lift_alpha * L.a_s;
        const V base = (m.a_.drag_polar == DragPolar::total_lift ? cl : cl_lin) - c.lift_min_drag;
        const V ed = c.drag_de * de, ea = c.drag_da * da, er = c.drag_dr * dr;
        const V cd_ctl = m.a_.signed_control_drag ? V(ed + ea + er) : V(abs(ed) + abs(ea) + abs(er));
        const V cd = c.drag_min + m.k_ * base * base + c.drag_q * c2v * q + cd_ctl;
        body_force_lanes<WindAxes>(V(qs * cl), V(qs * cd), V(qs * cy), L, fx, fy, fz);
        const V c_roll = c.roll_beta * L.b_s + c.roll_da * da + c.roll_dr * dr + b2v * (c.roll_p * p + c.roll_r * r);
        const V c_pitch =
            c.pitch0 + c.pitch_alpha * L.a_s + c.pitch_de * de + c2v * (c.pitch_q * q + c.pitch_alphadot * alpha_dot);
        const V c_yaw = c.yaw_beta * L.b_s + c.yaw_da * da + c.yaw_dr * dr + b2v * (c.yaw_p * p + c.yaw_r * r);
        const V mx = qs * m.a_.span * c_roll + (m.r_ac_.y() * fz - m.r_ac_.z() * fy) + L.roll_torque;
        const V my = qs * m.a_.chord * c_pitch + (m.r_ac_.z() * fx - m.r_ac_.x() * fz) + m.r_hub_.z() * t;
        const V mz = qs * m.a_.span * c_yaw + (m.r_ac_.x() * fy - m.r_ac_.y() * fx) - m.r_hub_.y() * t;
        xd[idx::u] = r * v - q * w + (fx + t) * m.inv_m_ + gx;
        xd[idx::v] = p * w - r * u + fy * m.inv_m_ + gy;
        xd[idx::w] = q * u - p * v + fz * m.inv_m_ + gz;
        xd[idx::p] = (m.gam_.g1 * p - m.gam_.g2 * r) * q + m.gam_.g3 * mx + m.gam_.g4 * mz;
        xd[idx::q] = m.gam_.g5 * p * r - m.gam_.g6 * (p * p - r * r) + m.gam_.inv_jy * my;
        xd[idx::r] = (m.gam_.g7 * p - m.gam_.g1 * r) * q + m.gam_.g4 * mx + m.gam_.g8 * mz;
        const V qsr = q * sf + r * cf, inv_ct = 1.0 / ct;
        xd[idx::phi] = p + st * inv_ct * qsr;
        xd[idx::theta] = q * cf - r * sf;
        xd[idx::psi] = qsr * inv_ct;
        xd[idx::x] = L.R[0] * u + L.R[1] * v + L.R[2] * w;
        xd[idx::y] = L.R[3] * u + L.R[4] * v + L.R[5] * w;
        xd[idx::z] = L.R[6] * u + L.R[7] * v + L.R[8] * w;
        xd[idx::omega] = L.omega_dot;
    }

    /// body_force() on lanes (same arithmetic).
    template <bool WindAxes>
    static void body_force_lanes(const V& lift, const V& drag, const V& side, const LaneBlock& L, V& fx, V& fy,
                                 V& fz) noexcept
    {
        const V &ca = L.ca, &sa = L.sa, &cb = L.cb, &sb = L.sb;
        if constexpr (WindAxes) {
            fx = -drag * ca * cb - side * ca * sb + lift * sa;
            fy = -drag * sb + side * cb;
            fz = -drag * sa * cb - side * sa * sb - lift * ca;
        } else {
            fx = -drag * ca + lift * sa;
            fy = side;
            fz = -drag * sa - lift * ca;
        }
    }
};
