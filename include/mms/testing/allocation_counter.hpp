// mms/testing/allocation_counter.hpp — counts heap allocations for real (malloc, not only
// operator new: Eigen allocates through malloc), so a "no allocation in a rollout" check can fail.
// The counting itself is installed by <mms/testing/count_allocations.hpp>, included in exactly one
// .cpp of a test program; without it every measurement says "not measured" instead of passing.
#pragma once

#include <atomic>
#include <cstdint>
#include <optional>
#include <utility>

namespace mms::testing {

namespace detail {
inline std::atomic<std::int64_t>& allocation_calls() noexcept
{
    static std::atomic<std::int64_t> calls{0};
    return calls;
}
inline std::atomic<bool>& allocation_counter_installed() noexcept
{
    static std::atomic<bool> installed{false};
    return installed;
}
} // namespace detail

/// True when this program counts allocations (it includes count_allocations.hpp once).
[[nodiscard]] inline bool allocations_counted() noexcept
{
    return detail::allocation_counter_installed().load(std::memory_order_relaxed);
}

/// Heap allocations (malloc, calloc, realloc, aligned forms; operator new goes through malloc)
/// made so far by every thread of the program.
[[nodiscard]] inline std::int64_t allocation_count() noexcept
{
    return detail::allocation_calls().load(std::memory_order_relaxed);
}

/// Allocations made while `fn()` ran (by any thread: run it with the other threads idle), or
/// nullopt when the program does not count allocations.
template <class Fn>
[[nodiscard]] std::optional<std::int64_t> allocations_during(Fn&& fn)
{
    if (!allocations_counted()) {
        std::forward<Fn>(fn)();
        return std::nullopt;
    }
    const std::int64_t before = allocation_count();
    std::forward<Fn>(fn)();
    return allocation_count() - before;
}

} // namespace mms::testing
