#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "mms/core/random.hpp"

using mms::Rng;

TEST_CASE("same seed gives the same stream, different seeds or streams differ", "[core][random]")
{
    Rng a(42), b(42), c(43);
    std::vector<std::uint64_t> xa, xb, xc;
    for (int i = 0; i < 100; ++i) {
        xa.push_back(a());
        xb.push_back(b());
        xc.push_back(c());
    }
    CHECK(xa == xb);
    CHECK(xa != xc);
    CHECK(Rng::stream(7, 0)() != Rng::stream(7, 1)());
    CHECK(Rng::stream(7, 3)() == Rng::stream(7, 3)());
}

TEST_CASE("splitmix64, the seeder of every stream, matches the reference values", "[core][random]")
{
    // splitmix64 reference values for seed 0 (Vigna's splitmix64.c).
    std::uint64_t s = 0;
    CHECK(mms::splitmix64(s) == 0xE220A8397B1DCDAFULL);
    CHECK(mms::splitmix64(s) == 0x6E789E6AA1B965F4ULL);
    CHECK(mms::splitmix64(s) == 0x06C45D188009454FULL);
}

TEST_CASE("uniform draws are in range with the right moments", "[core][random]")
{
    Rng r(1);
    const int n = 200000;
    double sum = 0, sum2 = 0;
    double lo = 1, hi = 0;
    for (int i = 0; i < n; ++i) {
        const double u = r.uniform();
        REQUIRE(u >= 0.0);
        REQUIRE(u < 1.0);
        sum += u;
        sum2 += u * u;
        lo = std::min(lo, u);
        hi = std::max(hi, u);
    }
    const double mean = sum / n, var = sum2 / n - mean * mean;
    CHECK(mean == Approx(0.5).margin(0.005));          // sigma of the mean: 0.00065
    CHECK(var == Approx(1.0 / 12.0).margin(0.002));
    CHECK(lo < 1e-3);
    CHECK(hi > 1 - 1e-3);
    const double v = r.uniform(-3.0, 5.0);
    CHECK(v >= -3.0);
    CHECK(v < 5.0);
    CHECK(r.uniform(2.0, 2.0) == 2.0);
}

TEST_CASE("below(n) is unbiased over small ranges and never reaches n", "[core][random]")
{
    Rng r(9);
    std::vector<int> counts(7, 0);
    const int n = 70000;
    for (int i = 0; i < n; ++i) {
        const auto k = r.below(7);
        REQUIRE(k < 7);
        ++counts[k];
    }
    for (int c : counts) CHECK(c == Approx(n / 7.0).margin(5 * std::sqrt(n / 7.0)));
    CHECK(r.below(1) == 0);
}

TEST_CASE("normal draws have zero mean and unit variance", "[core][random]")
{
    Rng r(5);
    const int n = 200000;
    double sum = 0, sum2 = 0, sum4 = 0;
    for (int i = 0; i < n; ++i) {
        const double z = r.normal();
        REQUIRE(std::isfinite(z));
        sum += z;
        sum2 += z * z;
        sum4 += z * z * z * z;
    }
    CHECK(sum / n == Approx(0.0).margin(0.01));
    CHECK(sum2 / n == Approx(1.0).margin(0.01));
    CHECK(sum4 / n == Approx(3.0).margin(0.06)); // kurtosis of a Gaussian
    Rng a(5);
    CHECK(a.normal(10.0, 0.0) == 10.0);
}

TEST_CASE("Rng works with std algorithms", "[core][random]")
{
    static_assert(std::uniform_random_bit_generator<Rng>);
    std::vector<int> v{1, 2, 3, 4, 5, 6, 7, 8};
    auto w = v;
    Rng a(3), b(3);
    std::shuffle(v.begin(), v.end(), a);
    std::shuffle(w.begin(), w.end(), b);
    CHECK(v == w);
}
