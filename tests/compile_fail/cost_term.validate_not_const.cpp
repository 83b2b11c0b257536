// Mistake: an NMPC cost term whose weight check validate() is not const. Before the optional
// capabilities were named, the cost (which validates its terms through const references, before
// every solve) silently never called it, so a negative weight flew. Expect: ValidatedTerm named.
// expect-concept: ValidatedTerm
#include "mms/control/cost_terms.hpp"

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
    const mms::control::CostSum<AltitudeHold, mms::control::PositionTracking> cost;
    cost.validate();
}
