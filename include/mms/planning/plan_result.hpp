// mms/planning/plan_result.hpp — the outcome of a planner run as a value: a status that says why
// it stopped, the path when one was found, and the search statistics. Shared by KA* and the
// grid baselines. Bad input is an mms::Error instead (see each planner).
#pragma once

#include <cstddef>
#include <string_view>

#include "mms/planning/path.hpp"

namespace mms::planning {

enum class PlanStatus {
    found,           ///< a path into the goal region
    exhausted,       ///< every reachable lattice cell expanded: no path on this lattice
    expansion_limit, ///< max_expansions reached first
    timeout,         ///< the optional time budget ran out first
};

constexpr std::string_view to_string(PlanStatus s) noexcept
{
    switch (s) {
    case PlanStatus::found: return "found";
    case PlanStatus::exhausted: return "exhausted";
    case PlanStatus::expansion_limit: return "expansion_limit";
    case PlanStatus::timeout: return "timeout";
    }
    return "unknown";
}

struct SearchStats {
    std::size_t expansions = 0; ///< nodes popped and expanded
    std::size_t generated = 0;  ///< successors proposed (before any pruning)
    std::size_t duplicates = 0; ///< successors dropped by duplicate detection
    std::size_t invalid = 0;    ///< successors dropped by the validity test
    double time_s = 0.0;        ///< wall time of the search
};

} // namespace mms::planning
