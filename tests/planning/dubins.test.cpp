// The planar Dubins path (dubins.hpp): closed-form lengths on known cases, the end pose reached
// by every word, never shorter than the straight line, and bad input as an mms::Error.
#include <catch2/catch.hpp>

#include <cmath>

#include "mms/core/random.hpp"
#include "mms/planning/dubins.hpp"

using namespace mms;
using namespace mms::planning;

TEST_CASE("Dubins: known lengths", "[planning][dubins]")
{
    const double r = 150.0;
    // Straight ahead along the course: the straight line.
    CHECK(dubins_shortest(0, 0, 0, 1000, 0, 0, r).length() == Approx(1000.0));
    CHECK(dubins_shortest(0, 0, pi / 2, 0, 1000, pi / 2, r).length() == Approx(1000.0));
    // A U-turn to the right (north, then south 2r to the east): half a circle, pi r.
    const DubinsPath u = dubins_shortest(0, 0, 0, 0, 2 * r, pi, r);
    CHECK(u.length() == Approx(pi * r));
    CHECK(u.word[0] == DubinsPath::Seg::R);
    // The same to the left (west): L.
    const DubinsPath l = dubins_shortest(0, 0, 0, 0, -2 * r, pi, r);
    CHECK(l.length() == Approx(pi * r));
    CHECK(l.word[0] == DubinsPath::Seg::L);
    // A quarter turn to the right then 500 m straight east: pi r / 2 + 500.
    CHECK(dubins_shortest(0, 0, 0, r, r + 500, pi / 2, r).length() == Approx(pi * r / 2 + 500.0));
    // Back to the start pose a short way behind: a full loop is not needed, but the path must
    // turn round twice: longer than the distance by a lot.
    CHECK(dubins_shortest(0, 0, 0, -10, 0, 0, r).length() > 2 * pi * r * 0.9);
}

TEST_CASE("Dubins: every path ends at the goal pose and is no shorter than the line", "[planning][dubins]")
{
    Rng rng(Rng::stream(7, 1));
    const double r = 150.0;
    for (int k = 0; k < 2000; ++k) {
        const double scale = k < 1000 ? 600.0 : 20000.0; // near pairs (CCC words) and far ones
        const double x1 = (rng.uniform() - 0.5) * scale, y1 = (rng.uniform() - 0.5) * scale;
        const double c0 = (rng.uniform() - 0.5) * two_pi, c1 = (rng.uniform() - 0.5) * two_pi;
        const DubinsPath p = dubins_shortest(100.0, -50.0, c0, x1, y1, c1, r);
        INFO("k " << k << " to " << x1 << ", " << y1);
        REQUIRE(p.valid());
        const Vec3 e = p.pose_at(p.length());
        CHECK(std::hypot(e.x() - x1, e.y() - y1) < 1e-6 * (1.0 + scale));
        CHECK(std::abs(angle_diff(e.z(), c1)) < 1e-6);
        CHECK(p.length() >= std::hypot(x1 - 100.0, y1 + 50.0) - 1e-6);
        // The start pose at s = 0, and the length bounded by the LSL/RSR detour (line + 2 turns).
        const Vec3 s = p.pose_at(0.0);
        CHECK(s.x() == 100.0);
        CHECK(s.y() == -50.0);
        CHECK(p.length() <= std::hypot(x1 - 100.0, y1 + 50.0) + 4.0 * r + 2.0 * two_pi * r);
    }
}

TEST_CASE("Dubins: bad input is an error", "[planning][dubins]")
{
    CHECK_THROWS_AS(dubins_shortest(0, 0, 0, 100, 0, 0, 0.0), Error);
    CHECK_THROWS_AS(dubins_shortest(0, 0, 0, NAN, 0, 0, 150.0), Error);
    CHECK_THROWS_AS(dubins_shortest(0, 0, INFINITY, 100, 0, 0, 150.0), Error);
}
