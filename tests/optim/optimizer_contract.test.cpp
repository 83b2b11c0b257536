// The Optimizer contract (mms/optim/concepts.hpp), checked for every optimizer in one battery.
#include <catch2/catch.hpp>

#include <cmath>
#include <limits>
#include <type_traits>
#include <vector>

#include "factories.hpp"
#include "test_functions.hpp"

using namespace mms::optim;
using mms::test::AllFactories;

namespace {

/// Wraps a point objective, recording whether every column it was shown lay inside the bounds
/// and had its fixed coordinates exactly at their value.
struct Recording {
    Recording(const Bounds* b, double (*fn)(const Eigen::VectorXd&)) : bounds(b), f(fn) {}
    const Bounds* bounds;
    double (*f)(const Eigen::VectorXd&);
    std::int64_t seen = 0;
    std::int64_t outside = 0;
    std::int64_t calls = 0;
    Eigen::VectorXd x;

    void operator()(Eigen::Ref<const Eigen::MatrixXd> pop, Eigen::Ref<Eigen::VectorXd> cost)
    {
        ++calls;
        for (Eigen::Index j = 0; j < pop.cols(); ++j) {
            x = pop.col(j);
            if (!bounds->contains(x)) ++outside;
            cost[j] = f(x);
            ++seen;
        }
    }
};

Budget evals(std::int64_t n)
{
    return Budget::evaluations(n);
}

} // namespace

TEMPLATE_LIST_TEST_CASE("optimizer contract: result inside bounds and cost is the objective at x",
                        "[optim][contract]", AllFactories)
{
    INFO(TestType::name);
    const Bounds bounds(Eigen::Vector4d(-1.0, 0.5, -3.0, 2.0), Eigen::Vector4d(0.5, 0.5, -2.0, 4.0));
    // Sphere's optimum (shift_of: -0.73, -0.36, 0.01, 0.38) lies outside this box on three axes:
    // the optimizers press against the bounds the whole run.
    Recording rec(&bounds, mms::test::sphere);
    auto opt = TestType::make(7);
    const Eigen::VectorXd warm = Eigen::Vector4d(0.0, 0.5, -2.5, 3.0);
    const OptimResult r = opt.minimize(rec, bounds, warm, evals(3001));
    REQUIRE(r);
    CHECK(bounds.contains(r.x));
    CHECK(r.cost == mms::test::sphere(r.x)); // bit-identical: the value the objective returned
    CHECK(r.x[1] == 0.5);                    // zero-width coordinate stays fixed
    CHECK(rec.outside == 0);                 // every point ever evaluated was inside the box
    CHECK(r.evaluations == rec.seen);
    CHECK(r.evaluations <= 3001);
    CHECK(r.nan_count == 0);
    CHECK(r.cost < mms::test::sphere(warm)); // better than the warm start (which is scored)
    // The box optimum is the clip of the sphere optimum: the global searches get close in 3000
    // evaluations (Gaussian shooting is local around the warm start: it only has to improve).
    Eigen::VectorXd star(4);
    for (int i = 0; i < 4; ++i) star[i] = std::clamp(mms::test::shift_of(i), bounds.lower(i), bounds.upper(i));
    if constexpr (!std::is_same_v<TestType, mms::test::ShootingGaussian>)
        CHECK(r.cost - mms::test::sphere(star) < 0.2);
}

TEMPLATE_LIST_TEST_CASE("optimizer contract: same seed, bit-identical; another seed differs",
                        "[optim][contract]", AllFactories)
{
    INFO(TestType::name);
    const auto bounds = Bounds::uniform(4, -5.0, 5.0);
    auto f = make_batch_objective(mms::test::rastrigin);
    const auto a = TestType::make(3).minimize(f, bounds, Eigen::VectorXd(), evals(2000));
    const auto b = TestType::make(3).minimize(f, bounds, Eigen::VectorXd(), evals(2000));
    const auto c = TestType::make(4).minimize(f, bounds, Eigen::VectorXd(), evals(2000));
    CHECK(a.x == b.x);
    CHECK(a.cost == b.cost);
    CHECK(a.evaluations == b.evaluations);
    CHECK(a.generations == b.generations);
    CHECK(a.status == b.status);
    CHECK(a.x != c.x);
}

TEMPLATE_LIST_TEST_CASE("optimizer contract: 1 thread and 2 threads give the same result",
                        "[optim][contract][threads]", AllFactories)
{
    INFO(TestType::name);
    const auto bounds = Bounds::uniform(6, -5.0, 5.0);
    mms::ThreadPool one(1), two(2);
    auto f1 = make_batch_objective(mms::test::rosenbrock, one);
    auto f2 = make_batch_objective(mms::test::rosenbrock, two);
    const Eigen::VectorXd warm = Eigen::VectorXd::Constant(6, 0.5);
    const auto a = TestType::make(11).minimize(f1, bounds, warm, evals(3000));
    const auto b = TestType::make(11).minimize(f2, bounds, warm, evals(3000));
    CHECK(a.x == b.x);
    CHECK(a.cost == b.cost);
    CHECK(a.evaluations == b.evaluations);
}

TEMPLATE_LIST_TEST_CASE("optimizer contract: NaN and inf costs are worst, counted, never chosen",
                        "[optim][contract][nan]", AllFactories)
{
    INFO(TestType::name);
    const auto bounds = Bounds::uniform(3, -2.0, 2.0);
    // NaN on half the box (x0 > 0), +inf on a quarter: the finite part still has its minimum.
    auto f = make_batch_objective([](const Eigen::VectorXd& x) {
        if (x[0] > 0.0) return std::numeric_limits<double>::quiet_NaN();
        if (x[1] > 1.0) return std::numeric_limits<double>::infinity();
        return mms::test::sphere(x);
    });
    const auto r = TestType::make(5).minimize(f, bounds, Eigen::Vector3d(0.2, 0.0, 0.0), evals(2000));
    REQUIRE(r);
    CHECK(std::isfinite(r.cost));
    CHECK(r.x[0] <= 0.0);
    CHECK(r.nan_count > 0);
    CHECK(r.cost == mms::test::sphere(r.x));
    CHECK(r.evaluations <= 2000);

    auto all_nan = make_batch_objective([](const Eigen::VectorXd&) { return std::nan(""); });
    const auto z = TestType::make(5).minimize(all_nan, bounds, Eigen::VectorXd(), evals(500));
    CHECK_FALSE(z);
    CHECK(z.status == OptimStatus::no_finite_cost);
    CHECK(z.nan_count == z.evaluations);
    CHECK(z.evaluations > 0);
    CHECK(bounds.contains(z.x));
}

TEMPLATE_LIST_TEST_CASE("optimizer contract: zero budget and degenerate input", "[optim][contract]",
                        AllFactories)
{
    INFO(TestType::name);
    const auto bounds = Bounds::uniform(3, -1.0, 1.0);
    Recording rec(&bounds, mms::test::sphere);
    auto opt = TestType::make(1);

    // No evaluation allowed: the warm start, clipped into the box, unscored.
    const auto z = opt.minimize(rec, bounds, Eigen::Vector3d(0.5, 3.0, -0.25), evals(0));
    CHECK_FALSE(z);
    CHECK(z.status == OptimStatus::not_evaluated);
    CHECK(z.evaluations == 0);
    CHECK(rec.calls == 0);
    CHECK(z.x == Eigen::Vector3d(0.5, 1.0, -0.25));

    // All coordinates fixed: the only point is the box itself.
    const Bounds point(Eigen::Vector3d(0.2, -0.3, 0.4), Eigen::Vector3d(0.2, -0.3, 0.4));
    Recording rp(&point, mms::test::sphere);
    const auto p = opt.minimize(rp, point, Eigen::VectorXd(), evals(300));
    REQUIRE(p);
    CHECK(p.x == Eigen::Vector3d(0.2, -0.3, 0.4));
    CHECK(rp.outside == 0);

    // An evaluation budget that is not a multiple of any batch size is honoured exactly or less.
    Recording r7(&bounds, mms::test::sphere);
    const auto e = opt.minimize(r7, bounds, Eigen::VectorXd(), evals(7));
    CHECK(e.evaluations <= 7);
    CHECK(r7.seen == e.evaluations);

    // Bad input is an mms::Error, not a crash.
    CHECK_THROWS_AS(opt.minimize(rec, bounds, Eigen::Vector2d(0.0, 0.0), evals(10)), mms::Error);
    CHECK_THROWS_AS(opt.minimize(rec, bounds, Eigen::Vector3d(0.0, std::nan(""), 0.0), evals(10)), mms::Error);
    Budget bad;
    bad.max_evaluations = -1;
    CHECK_THROWS_AS(opt.minimize(rec, bounds, Eigen::VectorXd(), bad), mms::Error);
}

TEMPLATE_LIST_TEST_CASE("optimizer contract: the target cost and the deadline stop the run",
                        "[optim][contract]", AllFactories)
{
    INFO(TestType::name);
    const auto bounds = Bounds::uniform(2, -5.0, 5.0);
    auto f = make_batch_objective(mms::test::sphere);
    Budget b = evals(100000);
    b.target_cost = 0.5;
    const auto r = TestType::make(2).minimize(f, bounds, Eigen::VectorXd(), b);
    REQUIRE(r);
    CHECK(r.status == OptimStatus::target_reached);
    CHECK(r.cost <= 0.5);
    CHECK(r.evaluations < 100000);

    Budget late = evals(1000000);
    late.deadline = Budget::Clock::now(); // already passed: the first batch only
    const auto d = TestType::make(2).minimize(f, bounds, Eigen::VectorXd(), late);
    CHECK(d.status == OptimStatus::deadline);
    CHECK(d.evaluations <= 200);
}

TEST_CASE("AnyOptimizer picks an optimizer at run time and gives that optimizer's result",
          "[optim][contract]")
{
    const auto bounds = Bounds::uniform(3, -5.0, 5.0);
    auto f = make_batch_objective(mms::test::sphere);
    std::vector<AnyOptimizer> menu{mms::test::GaSbx::make(9), mms::test::Cem::make(9),
                                   mms::test::ShootingUniform::make(9)};
    const auto direct_ga = mms::test::GaSbx::make(9).minimize(f, bounds, Eigen::VectorXd(), evals(1000));
    const auto direct_cem = mms::test::Cem::make(9).minimize(f, bounds, Eigen::VectorXd(), evals(1000));
    AnyOptimizer copy = menu[1]; // value semantics: a copy is an independent optimizer
    const auto a = menu[0].minimize(f, bounds, Eigen::VectorXd(), evals(1000));
    const auto b = copy.minimize(f, bounds, Eigen::VectorXd(), evals(1000));
    CHECK(a.x == direct_ga.x);
    CHECK(a.evaluations == direct_ga.evaluations);
    CHECK(b.x == direct_cem.x);
    CHECK(b.cost == direct_cem.cost);
}
