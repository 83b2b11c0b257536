// Mistake: minimize returns the best cost (double) instead of an OptimResult; checked by the
// contract kit. Expect: Optimizer named.
// expect-concept: Optimizer
#include "mms/testing/optimizer_contract.hpp"

struct PatternSearch {
    template <class F>
#ifdef MMS_CF_FIXED
    mms::optim::OptimResult
#else
    double
#endif
    minimize(F&&, const mms::optim::Bounds&, const Eigen::VectorXd&, const mms::optim::Budget&) const
    {
        return {};
    }
};

void use()
{
    (void)mms::testing::check_optimizer([](std::uint64_t) { return PatternSearch{}; });
}
