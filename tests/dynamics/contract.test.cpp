// Every dynamics model in mms passes the contract kit users run on theirs
// (mms::testing::check_dynamics): finite pure derivative, batch == scalar, sensible control
// bounds, finite rollouts that never allocate (malloc counted: see integrators.test.cpp).
#include <catch2/catch.hpp>

#include "dynamics/helpers.hpp"
#include "mms/testing/dynamics_contract.hpp"

using namespace mms::dynamics;

TEST_CASE("dynamics contract: the Aerosonde (AeroSim) keeps every rule at trim", "[dynamics][contract]")
{
    const auto m = make_aerosonde(2.0);
    const auto t = trim(m, TrimTarget{});
    REQUIRE(t);
    const auto rep = mms::testing::check_dynamics(m, t.state, t.control, "Aerosonde");
    INFO(rep.to_string());
    CHECK(rep.ok());
    CHECK(rep.skipped_count() == 0); // batch, bounds and the allocation count all checked
    CHECK(rep.held("dynamics.rollout.no_allocation"));
    CHECK(rep.held("dynamics.batch.no_allocation"));
}

TEST_CASE("dynamics contract: the B&M Aerosonde and the point mass keep every rule", "[dynamics][contract]")
{
    const auto bm = make_aerosonde_bm2();
    const auto t = trim(bm, TrimTarget{});
    REQUIRE(t);
    // omega_p_dot = (omega_eq - omega_p) / 0.05 s is a cancellation residue near trim: one ulp of
    // omega_eq (~500 rad/s) is 2.3e-12 rad/s^2 there, above the default 1e-12 floor, and the batch
    // pass may contract to FMA where the scalar path does not (the default build's AVX-512 pass
    // against its SSE2 scalar code: 2.6e-12 measured). 1e-11: a few ulp of omega_eq.
    mms::testing::DynamicsCheckSettings bm_settings;
    bm_settings.batch_tolerance = 1e-11;
    const auto rb = mms::testing::check_dynamics(bm, t.state, t.control, "AerosondeBM2", bm_settings);
    INFO(rb.to_string());
    CHECK(rb.ok());
    CHECK(rb.held("dynamics.rollout.no_allocation"));

    const PointMass pm;
    const auto rp = mms::testing::check_dynamics(pm, PointMass::State(0, 0, -100, 20, 0, 0),
                                                 PointMass::Control(0.1, 1.0, 0.5), "PointMass");
    INFO(rp.to_string());
    CHECK(rp.ok());
    CHECK(rp.held("dynamics.rollout.no_allocation"));
}
