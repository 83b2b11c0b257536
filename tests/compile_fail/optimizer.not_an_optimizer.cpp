// Mistake: an "optimizer" whose minimize takes a point function, stored in an AnyOptimizer.
// Expect: Optimizer named (with the minimize signature it needs).
// expect-concept: Optimizer
#include "mms/optim/any_optimizer.hpp"

struct PatternSearch {
#ifdef MMS_CF_FIXED
    template <class F>
    mms::optim::OptimResult minimize(F&&, const mms::optim::Bounds& b, const Eigen::VectorXd&,
                                     const mms::optim::Budget&)
    {
        return {b.lower()};
    }
#else
    mms::optim::OptimResult minimize(double (*f)(const Eigen::VectorXd&), const mms::optim::Bounds& b)
    {
        (void)f;
        return {b.lower()};
    }
#endif
};

void use()
{
    mms::optim::AnyOptimizer any = PatternSearch{};
    (void)any;
}
