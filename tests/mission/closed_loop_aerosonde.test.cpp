// Closed loop with the AeroSim Aerosonde as plant and prediction model at the paper's NMPC
// settings (T_p = T_c = 1 s, 1 Hz, 40 Hz, slopes +-1): a straight level path flown from trim stays
// within 1 m for 30 s, and the flight log is bit-identical with 1 and 2 threads.
#include <catch2/catch.hpp>

#include <cmath>

#include "control/fixtures.hpp"
#include "mms/control.hpp"
#include "mms/dynamics.hpp"
#include "mms/mission.hpp"

using namespace mms;
using namespace mms::control;
using namespace mms::mission;
namespace t = mms::test;

namespace {

struct Trimmed {
    dynamics::Aerosonde model = dynamics::make_aerosonde();
    dynamics::TrimResult<dynamics::Aerosonde> trim = dynamics::trim(model, dynamics::TrimTarget{25.0, 1000.0});
};

template <class Opt>
FlightLog fly_level(const Trimmed& tr, Opt opt, double duration, ThreadPool* pool, double altitude_offset = 0.0)
{
    REQUIRE(static_cast<bool>(tr.trim));
    auto st = paper_nmpc_settings(30);
    Nmpc ctl(tr.model, std::move(opt), aerosonde_tracking_cost(tr.trim.control, nullptr, 0.0, {}, tr.trim.alpha), st, pool);
    const auto path = t::straight_path(Vec3(0, 0, 1000), 0.0, 0.0, 25.0, duration + 5.0);
    ClosedLoopSettings cs;
    cs.duration_s = duration;
    cs.settle_s = 0.0;
    ClosedLoop loop(tr.model, ctl, path, cs);
    auto x0 = tr.trim.state;
    x0[dynamics::idx::z] += altitude_offset; // NED down: + is lower
    return loop.run(x0, tr.trim.control);
}

} // namespace

TEST_CASE("closed loop (Aerosonde): a straight level path flown from trim stays within 1 m for 30 s",
          "[mission][closed_loop][aerosonde]")
{
    const Trimmed tr;
    const auto log = fly_level(tr, t::small_ga(32), 30.0, nullptr);
    REQUIRE(log.stop == StopReason::time_limit);
    CHECK(log.summary.max_3d_m < 1.0);
    CHECK(log.summary.mean_abs_beta_rad < deg_to_rad(0.5));
    CHECK(log.summary.solves == 30);
}

TEST_CASE("closed loop (Aerosonde): the paper's 2 m altitude offset is recovered", "[mission][closed_loop][aerosonde]")
{
    const Trimmed tr;
    const auto log = fly_level(tr, t::small_ga(32), 15.0, nullptr, 2.0);
    REQUIRE(log.stop == StopReason::time_limit);
    CHECK(std::abs(log.rows.front().error().z() + 2.0) < 1e-9);
    CHECK(std::abs(log.rows.back().error().z()) < 0.5);
    CHECK(log.summary.max_3d_m < 2.5);
}

TEST_CASE("closed loop (Aerosonde): the same seed gives the same flight with 1 and 2 threads",
          "[mission][closed_loop][aerosonde][determinism]")
{
    const Trimmed tr;
    ThreadPool one(1), two(2);
    const auto a = fly_level(tr, t::small_ga(32, 11), 4.0, &one, 2.0);
    const auto b = fly_level(tr, t::small_ga(32, 11), 4.0, &two, 2.0);
    REQUIRE(a.rows.size() == b.rows.size());
    for (std::size_t i = 0; i < a.rows.size(); ++i) {
        const auto &ra = a.rows[i], &rb = b.rows[i];
        REQUIRE(ra.position == rb.position);
        REQUIRE(ra.velocity_body == rb.velocity_body);
        REQUIRE(ra.rates_body == rb.rates_body);
        REQUIRE(ra.euler == rb.euler);
        REQUIRE(ra.command == rb.command);
        REQUIRE(ra.cost == rb.cost);
        REQUIRE(ra.evaluations == rb.evaluations);
    }
}
