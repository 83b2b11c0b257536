#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>

#include "mms/terrain/segment_query.hpp"
#include "mms/terrain/synthetic_valley.hpp"

using mms::Vec3;
using namespace mms::terrain;

TEST_CASE("synthetic valley: same seed, same terrain, another seed, another", "[terrain][valley]")
{
    const SyntheticValley a = make_synthetic_valley();
    const SyntheticValley b = make_synthetic_valley();
    SyntheticValleyParams p2;
    p2.seed = 2;
    const SyntheticValley c = make_synthetic_valley(p2);
    CHECK(a.grid == b.grid);
    CHECK(a.start == b.start);
    CHECK(a.exit == b.exit);
    CHECK_FALSE(a.grid == c.grid);
    CHECK(a.grid.rows() == 280);
    CHECK(a.grid.geometry().spacing_north_m == 90.0);
    // Default map: about 25 km on a side.
    CHECK(a.grid.north_max() - a.grid.north_min() == Approx(25110.0));
}

TEST_CASE("synthetic valley: floor, walls, start and exit as stated", "[terrain][valley]")
{
    for (std::uint64_t seed = 1; seed <= 8; ++seed) {
        INFO("seed " << seed);
        SyntheticValleyParams p;
        p.seed = seed;
        const SyntheticValley v = make_synthetic_valley(p);
        const ElevationGrid& g = v.grid;
        // Heights: the lowest ground is the exit plain, crests reach ridge_m +- relief_m.
        CHECK(g.min_elevation() >= p.exit_floor_m - 1.0);
        CHECK(g.min_elevation() <= p.exit_floor_m + 20.0);
        CHECK(g.max_elevation() >= p.ridge_m - p.relief_m);
        CHECK(g.max_elevation() <= p.ridge_m + p.relief_m);

        // The start is on the valley floor (~600 m), start_agl_m above it.
        const double floor_at_start = g.elevation(v.start.x(), v.start.y());
        CHECK(floor_at_start == Approx(p.floor_m).margin(40.0));
        CHECK(v.start.z() - floor_at_start == Approx(p.start_agl_m));
        // The walls rise to near the crest within 6 km on both sides (the first leg runs east).
        double north_max = 0.0, south_max = 0.0;
        for (double d = 0.0; d <= 6000.0; d += 90.0) {
            north_max = std::max(north_max, g.elevation(std::min(v.start.x() + d, g.north_max()), v.start.y()));
            south_max = std::max(south_max, g.elevation(v.start.x() - d, v.start.y()));
        }
        CHECK(north_max >= 0.8 * p.ridge_m);
        CHECK(south_max >= 0.8 * p.ridge_m);

        // The straight line start -> exit runs into the mountains: the task needs a planner.
        CHECK(min_clearance_along(g, v.start, v.exit) < -500.0);
        CHECK(first_intersection(g, v.start, v.exit).has_value());

        // The way out exists: flying the centreline at floor + start_agl_m stays clear.
        REQUIRE(v.centreline.size() >= 3);
        for (std::size_t k = 0; k + 1 < v.centreline.size(); ++k) {
            Vec3 a = v.centreline[k], b = v.centreline[k + 1];
            a.z() += p.start_agl_m;
            b.z() += p.start_agl_m;
            CHECK(min_clearance_along(g, a, b) > 0.7 * p.start_agl_m);
        }
        // The exit is lower than the start, and open: the east edge is in sight at its altitude.
        const double floor_at_exit = g.elevation(v.exit.x(), v.exit.y());
        CHECK(floor_at_exit < floor_at_start - 100.0);
        CHECK(v.exit.z() - floor_at_exit == Approx(p.start_agl_m));
        CHECK(g.east_max() - v.exit.y() == Approx(p.exit_margin_m));
        const Vec3 edge(v.exit.x(), g.east_max(), v.exit.z());
        CHECK(line_of_sight(g, v.exit, edge));
        CHECK(g.elevation(edge.x(), edge.y()) < p.exit_floor_m + 50.0);
        // The other edges are closed: everywhere on them the ground is above the start altitude.
        double edge_min = std::numeric_limits<double>::infinity();
        for (int r = 0; r < g.rows(); ++r) edge_min = std::min(edge_min, g.at(r, 0));
        for (int c = 0; c < g.cols(); ++c) {
            edge_min = std::min(edge_min, g.at(0, c));
            edge_min = std::min(edge_min, g.at(g.rows() - 1, c));
        }
        CHECK(edge_min > v.start.z());
    }
}

TEST_CASE("synthetic valley: size and spacing are configurable, bad settings throw", "[terrain][valley]")
{
    SyntheticValleyParams p;
    p.rows = 120;
    p.cols = 160;
    p.spacing_m = 200.0;
    const SyntheticValley v = make_synthetic_valley(p);
    CHECK(v.grid.rows() == 120);
    CHECK(v.grid.cols() == 160);
    CHECK(v.grid.east_max() == Approx(159 * 200.0));
    CHECK(min_clearance_along(v.grid, v.start, v.exit) < 0.0);

    SyntheticValleyParams bad;
    bad.spacing_m = -1.0;
    CHECK_THROWS_WITH(make_synthetic_valley(bad), Catch::Contains("spacing_m"));
    bad = {};
    bad.ridge_m = 500.0;
    CHECK_THROWS_WITH(make_synthetic_valley(bad), Catch::Contains("ridge_m"));
    bad = {};
    bad.rows = 3;
    CHECK_THROWS_WITH(make_synthetic_valley(bad), Catch::Contains("rows"));
    bad = {};
    bad.floor_m = std::nan("");
    CHECK_THROWS_AS(make_synthetic_valley(bad), mms::Error);
}

TEST_CASE("synthetic valley: bit-identical across compilers and optimisation levels", "[terrain][valley]")
{
    // FNV-1a over the float bits of the default valley, recorded with g++ 12 -O0/-O3 and
    // clang++ 14 -O3 (x86-64): any change of the generator or a non-portable operation shows here.
    // Targets whose compilers contract a * b + c into FMA may differ in the last bits.
#if defined(__x86_64__)
    const SyntheticValley v = make_synthetic_valley();
    std::uint64_t h = 1469598103934665603ULL;
    for (float f : v.grid.heights()) {
        std::uint32_t u = 0;
        std::memcpy(&u, &f, 4);
        for (int k = 0; k < 4; ++k) {
            h ^= (u >> (8 * k)) & 0xFF;
            h *= 1099511628211ULL;
        }
    }
    CHECK(h == 0x18753b7dac3a3dd3ULL);
    CHECK(v.start.x() == 19613.318557847888);
#else
    WARN("golden hash recorded on x86-64 only");
#endif
}
