// Sense & avoid in a strong crosswind (mission::fly, the NMPC with the camera's collision cone):
// the cone's bearing is one of relative motion, measured from the ground course, while the
// camera's level frame measures from the heading. In a 12 m/s crosswind at 20 m/s airspeed the
// two differ by a ~37 deg crab; held off the nose at the cone's bearing, the aircraft's track
// pointed at the obstacle (the default mission in 12 m/s from north passed at 121 m of the 150 m
// promised). With the crab of the cone's course in the reference and that course in the course
// term, the obstacle is passed outside the safety radius from either side's wind.
#include <catch2/catch.hpp>

#include <cmath>
#include <string>
#include <vector>

#include "mms/mission/mission_setup.hpp"
#include "mms/terrain.hpp"

using namespace mms;
using namespace mms::mission;

namespace {

/// Flat ground at 500 m, 6 km north x 3 km east; the leg runs north along east 1500 m at 700 m for
/// 4 km, a 60 m sphere on it 2.5 km along (the camera sees it from the start).
Scenario crosswind_leg()
{
    terrain::GridGeometry g{0.0, 0.0, 90.0, 90.0, 67, 34};
    Scenario sc;
    set_terrain(sc,
                terrain::planning_terrain_from_grid(
                    terrain::ElevationGrid(g, std::vector<float>(static_cast<std::size_t>(g.rows) * g.cols, 500.0f)),
                    "flat 500 m"));
    sc.start = Vec3(500.0, 1500.0, 700.0);
    sc.goal = Vec3(4500.0, 1500.0, 700.0);
    sc.start_heading = 0.0;
    return sc;
}

} // namespace

TEST_CASE("sense & avoid in a 12 m/s crosswind: the static obstacle is passed outside the safety radius",
          "[mission][sense-and-avoid][wind]")
{
    Scenario sc = crosswind_leg();
    const PlanningSettings ps;
    const PlanOutcome r = plan(sc, ps);
    REQUIRE(r.status == planning::PlanStatus::found);
    sc.obstacles.push_back({1, Vec3(3000.0, 1500.0, 700.0), 60.0, Vec3::Zero()});
    const FlightSettings fs;
    // From the left and from the right of the northbound leg; the flight ends 40 s past the obstacle.
    for (const double from_deg : {270.0, 90.0}) {
        FlightConditions c;
        c.wind_mps = 12.0;
        c.wind_from_deg = from_deg;
        c.threads = 1;
        c.duration_s = 160.0;
        const FlightOutcome f = fly(sc, r.path, c, fs, ps);
        INFO("wind from " << from_deg << " deg: passed " << f.sa.min_separation_m << " m from the surface, "
                          << f.sa.promised_separation_m << " m promised");
        CHECK_FALSE(f.sa.collided);
        CHECK(std::isfinite(f.sa.avoid_start_t_s)); // it did avoid
        CHECK(f.sa.promised_separation_m == 150.0);
        CHECK(f.sa.separation_kept());
        CHECK(f.log.summary.min_clearance_m > 100.0);
    }
}
