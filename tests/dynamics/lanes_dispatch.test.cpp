// The runtime ISA dispatch of the batch kernels (batch_math.hpp, detail/lanes_foreach_isa.hpp):
// every ISA pass this CPU supports runs the same inputs (random states across and beyond the
// envelope, lane tails, steady wind and gusts, the sigmoid stall, a 40-step RK4 rollout, the air
// data) and agrees with the scalar model and with the SSE2 pass to the batch tests' 1e-12; each
// pass is deterministic and gives the same bits whatever the columns' grouping into calls (the
// NMPC's blocks per thread); set_isa() really switches the pass (active_width), and a bad MMS_ISA
// value is an mms::Error naming it.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <random>
#include <vector>

#include "dynamics/helpers.hpp"
#include "mms/dynamics/batch_math.hpp"

using namespace mms::dynamics;

namespace {
// The ISAs this CPU runs (sse2 first: the reference the others are compared with).
std::vector<lanes::Isa> dispatch_supported_isas()
{
    std::vector<lanes::Isa> out;
    for (lanes::Isa isa : {lanes::Isa::sse2, lanes::Isa::avx2, lanes::Isa::avx512})
        if (lanes::cpu_supports(isa)) out.push_back(isa);
    return out;
}

// Forces one ISA for a scope, then back to the process default.
struct DispatchIsaScope {
    explicit DispatchIsaScope(lanes::Isa isa) { lanes::set_isa(isa); }
    ~DispatchIsaScope() { lanes::reset_isa(); }
    DispatchIsaScope(const DispatchIsaScope&) = delete;
    DispatchIsaScope& operator=(const DispatchIsaScope&) = delete;
};

bool dispatch_close(double a, double b, double tol, double scale)
{
    return std::abs(a - b) <= tol * std::max(std::abs(b), scale);
}

bool dispatch_identical(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b)
{
    return a.rows() == b.rows() && a.cols() == b.cols() &&
           std::memcmp(a.data(), b.data(), sizeof(double) * static_cast<std::size_t>(a.size())) == 0;
}

template <class M>
void dispatch_random_batch(std::mt19937_64& rng, const M& m, typename M::StateBatch& x, typename M::ControlBatch& u)
{
    std::uniform_real_distribution<double> U(-1.0, 1.0);
    for (Eigen::Index k = 0; k < x.cols(); ++k) {
        x(idx::u, k) = 23.0 + 15.0 * U(rng);
        x(idx::v, k) = 6.0 * U(rng);
        x(idx::w, k) = 8.0 * U(rng);
        for (int i = idx::p; i <= idx::r; ++i) x(i, k) = 1.5 * U(rng);
        x(idx::phi, k) = k % 3 == 0 ? 0.5 * U(rng) : 1.2 * U(rng); // some blocks in the short sincos form
        x(idx::theta, k) = 0.8 * U(rng);
        x(idx::psi, k) = 7.0 * U(rng);
        x(idx::x, k) = 1e4 * U(rng);
        x(idx::y, k) = 1e4 * U(rng);
        x(idx::z, k) = -(1500.0 + 1200.0 * U(rng));
        x(idx::omega, k) = 600.0 + 400.0 * U(rng);
        for (int i = 0; i < 4; ++i)
            u(i, k) = m.control_lower()[i] + (m.control_upper()[i] - m.control_lower()[i]) * (0.5 + 0.8 * U(rng));
    }
}

// What one pass computes on fixed inputs: the derivative, the air data and a 40-step rollout.
struct DispatchResults {
    Eigen::MatrixXd xdot, air, rollout;
};

template <class M>
DispatchResults dispatch_run(const M& m, const typename M::StateBatch& x, const typename M::ControlBatch& u)
{
    DispatchResults r;
    typename M::StateBatch xd(13, x.cols()), xs = x;
    m.derivative_batch(x, u, xd);
    r.xdot = xd;
    typename M::AirDataBatch air(M::air_row::count, x.cols());
    m.air_data_batch(x, air);
    r.air = air;
    // Near trim, so that 40 steps stay inside the envelope (the random states above leave it).
    for (Eigen::Index k = 0; k < x.cols(); ++k) {
        xs.col(k).template head<9>() << 20.0, 0.3 * x(idx::v, k) / 6.0, 1.0, 0.1 * x(idx::p, k), 0.1 * x(idx::q, k),
            0.1 * x(idx::r, k), 0.3 * x(idx::phi, k), 0.05, x(idx::psi, k);
    }
    // Controls a fifth of the way from mid-range to the random ones (full deflections for 1 s
    // could pitch through the Euler singularity).
    const typename M::Control mid = 0.5 * (m.control_lower() + m.control_upper());
    const typename M::ControlBatch uc = (0.2 * (u.colwise() - mid)).colwise() + mid;
    for (int step = 0; step < 40; ++step) m.rk4_step_batch(xs, uc, 0.025);
    r.rollout = xs;
    return r;
}

template <class M>
void dispatch_check_model(const M& m, Eigen::Index n, unsigned seed)
{
    std::mt19937_64 rng(seed);
    typename M::StateBatch x(13, n);
    typename M::ControlBatch u(4, n);
    dispatch_random_batch(rng, m, x, u);
    const std::vector<lanes::Isa> isas = dispatch_supported_isas();
    REQUIRE(isas.front() == lanes::Isa::sse2);
    DispatchResults ref;
    for (lanes::Isa isa : isas) {
        const DispatchIsaScope scope(isa);
        INFO("ISA " << lanes::to_string(isa) << ", " << n << " columns");
        REQUIRE(lanes::active_isa() == isa);
        REQUIRE(lanes::active_width() == lanes::width_of(isa));
        // The batch functions' dispatch point hands over this ISA's pass.
        REQUIRE(lanes::on_active_isa([](auto tag) { return decltype(tag)::isa; }) == isa);
        const DispatchResults r = dispatch_run(m, x, u);
        // Deterministic: the same inputs give the same bits.
        CHECK(dispatch_identical(dispatch_run(m, x, u).rollout, r.rollout));
        // The scalar model, column by column (the batch tests' tolerance).
        for (Eigen::Index k = 0; k < n; ++k) {
            const typename M::State ref_xd = m.derivative(typename M::State(x.col(k)), typename M::Control(u.col(k)));
            const double scale =
                std::max({std::abs(ref_xd[idx::p]), std::abs(ref_xd[idx::q]), std::abs(ref_xd[idx::r]), 1.0});
            for (int i = 0; i < 13; ++i)
                CHECK(
                    dispatch_close(r.xdot(i, k), ref_xd[i], 1e-12, i >= idx::p && i <= idx::r ? scale * 1e-3 : 1e-300));
        }
        if (isa == lanes::Isa::sse2) {
            ref = r;
            continue;
        }
        // The SSE2 pass on the same inputs: derivative and air data to 1e-12, the rollout's
        // states to 1e-12 relative to max(|x|, 1) (as the scalar-vs-batch rollout test).
        for (Eigen::Index k = 0; k < n; ++k) {
            for (int i = 0; i < 13; ++i) {
                CHECK(dispatch_close(r.xdot(i, k), ref.xdot(i, k), 1e-12,
                                     1e-3 * ref.xdot.col(k).segment<3>(3).cwiseAbs().maxCoeff() + 1e-300));
                CHECK(dispatch_close(r.rollout(i, k), ref.rollout(i, k), 1e-12, 1.0));
            }
            for (int i = 0; i < 8; ++i) CHECK(dispatch_close(r.air(i, k), ref.air(i, k), 1e-12, 1e-12));
        }
    }
}
} // namespace

TEST_CASE(
    "lanes dispatch: every supported ISA agrees with the scalar model and with SSE2 (Aerosonde, wind, B&M, stall)",
    "[dynamics][batch][dispatch]")
{
    Aerosonde m = make_aerosonde(2.0);
    for (Eigen::Index n : {1, 5, 13, 48}) dispatch_check_model(m, n, 40u + static_cast<unsigned>(n));
    m.set_wind(Wind{mms::Vec3(6.0, -4.0, 1.0), mms::Vec3(1.5, -0.7, 0.4)});
    dispatch_check_model(m, 48, 41u);
    dispatch_check_model(make_aerosonde_bm2(), 19, 42u);
    AirframeParams a = aerosim_aerosonde_airframe(2.0);
    a.lift_model = LiftModel::sigmoid_stall;
    a.force_axes = ForceAxes::stability;
    dispatch_check_model(Aerosonde(a, PistonPropeller()), 24, 43u);
}

TEST_CASE("lanes dispatch: each ISA gives the same bits whatever the columns' grouping into calls",
          "[dynamics][batch][dispatch]")
{
    // The NMPC splits its population into blocks by thread count (rounded to the active width):
    // a column's result must not depend on the block it ran in, nor on its neighbours.
    const Aerosonde m = make_aerosonde(2.0);
    constexpr Eigen::Index n = 48;
    std::mt19937_64 rng(44);
    Aerosonde::StateBatch x(13, n);
    Aerosonde::ControlBatch u(4, n);
    dispatch_random_batch(rng, m, x, u);
    for (lanes::Isa isa : dispatch_supported_isas()) {
        const DispatchIsaScope scope(isa);
        INFO("ISA " << lanes::to_string(isa));
        Aerosonde::StateBatch whole(13, n);
        m.derivative_batch(x, u, whole);
        Aerosonde::StateBatch xr = x;
        m.rk4_step_batch(xr, u.cwiseMax(m.control_lower().replicate(1, n)).cwiseMin(m.control_upper().replicate(1, n)),
                         0.025);
        for (Eigen::Index block : {1, 3, 8, 24}) {
            Aerosonde::StateBatch parts(13, n), xp = x;
            for (Eigen::Index j0 = 0; j0 < n; j0 += block) {
                const Eigen::Index c = std::min(block, n - j0);
                Aerosonde::StateBatch xb = x.middleCols(j0, c), out(13, c);
                const Aerosonde::ControlBatch ub = u.middleCols(j0, c);
                m.derivative_batch(xb, ub, out);
                parts.middleCols(j0, c) = out;
                Aerosonde::StateBatch xs = xb;
                m.rk4_step_batch(
                    xs, ub.cwiseMax(m.control_lower().replicate(1, c)).cwiseMin(m.control_upper().replicate(1, c)),
                    0.025);
                xp.middleCols(j0, c) = xs;
            }
            INFO("blocks of " << block);
            CHECK(dispatch_identical(parts, whole));
            CHECK(dispatch_identical(xp, xr));
        }
    }
}

TEST_CASE("lanes dispatch: the rollout step with air data gives the in-place step's and air_data_batch's bits",
          "[dynamics][batch][dispatch]")
{
    // The NMPC's rollout steps x_k into another batch and takes x_k's air data from the step's
    // first stage (FixedWing::rk4_step_batch with an air data output): on every ISA that must be
    // the in-place step and air_data_batch() exactly, x_k left as it was, over several steps
    // (the attitude moving), with lane tails, in still air and in wind with gusts, and in place.
    for (const bool windy : {false, true}) {
        Aerosonde m = make_aerosonde(2.0);
        if (windy) m.set_wind(Wind{mms::Vec3(6.0, -4.0, 1.0), mms::Vec3(1.5, -0.7, 0.4)});
        for (const Eigen::Index n : {1, 13, 48}) {
            std::mt19937_64 rng(45 + static_cast<unsigned>(n));
            Aerosonde::StateBatch x(13, n);
            Aerosonde::ControlBatch u(4, n);
            dispatch_random_batch(rng, m, x, u);
            // Near trim (as dispatch_run's rollout), with some rolled and yawed far.
            for (Eigen::Index k = 0; k < n; ++k)
                x.col(k).head<9>() << 20.0, 0.05 * x(idx::v, k), 1.0, 0.1 * x(idx::p, k), 0.1 * x(idx::q, k),
                    0.1 * x(idx::r, k), x(idx::phi, k), 0.05, x(idx::psi, k);
            const Aerosonde::Control mid = 0.5 * (m.control_lower() + m.control_upper());
            const Aerosonde::ControlBatch uc = (0.2 * (u.colwise() - mid)).colwise() + mid;
            for (lanes::Isa isa : dispatch_supported_isas()) {
                const DispatchIsaScope scope(isa);
                INFO("ISA " << lanes::to_string(isa) << ", " << n << " columns, wind " << windy);
                Aerosonde::StateBatch xk = x, xin_place = x, x_next(13, n), x_alias = x;
                Aerosonde::AirDataBatch air(Aerosonde::air_row::count, n), air_ref(Aerosonde::air_row::count, n),
                    air_alias(Aerosonde::air_row::count, n);
                for (int step = 0; step < 5; ++step) {
                    m.air_data_batch(xin_place, air_ref);
                    m.rk4_step_batch(xin_place, uc, 0.025);
                    const Aerosonde::StateBatch before = xk;
                    m.rk4_step_batch(xk, x_next, uc, 0.025, air);
                    CHECK(dispatch_identical(xk, before));
                    CHECK(dispatch_identical(x_next, xin_place));
                    CHECK(dispatch_identical(air, air_ref));
                    m.rk4_step_batch(x_alias, x_alias, uc, 0.025, air_alias); // x_next = x: in place
                    CHECK(dispatch_identical(x_alias, xin_place));
                    CHECK(dispatch_identical(air_alias, air_ref));
                    xk = x_next;
                }
            }
        }
    }
    // Sizes are checked: an air data or next-state batch of another width is an mms::Error.
    const Aerosonde m = make_aerosonde(2.0);
    Aerosonde::StateBatch x = Aerosonde::StateBatch::Zero(13, 4), x_next(13, 4), x_short(13, 3);
    const Aerosonde::ControlBatch u = Aerosonde::ControlBatch::Zero(4, 4);
    Aerosonde::AirDataBatch air(Aerosonde::air_row::count, 4), air_short(Aerosonde::air_row::count, 3);
    CHECK_THROWS_AS(m.rk4_step_batch(x, x_next, u, 0.025, air_short), mms::Error);
    CHECK_THROWS_AS(m.rk4_step_batch(x, x_short, u, 0.025, air), mms::Error);
}

TEST_CASE("lanes dispatch: the ISA names, widths and a bad MMS_ISA value", "[dynamics][batch][dispatch]")
{
    CHECK(lanes::width_of(lanes::Isa::sse2) == 2);
    CHECK(lanes::width_of(lanes::Isa::avx2) == 4);
    CHECK(lanes::width_of(lanes::Isa::avx512) == 8);
    CHECK(lanes::cpu_supports(lanes::Isa::sse2));
    CHECK(lanes::parse_isa("sse2", "MMS_ISA") == lanes::Isa::sse2);
    CHECK_THROWS_AS(lanes::parse_isa("avx1024", "environment variable MMS_ISA"), mms::Error);
    CHECK_THROWS_WITH(lanes::parse_isa("avx1024", "environment variable MMS_ISA"),
                      Catch::Contains("MMS_ISA") && Catch::Contains("'avx1024'"));
    CHECK_THROWS_AS(lanes::parse_isa("", "MMS_ISA"), mms::Error);
    for (lanes::Isa isa : {lanes::Isa::avx2, lanes::Isa::avx512}) {
        if (lanes::cpu_supports(isa)) {
            CHECK(lanes::parse_isa(lanes::to_string(isa), "MMS_ISA") == isa);
        } else { // a CPU without it: the value is refused, and so is set_isa
            CHECK_THROWS_WITH(lanes::parse_isa(lanes::to_string(isa), "MMS_ISA"), Catch::Contains("does not support"));
            CHECK_THROWS_AS(lanes::set_isa(isa), mms::Error);
        }
    }
    // The process default is the widest supported unless MMS_ISA names one.
    const char* env = std::getenv("MMS_ISA");
    if (!env || !*env) CHECK(lanes::active_isa() == lanes::widest_supported());
}

TEST_CASE("lanes dispatch: the batch input check finds a NaN or an infinity anywhere, on every ISA",
          "[dynamics][batch][dispatch]")
{
    // Every length across the four-vector chunks and the tail (AVX-512: 32 per chunk), one bad
    // value at every position, against std::isfinite; then the batch calls' error on each ISA.
    const double bad[] = {std::nan(""), std::numeric_limits<double>::infinity(),
                          -std::numeric_limits<double>::infinity()};
    for (lanes::Isa isa : dispatch_supported_isas()) {
        const DispatchIsaScope scope(isa);
        INFO("ISA " << lanes::to_string(isa));
        for (Eigen::Index n = 0; n <= 70; ++n) {
            Eigen::VectorXd v = Eigen::VectorXd::LinSpaced(n, -1e300, 1e300);
            if (n > 2) v[1] = -0.0, v[2] = 5e-324; // a signed zero and a subnormal are finite
            const auto check = [&](const Eigen::VectorXd& x) {
                return lanes::on_active_isa(
                    [&](auto t) { return decltype(t)::template kernels<Aerosonde>::all_finite(x); });
            };
            CHECK(check(v));
            for (Eigen::Index p = 0; p < n; ++p)
                for (const double b : bad) {
                    Eigen::VectorXd w = v;
                    w[p] = b;
                    INFO("n = " << n << ", position " << p << ", value " << b);
                    CHECK(!check(w));
                }
        }
        const Aerosonde m = make_aerosonde();
        Aerosonde::StateBatch x(13, 19), xd(13, 19);
        Aerosonde::ControlBatch u(4, 19);
        std::mt19937_64 rng(3);
        dispatch_random_batch(rng, m, x, u);
        x(7, 17) = std::numeric_limits<double>::infinity();
        CHECK_THROWS_WITH(m.derivative_batch(x, u, xd), Catch::Contains("state[7] (theta) must be finite"));
        CHECK_THROWS_WITH(m.rk4_step_batch(x, u, 0.025), Catch::Contains("state[7] (theta) must be finite"));
    }
}

TEST_CASE("lanes dispatch: atan2_array gives each value the same bits alone and in a run, within 3 ulp of libm",
          "[dynamics][batch][dispatch]")
{
    // The NMPC's converging bends: atan(offset / reach) of a block's offsets at once, and of one
    // offset alone (a term scored by stage()): the two must agree bit for bit on each ISA.
    std::mt19937_64 rng(17);
    std::uniform_real_distribution<double> U(-1.0, 1.0);
    std::vector<double> y(37);
    for (std::size_t i = 0; i < y.size(); ++i)
        y[i] = (i % 4 == 0 ? 200.0 : 8.0) * U(rng); // inside and outside atan2's small-angle form
    y[3] = 0.0, y[5] = -0.0, y[6] = 1e-300;
    const double reach = 60.0;
    for (lanes::Isa isa : dispatch_supported_isas()) {
        const DispatchIsaScope scope(isa);
        INFO("ISA " << lanes::to_string(isa));
        std::vector<double> all(y.size()), off(y.size());
        lanes::atan2_array(y.data(), reach, all.data(), y.size());
        lanes::atan2_array(y.data() + 1, reach, off.data(), y.size() - 1); // every value in another lane
        for (std::size_t i = 0; i < y.size(); ++i) {
            INFO("y = " << y[i]);
            double one = 0.0;
            lanes::atan2_array(&y[i], reach, &one, 1);
            CHECK(std::memcmp(&one, &all[i], sizeof one) == 0);
            if (i > 0) CHECK(std::memcmp(&off[i - 1], &all[i], sizeof one) == 0);
            const double ref = std::atan2(y[i], reach);
            CHECK(std::abs(all[i] - ref) <= 3.0 * std::abs(std::nextafter(ref, 2.0 * ref) - ref) + 1e-320);
            CHECK(std::signbit(all[i]) == std::signbit(y[i]));
        }
        const double past = 7.0; // n = 0 writes nothing
        double untouched = past;
        lanes::atan2_array(y.data(), reach, &untouched, 0);
        CHECK(untouched == past);
    }
}
