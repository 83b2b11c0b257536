// Mistake: an NMPC cost term whose weight check validate() is not const. Before the optional
// capabilities were named, the NMPC (which validates through a const reference) silently never
// called it, so a negative weight flew. Expect: ValidatedTerm named.
// expect-concept: ValidatedTerm
#include "mms/control/nmpc.hpp"
#include "mms/optim/genetic_algorithm.hpp"

struct AltitudeHold {
    double weight = 1.0;
    double stage(const mms::control::Stage& s) const
    {
        return weight * std::abs(s.flight.position_ned.z() - s.ref.position_ned.z());
    }
#ifdef MMS_CF_FIXED
    void validate() const { MMS_CHECK(weight >= 0.0, "AltitudeHold: weight must be >= 0, got ", weight); }
#else
    void validate() { MMS_CHECK(weight >= 0.0, "AltitudeHold: weight must be >= 0, got ", weight); }
#endif
};

void use()
{
    mms::control::NmpcSettings settings;
    settings.slope_lower = Eigen::Vector3d::Constant(-1.0);
    settings.slope_upper = Eigen::Vector3d::Constant(1.0);
    mms::control::Nmpc ctl(mms::dynamics::PointMass{}, mms::optim::GeneticAlgorithm<>{}, AltitudeHold{}, settings);
    (void)ctl;
}
