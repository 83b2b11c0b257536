// mms/core/error.hpp — the one way mms reports bad input: mms::Error (a std::runtime_error).
//
// Misuse and bad input (a malformed file, a NaN parameter, an out-of-range setting) throw
// mms::Error with a message that names the problem: the file, the line or field, the value.
// Outcomes that are merely unsuccessful (a goal that cannot be reached, an optimizer that runs out
// of budget) are not errors: they come back as result values with a status that says why.
#pragma once

#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>

namespace mms {

/// Thrown for bad input and misuse, never for an unsuccessful but well-posed search.
class Error : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

namespace detail {
template <class... Parts>
std::string concat(Parts&&... parts)
{
    std::ostringstream os;
    os.precision(17);
    (os << ... << std::forward<Parts>(parts));
    return os.str();
}
} // namespace detail

/// Throws mms::Error whose message is the streamed concatenation of `parts`.
/// Kept out of line (cold, noinline) so the checks stay cheap on the hot path.
template <class... Parts>
[[noreturn, gnu::cold, gnu::noinline]] void fail(Parts&&... parts)
{
    throw Error(detail::concat(std::forward<Parts>(parts)...));
}

/// Throws unless `value` is finite; `what` names the quantity in the message.
inline void require_finite(double value, const char* what)
{
    if (!std::isfinite(value)) [[unlikely]]
        fail(what, " must be finite, got ", value);
}

/// Throws unless `value > 0` and finite.
inline void require_positive(double value, const char* what)
{
    if (!(value > 0.0) || !std::isfinite(value)) [[unlikely]]
        fail(what, " must be positive and finite, got ", value);
}

} // namespace mms

/// Always-on precondition check: `MMS_CHECK(n > 0, "population size must be > 0, got ", n);`
#define MMS_CHECK(cond, ...)                                                                       \
    do {                                                                                           \
        if (!(cond)) [[unlikely]]                                                                  \
            ::mms::fail(__VA_ARGS__);                                                              \
    } while (false)
