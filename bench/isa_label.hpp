// bench/isa_label.hpp — which instruction set the batch kernels ran in a benchmark program:
// lanes::active_isa() (the widest this CPU supports, or the one MMS_ISA names) in the report's
// context as mms_isa, and as the label of each benchmark that runs them (isa_label()).
#pragma once

#include <benchmark/benchmark.h>

#include <cstdio>
#include <cstdlib>

#include "mms/dynamics/batch_math.hpp"

namespace mms::bench {

inline const char* isa_label() { return dynamics::lanes::to_string(dynamics::lanes::active_isa()); }

/// Registers the context entry before benchmark_main's Initialize; a bad MMS_ISA stops the
/// program here with one line naming the value and exit code 2.
inline const bool isa_in_context = [] {
    try {
        benchmark::AddCustomContext("mms_isa", isa_label());
    } catch (const mms::Error& e) {
        std::fprintf(stderr, "%s\n", e.what());
        std::exit(2);
    }
    return true;
}();

} // namespace mms::bench
