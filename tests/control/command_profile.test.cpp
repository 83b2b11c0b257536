// Command profile (paper eq. 12-17): continuity at segment joins, command bounds and slope
// limits for any decision vector, hold from T_c to T_p, n_c = 1 and n_c > 1, bad horizons.
#include <catch2/catch.hpp>

#include <cmath>
#include <vector>

#include "mms/control/command_profile.hpp"
#include "mms/core/random.hpp"

using namespace mms;
using namespace mms::control;

namespace {

CommandLimits<4> paper_limits()
{
    CommandLimits<4> l;
    l.lower << -0.5, -0.5, -0.5, 0.0;
    l.upper << 0.5, 0.5, 0.5, 1.0;
    l.slope_lower << -1.0, -1.0, -1.0, -1.0;
    l.slope_upper = -l.slope_lower;
    return l;
}

Horizon horizon(double tp, double tc, double fc)
{
    Horizon h;
    h.prediction_s = tp;
    h.command_s = tc;
    h.command_hz = fc;
    return h;
}

} // namespace

TEST_CASE("command profile: n_c segments, ramps from the applied command, holds after T_c", "[control][profile]")
{
    const auto lim = paper_limits();
    SECTION("n_c = 1 (the paper): a single ramp then hold")
    {
        CommandProfile<4> p(lim, horizon(1.0, 1.0, 1.0));
        REQUIRE(p.segments() == 1);
        REQUIRE(p.decision_dim() == 4);
        const Eigen::Vector4d u0(0.1, 0.0, 0.0, 0.4);
        p.set(u0, Eigen::Vector4d(-0.2, 0.3, 0.0, 0.1));
        CHECK(p.at(0.0).isApprox(u0));
        CHECK(p.at(0.5).isApprox(u0 + 0.5 * Eigen::Vector4d(-0.2, 0.3, 0.0, 0.1)));
        CHECK(p.at(1.0).isApprox(u0 + Eigen::Vector4d(-0.2, 0.3, 0.0, 0.1)));
    }
    SECTION("n_c = 4 over T_c = 1 s inside T_p = 2 s: held from T_c to T_p (eq. 15)")
    {
        CommandProfile<4> p(lim, horizon(2.0, 1.0, 4.0));
        REQUIRE(p.segments() == 4);
        Eigen::VectorXd a(16);
        for (int i = 0; i < 16; ++i) a[i] = 0.9 * std::sin(1.3 * i);
        p.set(Eigen::Vector4d(0.0, 0.1, -0.1, 0.5), a);
        const Eigen::Vector4d end = p.at(1.0);
        for (double tau : {1.0, 1.2, 1.7, 2.0, 5.0}) CHECK((p.at(tau) - end).cwiseAbs().maxCoeff() == 0.0);
        // Within segment 2 (0.5..0.75 s) the slope is the decision's third block.
        const Eigen::Vector4d d = (p.at(0.7) - p.at(0.55)) / 0.15;
        CHECK((d - a.segment<4>(8)).cwiseAbs().maxCoeff() < 1e-9);
    }
}

TEST_CASE("command profile: continuity, bounds and slope limits hold for any decision vector", "[control][profile]")
{
    const auto lim = paper_limits();
    Rng rng(42);
    for (int nc : {1, 2, 5}) {
        CommandProfile<4> p(lim, horizon(1.5, 1.0, nc));
        const double ds = 1.0 / nc;
        for (int trial = 0; trial < 40; ++trial) {
            Eigen::VectorXd a(4 * nc);
            for (int i = 0; i < a.size(); ++i) a[i] = rng.uniform(-10.0, 10.0); // far outside eq. 16
            Eigen::Vector4d u0;
            for (int i = 0; i < 4; ++i) u0[i] = rng.uniform(-1.0, 1.5);       // possibly outside eq. 12
            p.set(u0, a);
            // Bounds (eq. 12) and slope limits (eq. 16) on a fine grid.
            const double h = 4e-3;
            Eigen::Vector4d prev = p.at(0.0);
            for (double tau = h; tau <= 1.5; tau += h) {
                const Eigen::Vector4d u = p.at(tau);
                for (int i = 0; i < 4; ++i) {
                    REQUIRE(u[i] >= lim.lower[i]);
                    REQUIRE(u[i] <= lim.upper[i]);
                    REQUIRE(std::abs(u[i] - prev[i]) <= lim.slope_upper[i] * h * (1.0 + 1e-9) + 1e-15);
                }
                prev = u;
            }
            // Continuity at every join: left and right limits agree.
            for (int k = 1; k < nc; ++k) {
                const double tj = k * ds, e = 1e-9;
                REQUIRE((p.at(tj - e) - p.at(tj + e)).cwiseAbs().maxCoeff() < 1e-8);
            }
        }
    }
}

TEST_CASE("command profile: decision bounds repeat eq. 16-17 per segment", "[control][profile]")
{
    CommandProfile<4> p(paper_limits(), horizon(1.0, 1.0, 3.0));
    const auto b = p.decision_bounds();
    REQUIRE(b.dim() == 12);
    for (int k = 0; k < 3; ++k)
        for (int i = 0; i < 4; ++i) {
            CHECK(b.lower(4 * k + i) == -1.0);
            CHECK(b.upper(4 * k + i) == 1.0);
        }
    CHECK_THROWS_AS(p.set(Eigen::Vector4d::Zero(), Eigen::VectorXd::Zero(4)), Error);
    Eigen::VectorXd bad = Eigen::VectorXd::Zero(12);
    bad[3] = std::nan("");
    CHECK_THROWS_AS(p.set(Eigen::Vector4d::Zero(), bad), Error);
}

TEST_CASE("command profile: bad horizons and limits are a clear mms::Error", "[control][profile][bad_input]")
{
    const auto lim = paper_limits();
    CHECK_THROWS_WITH(CommandProfile<4>(lim, horizon(1.0, 2.0, 1.0)), Catch::Contains("must not exceed T_p"));
    CHECK_THROWS_WITH(CommandProfile<4>(lim, horizon(0.0, 0.0, 1.0)), Catch::Contains("positive"));
    CHECK_THROWS_WITH(CommandProfile<4>(lim, horizon(1.0, 1.0, -1.0)), Catch::Contains("positive"));
    CHECK_THROWS_WITH(CommandProfile<4>(lim, horizon(1.0, 1.0, 1.5)), Catch::Contains("whole number"));
    Horizon h = horizon(1.0, 1.0, 1.0);
    h.integration_hz = 0.0;
    CHECK_THROWS_AS(CommandProfile<4>(lim, h), Error);
    auto l2 = lim;
    l2.slope_lower[1] = 0.5; // does not contain 0
    CHECK_THROWS_WITH(CommandProfile<4>(l2, horizon(1.0, 1.0, 1.0)), Catch::Contains("contain 0"));
    l2 = lim;
    l2.upper[0] = -1.0;
    CHECK_THROWS_AS(CommandProfile<4>(l2, horizon(1.0, 1.0, 1.0)), Error);
}

TEST_CASE("command profile block: every candidate's command and slope are its own profile's, bit for bit",
          "[control][profile][batch]")
{
    const auto lim = paper_limits();
    Rng rng(7);
    for (int nc : {1, 3}) {
        const Horizon h = horizon(1.5, 1.0, nc);
        const CommandProfile<4> proto(lim, h);
        const Eigen::Index b = 5;
        CommandProfileBlock<4> block(proto, b);
        std::vector<CommandProfile<4>> own(static_cast<std::size_t>(b), proto);
        const Eigen::Vector4d u0(0.45, -0.2, 0.1, 0.95); // near the bounds: some ramps clamp
        for (Eigen::Index c = 0; c < b; ++c) {
            Eigen::VectorXd a(4 * nc);
            for (int i = 0; i < a.size(); ++i) a[i] = rng.uniform(-3.0, 3.0); // beyond eq. 16 too
            block.set(c, u0, a);
            own[static_cast<std::size_t>(c)].set(u0, a);
        }
        CommandProfileBlock<4>::Block u(4, b), slope(4, b);
        // Before the first ramp, on every segment, at its joins and after T_c (held).
        for (double tau : {-0.1, 0.0, 0.0125, 0.3, 1.0 / 3.0, 0.5, 0.99, 1.0, 1.2}) {
            const auto place = proto.locate(tau);
            block.at(place, u);
            block.slope_at(place, slope);
            for (Eigen::Index c = 0; c < b; ++c) {
                const auto& p = own[static_cast<std::size_t>(c)];
                for (int i = 0; i < 4; ++i) {
                    REQUIRE(u(i, c) == p.at(place)[i]);
                    REQUIRE(slope(i, c) == p.slope_at(place)[i]);
                }
            }
        }
    }
    CHECK_THROWS_AS(CommandProfileBlock<4>(CommandProfile<4>(lim, horizon(1.0, 1.0, 1.0)), 0), Error);
}
