#include <catch2/catch.hpp>

#include <cmath>
#include <limits>

#include "mms/core/angles.hpp"
#include "mms/core/frames.hpp"

using namespace mms;

TEST_CASE("wrap_pi maps onto -pi exclusive to pi inclusive, keeping the angle modulo 2 pi", "[core][angles]")
{
    CHECK(wrap_pi(0.0) == 0.0);
    CHECK(wrap_pi(pi) == pi);       // upper end is included
    CHECK(wrap_pi(-pi) == pi);      // lower end maps to the upper one
    CHECK(wrap_pi(3.0 * pi) == Approx(pi));
    CHECK(wrap_pi(-3.0 * pi) == Approx(pi));
    CHECK(wrap_pi(two_pi) == Approx(0.0).margin(1e-15));
    CHECK(wrap_pi(pi + 1e-9) == Approx(-pi + 1e-9));
    CHECK(wrap_pi(-pi - 1e-9) == Approx(pi - 1e-9));
    CHECK(wrap_pi(1e6) == Approx(std::remainder(1e6, two_pi)));
    for (double a = -50.0; a <= 50.0; a += 0.37) {
        const double w = wrap_pi(a);
        REQUIRE(w > -pi);
        REQUIRE(w <= pi);
        // Same direction: sine and cosine agree.
        REQUIRE(std::sin(w) == Approx(std::sin(a)).margin(1e-12));
        REQUIRE(std::cos(w) == Approx(std::cos(a)).margin(1e-12));
    }
    CHECK(std::isnan(wrap_pi(std::numeric_limits<double>::quiet_NaN())));
    CHECK(std::isnan(wrap_pi(std::numeric_limits<double>::infinity())));
}

TEST_CASE("wrap_two_pi maps onto 0 to 2 pi, excluding 2 pi", "[core][angles]")
{
    CHECK(wrap_two_pi(0.0) == 0.0);
    CHECK(wrap_two_pi(two_pi) == Approx(0.0).margin(1e-15));
    CHECK(wrap_two_pi(-1e-20) < two_pi); // fmod of a tiny negative rounds up to 2 pi: guarded
    CHECK(wrap_two_pi(-1e-20) >= 0.0);
    CHECK(wrap_two_pi(-pi / 2) == Approx(1.5 * pi));
    for (double a = -50.0; a <= 50.0; a += 0.37) {
        const double w = wrap_two_pi(a);
        REQUIRE(w >= 0.0);
        REQUIRE(w < two_pi);
        REQUIRE(std::sin(w) == Approx(std::sin(a)).margin(1e-12));
    }
}

TEST_CASE("angle_diff is the shortest signed rotation", "[core][angles]")
{
    CHECK(angle_diff(deg_to_rad(10), deg_to_rad(350)) == Approx(deg_to_rad(20)));
    CHECK(angle_diff(deg_to_rad(350), deg_to_rad(10)) == Approx(deg_to_rad(-20)));
    CHECK(rad_to_deg(deg_to_rad(123.456)) == Approx(123.456));
    CHECK(deg_to_rad(180.0) == pi);
}

TEST_CASE("wind_from: the air moves away from the direction the wind blows from", "[core][frames]")
{
    const Vec3 north = wind_from(5.0, 0.0), west = wind_from(5.0, 270.0);
    CHECK(north.x() == Approx(-5.0)); // a northerly blows south
    CHECK(north.y() == Approx(0.0).margin(1e-12));
    CHECK(west.y() == Approx(5.0)); // a westerly blows east
    CHECK(west.x() == Approx(0.0).margin(1e-12));
    for (double from = -720.0; from <= 720.0; from += 22.5) {
        const Vec3 w = wind_from(8.0, from);
        REQUIRE(w.z() == 0.0); // horizontal: the same vector in NED and the local frame
        REQUIRE(w.norm() == Approx(8.0));
        REQUIRE(std::abs(angle_diff(std::atan2(-w.y(), -w.x()), deg_to_rad(from))) < 1e-12);
    }
}
