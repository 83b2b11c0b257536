// mms/control/cost_terms.hpp — the NMPC cost (paper eq. 10-11): J = integral over T_p of
// e^T Q e + u^T R u, built from composable `CostTerm`s, each scoring one predicted step against
// the reference point of the same time: 3-D position (eq. 11, Q diagonal), course/climb,
// airspeed hold, sideslip, rate and attitude bounds as penalties, command effort and slope (R),
// terrain clearance as a barrier. A user's term (e.g. sense & avoid's feature term) joins through
// the concept (CostTerm and its optional forms: control/concepts.hpp), with no edit to the
// controller. CostSum composes terms with typed access, so a caller can change one term's weights
// between solves. A term may also score a whole block of
// candidates at one step (StageBlock, BatchCostTerm: what depends on the reference alone computed
// once per block; what two terms take of the same sample, once for both: SharedSampleValues); the
// NMPC adapts a term that has only the per-stage form, so both join alike.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <concepts>
#include <cstddef>
#include <limits>
#include <span>
#include <string>
#include <tuple>
#include <type_traits>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "mms/control/concepts.hpp"
#include "mms/control/flight_sample.hpp"
#include "mms/core/angles.hpp"
#include "mms/core/error.hpp"
#include "mms/control/reference_window.hpp"
#include "mms/terrain/elevation_grid.hpp"

namespace mms::control {

/// One predicted step k (1..steps) of one candidate, as the cost terms see it. `control` is the
/// command applied over the step that ended at k, `slope` the segment slope in force then.
/// Terms must be pure functions of the Stage (they are called concurrently from several threads).
struct Stage {
    int k = 0;             ///< step index, 1..steps
    int steps = 0;         ///< steps in the horizon
    double t_s = 0.0;      ///< absolute (loop) time of the step
    double dt = 0.0;       ///< integration step, s (the NMPC multiplies each stage cost by it)
    const FlightSample& flight;
    std::span<const double> state;   ///< the model's raw state (for model-specific terms)
    std::span<const double> control;
    std::span<const double> slope;
    const ReferencePoint& ref;
};

/// What a term may read once at the start of a solve (before any stage is scored): the
/// measured flight state, the command applied at that instant and the solve's reference window
/// (points[k] is stage k's reference; empty when the caller has none).
struct SolveStart {
    double t_s = 0.0;
    const FlightSample& flight;
    std::span<const double> command;
    std::span<const ReferencePoint> reference = {};
};

/// An angle's sine and cosine (std::sin and std::cos, which g++ merges into one sincos call: the
/// same bits as each alone). Of a reference point's course, what the path-relative terms take of
/// it: the NMPC takes them once per solve and step (StageBlock::course_trig), where each block of
/// candidates took them once per term, step and block (with the receding weight set, 8 libm calls
/// per step, block and generation, for 41 values per solve). Of a sample's bank, what two terms
/// take of it (SharedSampleValues).
struct SinCos {
    double sin = 0.0, cos = 1.0;
    [[nodiscard]] static SinCos of(double angle) noexcept { return {std::sin(angle), std::cos(angle)}; }
};

class SharedSampleValues;

/// Step k (1..steps) of a block of candidates that share the solve's time grid and reference:
/// candidate c's flight sample is flight[c], its raw state, command and slope the c-th column
/// (column-major, state_dim and control_dim rows) of state, control and slope. `stage(c)` is the
/// Stage a per-stage term sees for candidate c.
struct StageBlock {
    int k = 0;
    int steps = 0;
    double t_s = 0.0;
    double dt = 0.0;
    std::span<const FlightSample> flight;
    const double* state = nullptr;
    const double* control = nullptr;
    const double* slope = nullptr;
    std::size_t state_dim = 0, control_dim = 0;
    const ReferencePoint& ref;
    const SinCos* course_trig = nullptr; ///< SinCos::of(ref.course), or null: the terms take it
    /// What several terms take of the same sample, computed once for the block on first use
    /// (CostSum's batch form provides it); null: a term that reads it makes its own.
    SharedSampleValues* shared = nullptr;

    [[nodiscard]] std::size_t size() const noexcept { return flight.size(); }
    [[nodiscard]] std::span<const double> control_of(std::size_t c) const noexcept
    {
        return {control + c * control_dim, control_dim};
    }
    [[nodiscard]] std::span<const double> slope_of(std::size_t c) const noexcept
    {
        return {slope + c * control_dim, control_dim};
    }
    [[nodiscard]] Stage stage(std::size_t c) const noexcept
    {
        return Stage{k, steps, t_s, dt, flight[c], {state + c * state_dim, state_dim}, control_of(c), slope_of(c), ref};
    }
    /// Candidates c0 .. c0 + n - 1 as a block of their own, with the shared values `s`.
    [[nodiscard]] StageBlock part(std::size_t c0, std::size_t n, SharedSampleValues* s) const noexcept
    {
        return StageBlock{k,
                          steps,
                          t_s,
                          dt,
                          flight.subspan(c0, n),
                          state + c0 * state_dim,
                          control + c0 * control_dim,
                          slope + c0 * control_dim,
                          state_dim,
                          control_dim,
                          ref,
                          course_trig,
                          s};
    }
};

/// What a hard constraint protects (a term's `hard_constraint`): the NMPC's fallback names the
/// kinds it had to violate. Bits of a mask (ConstraintMask), so "terrain+obstacle" is one value.
enum class ConstraintKind : unsigned {
    terrain = 1u,  ///< TerrainClearance: below min_clearance_m
    obstacle = 2u, ///< FeatureTerm: inside the obstacle's radius
    other = 4u,    ///< a user's hard term
};
using ConstraintMask = unsigned;
/// Not a constraint: a candidate whose cost stayed non-finite with every hard term softened (its
/// rollout diverged, or a term returns +inf without violation()): nothing to rank it by.
inline constexpr ConstraintMask unscored_mask = 8u;
[[nodiscard]] constexpr ConstraintMask mask_of(ConstraintKind k) noexcept { return static_cast<ConstraintMask>(k); }

/// "terrain", "obstacle", "terrain+obstacle", ... ("none" for 0).
[[nodiscard]] inline std::string constraint_names(ConstraintMask m)
{
    std::string out;
    const auto add = [&](ConstraintMask bit, const char* name) {
        if (!(m & bit)) return;
        if (!out.empty()) out += '+';
        out += name;
    };
    add(mask_of(ConstraintKind::terrain), "terrain");
    add(mask_of(ConstraintKind::obstacle), "obstacle");
    add(mask_of(ConstraintKind::other), "other");
    add(unscored_mask, "unscored");
    return out.empty() ? "none" : out;
}

/// One stage scored with the hard terms softened: the ordinary (finite) part and the violation
/// depth (m) with the kinds violated.
struct SoftStageCost {
    double cost = 0.0;
    double violation = 0.0;
    ConstraintMask kinds = 0;
};

template <CostTerm... Terms>
class CostSum;

namespace detail {
template <class T>
inline constexpr bool is_cost_sum = false;
template <class... Ts>
inline constexpr bool is_cost_sum<CostSum<Ts...>> = true;

/// Adds term t's softened stage to acc: a violated hard term adds its depth, not its +inf.
template <class T>
void add_soft_stage(const T& t, const Stage& s, SoftStageCost& acc)
{
    static_assert(!PartialSoftConstraint<T>,
                  "cost term: a hard term needs both `static constexpr ConstraintKind hard_constraint` and "
                  "`double violation(const Stage&) const` (SoftConstraint): one is missing or misspelled");
    if constexpr (is_cost_sum<T>) {
        const SoftStageCost inner = t.soft_stage(s);
        acc.cost += inner.cost, acc.violation += inner.violation, acc.kinds |= inner.kinds;
    } else {
        if constexpr (SoftConstraint<T>) {
            const double v = static_cast<double>(t.violation(s));
            if (v > 0.0) {
                acc.violation += v;
                acc.kinds |= mask_of(T::hard_constraint);
                return;
            }
        }
        acc.cost += static_cast<double>(t.stage(s));
    }
}

inline void check_weight(double w, const char* what)
{
    MMS_CHECK(!std::isnan(w) && w >= 0.0, what, " must be >= 0 (inf allowed), got ", w);
}
template <class T>
void validate_term(const T& t)
{
    static_assert(!DeclaresValidate<T> || ValidatedTerm<T>,
                  "cost term: validate must be `void validate() const` (ValidatedTerm, mms/control/concepts.hpp): "
                  "not const or takes arguments, so the weights would never be checked");
    if constexpr (ValidatedTerm<T>) t.validate();
}
/// w * e^2 with w = inf and e = 0 counted as 0 (an infinite weight forbids, it does not poison).
inline double weighted_square(double w, double e) noexcept { return e == 0.0 ? 0.0 : w * e * e; }
template <class T>
void begin_solve_term(T& t, const SolveStart& s)
{
    static_assert(!DeclaresBeginSolve<T> || BeginsSolve<T>,
                  "cost term: begin_solve must be `void begin_solve(const SolveStart&)` (BeginsSolve, "
                  "mms/control/concepts.hpp): mistyped, so it would never be called");
    if constexpr (BeginsSolve<T>) t.begin_solve(s);
}

/// Adds term t's stage cost of every candidate of the block to acc: its batch form, or its
/// per-stage form candidate by candidate (a term written before the batch form, or a user's).
template <class T>
void add_stage_costs(const T& t, const StageBlock& b, std::span<double> acc)
{
    static_assert(
        !PartialBatchCostTerm<T>,
        "cost term: add_stage_costs must be `void add_stage_costs(const StageBlock&, std::span<double>) const` "
        "(BatchCostTerm): misspelled or mistyped");
    if constexpr (BatchCostTerm<T>)
        t.add_stage_costs(b, acc);
    else
        for (std::size_t c = 0; c < b.size(); ++c) acc[c] += static_cast<double>(t.stage(b.stage(c)));
}
/// The batch form of a term whose per-candidate cost is `cost(flight_sample, c)`: the loop the
/// terms share (what the term hoisted out of it is captured by `cost`).
template <class F>
void add_each(const StageBlock& b, std::span<double> acc, F&& cost)
{
    for (std::size_t c = 0; c < b.size(); ++c) acc[c] += cost(b.flight[c], c);
}
} // namespace detail

/// The axes PositionTracking weighs the error in.
enum class PositionAxes : int {
    ned = 0,  ///< north, east, down (the paper's eq. 11)
    path = 1, ///< along the reference's course, across it (to the right), down: a contouring split
};

/// Eq. 10-11 position part: Q-weighted squared error to the reference point, in NED axes or in
/// the path's (along, across, down). Why the path's: in wind the reference's timing is an
/// estimate (re-timed from the estimated ground speed), so an along-track error is a clock error
/// more than a tracking one, while the across-track error is the distance to the path's tangent
/// at the reference point whatever the timing; weighing them apart lets the across-track weight
/// grow without the NMPC chasing the clock (measured: docs/wind_matrix.md).
struct PositionTracking {
    Vec3 weight = Vec3(1.0, 1.0, 1.0);
    PositionAxes axes = PositionAxes::ned;
    void validate() const
    {
        for (int i = 0; i < 3; ++i) detail::check_weight(weight[i], "PositionTracking: weight");
    }
    /// The reference course's cosine and sine (the path axes): what the batch form takes once
    /// per block where stage() takes it per candidate.
    struct PathAxes {
        double cos_course = 1.0, sin_course = 0.0;
    };
    [[nodiscard]] PathAxes path_axes(const ReferencePoint& ref, const SinCos* trig = nullptr) const noexcept
    {
        if (axes != PositionAxes::path) return {};
        const SinCos t = trig ? *trig : SinCos::of(ref.course);
        return {t.cos, t.sin};
    }
    double stage(const Stage& s) const noexcept { return cost(s.flight, s.ref, path_axes(s.ref)); }
    void add_stage_costs(const StageBlock& b, std::span<double> acc) const noexcept
    {
        const PathAxes a = path_axes(b.ref, b.course_trig);
        detail::add_each(b, acc, [&](const FlightSample& f, std::size_t) { return cost(f, b.ref, a); });
    }
    /// The stage cost with the path axes `a` of `ref` (path_axes(ref)).
    double cost(const FlightSample& f, const ReferencePoint& ref, const PathAxes& a) const noexcept
    {
        Vec3 e = f.position_ned - ref.position_ned;
        if (axes == PositionAxes::path)
            e = Vec3(a.cos_course * e.x() + a.sin_course * e.y(), -a.sin_course * e.x() + a.cos_course * e.y(), e.z());
        return detail::weighted_square(weight.x(), e.x()) + detail::weighted_square(weight.y(), e.y()) +
               detail::weighted_square(weight.z(), e.z());
    }
};

namespace detail {
// Bounded bends: a large offset (an avoidance manoeuvre) is the supervisor's business, and the
// Aerosonde climbs only ~2-4 deg (the envelope), so more would only be a wish.
inline constexpr double max_course_bend_rad = 0.3, max_climb_bend_rad = 0.05;

/// The reference's course, climb and airspeed bent towards the reference point so that the
/// offset decays over `tau_s` (0: the path's own values). Over a 1 s horizon the position term
/// alone barely sees an offset (the aircraft cannot move it within the horizon), so the strong
/// course/climb terms would otherwise hold a parallel track metres away: the steady bias of the
/// tracking. What depends on the reference point alone (the course's sine and cosine, the reach)
/// is taken once here: per stage, or per block of candidates in the terms' batch forms.
struct ConvergingReference {
    const ReferencePoint& ref;
    double tau_s;
    double sin_course = 0.0, cos_course = 0.0, reach = 0.0;
    /// The air-relative climb angle over the ground one along the reference, V_g / V_a: the path's
    /// vertical speed V_g sin(gamma) flown at the airspeed V_a climbs asin(V_g sin(gamma) / V_a)
    /// through the air mass, which pitch minus alpha measures (gamma V_g / V_a at the Aerosonde's
    /// few degrees: 0.2 % off at 6 deg in a 40 % tailwind). 1 in still air, and where the
    /// reference gives no ground speed or airspeed. Without it the pitch
    /// term asks a tailwind climb for too little pitch and a headwind one for too much, and holds
    /// the height off the path (steady 8 m/s from 270 deg: 0.40 m RMS height against L1/TECS's
    /// 0.27 m, whose TECS converts the climb alike, docs/wind_matrix.md).
    double air_climb_ratio = 1.0;

    ConvergingReference(const ReferencePoint& r, double tau) noexcept : ConvergingReference(r, tau, nullptr) {}
    /// With the reference course's sine and cosine given (StageBlock::course_trig; null: taken here).
    ConvergingReference(const ReferencePoint& r, double tau, const SinCos* trig) noexcept
        : ref(r), tau_s(tau),
          air_climb_ratio(r.ground_speed > 0.0 && r.airspeed > 0.0 ? r.ground_speed / r.airspeed : 1.0)
    {
        if (!on()) return;
        const SinCos t = trig ? *trig : SinCos::of(r.course);
        sin_course = t.sin;
        cos_course = t.cos;
        reach = std::max(r.airspeed, 1.0) * tau;
    }
    [[nodiscard]] bool on() const noexcept { return tau_s > 0.0; }

    /// How far below the reference point a position is (m; > 0: below), and how far right of its
    /// course: the offsets the climb and course bends close.
    [[nodiscard]] double below(const Vec3& position_ned) const noexcept
    {
        return position_ned.z() - ref.position_ned.z();
    }
    [[nodiscard]] double right_of(const Vec3& position_ned) const noexcept
    {
        const Vec3 e = position_ned - ref.position_ned;
        return -sin_course * e.x() + cos_course * e.y();
    }
    /// out[i] = clamp(atan(offset[i] / reach), -max_rad, max_rad) for i < n (on): the bends of n
    /// offsets at once, the atan as the lanes' atan2(offset, reach) (dynamics::lanes::atan2_array,
    /// to 3 ulp of std::atan: libm's atan was 13 % of a solve with the receding weights). The same
    /// bits for an offset taken alone or in a block, so stage() and the batch forms agree.
    void bends(const double* offset, double max_rad, double* out, std::size_t n) const
    {
        dynamics::lanes::atan2_array(offset, reach, out, n);
        for (std::size_t i = 0; i < n; ++i) out[i] = std::clamp(out[i], -max_rad, max_rad);
    }
    /// bends() of one offset.
    [[nodiscard]] double bend_of(double offset, double max_rad) const
    {
        double bend;
        bends(&offset, max_rad, &bend, 1);
        return bend;
    }
    /// The climb's bend at a position (0 when off): the one atan both the course/climb and the
    /// pitch terms take of it (SharedSampleValues::climb_bends computes it once for both).
    [[nodiscard]] double climb_bend(const Vec3& position_ned) const
    {
        return on() ? bend_of(below(position_ned), max_climb_bend_rad) : 0.0;
    }
    /// The course's bend at a position (0 when off), as climb_bend() (the course is bent by minus it).
    [[nodiscard]] double course_bend(const Vec3& position_ned) const
    {
        return on() ? bend_of(right_of(position_ned), max_course_bend_rad) : 0.0;
    }
    /// The climb bent by `bend` (climb_bend() of the position): AttitudeTracking's pitch reference.
    [[nodiscard]] double climb(double bend) const noexcept { return on() ? ref.climb + bend : ref.climb; }
    /// The course and climb, bent by `course_bend` and `climb_bend` (course_bend() and
    /// climb_bend() of the same position).
    [[nodiscard]] std::pair<double, double> course_climb(double course_bend, double climb_bend) const noexcept
    {
        if (!on()) return {ref.course, ref.climb};
        return {ref.course - course_bend, climb(climb_bend)};
    }
    /// The airspeed that closes the along-track offset over tau_s: the along-track counterpart.
    /// The position term sees a timing lag as little as an offset within a 1 s horizon, so
    /// holding the reference speed alone lets a lag built in a turn persist (measured: metres of
    /// along-track error at 10 Hz).
    [[nodiscard]] double airspeed(const Vec3& position_ned) const noexcept
    {
        if (!on()) return ref.airspeed;
        const Vec3 e = ref.position_ned - position_ned;
        const double ahead = cos_course * e.x() + sin_course * e.y(); // > 0: behind it
        // ~10% of the Aerosonde's cruise: inside the envelope's speed band, so the bend stays flyable.
        constexpr double max_speed_bend_mps = 2.0;
        return ref.airspeed + std::clamp(ahead / tau_s, -max_speed_bend_mps, max_speed_bend_mps);
    }
};
} // namespace detail

/// What several built-in terms take of the same sample of a block of at most `capacity`
/// candidates, each value computed for the whole block the first time a term asks for it and
/// read by the others: the bank's sine and cosine (AttitudeTracking's re-centred pitch offset,
/// RateLimits' reference turn) and the converging climb's bend (CourseClimbTracking's climb and
/// AttitudeTracking's pitch reference: one atan each). The same call on the same sample, so the
/// same bits as stage() taking its own; libm was 36 % of the receding set's solve, and these
/// calls taken twice about a third of it. CostSum's batch form gives one to each chunk of its
/// block (detail::with_shared_values), which its terms share; a term scored alone makes its own.
class SharedSampleValues {
public:
    static constexpr std::size_t capacity = 64;

    /// The sine and cosine of each candidate's bank, flight[c].phi (bank_sin_cos(): the sample's
    /// own, else one sincos call each).
    [[nodiscard]] const double* bank_sin(std::span<const FlightSample> flight) noexcept
    {
        fill_bank(flight);
        return bank_sin_.data();
    }
    [[nodiscard]] const double* bank_cos(std::span<const FlightSample> flight) noexcept
    {
        fill_bank(flight);
        return bank_cos_.data();
    }
    /// conv.climb_bend(flight[c].position_ned) of each candidate c (0 with the bend off; recomputed
    /// when asked with another bend: a term with its own convergence time).
    [[nodiscard]] const double* climb_bends(const detail::ConvergingReference& conv,
                                            std::span<const FlightSample> flight)
    {
        if (!(bend_reach_ == conv.reach && bend_ref_down_ == conv.ref.position_ned.z())) {
            if (conv.on()) {
                for (std::size_t c = 0; c < flight.size(); ++c) climb_bend_[c] = conv.below(flight[c].position_ned);
                conv.bends(climb_bend_.data(), detail::max_climb_bend_rad, climb_bend_.data(), flight.size());
            } else {
                std::fill_n(climb_bend_.begin(), flight.size(), 0.0);
            }
            bend_reach_ = conv.reach, bend_ref_down_ = conv.ref.position_ned.z();
        }
        return climb_bend_.data();
    }
    /// conv.course_bend(flight[c].position_ned) of each candidate c (0 with the bend off), into
    /// `out` (flight.size() values): one term reads it, so it is not kept.
    static void course_bends(const detail::ConvergingReference& conv, std::span<const FlightSample> flight, double* out)
    {
        if (!conv.on()) {
            std::fill_n(out, flight.size(), 0.0);
            return;
        }
        for (std::size_t c = 0; c < flight.size(); ++c) out[c] = conv.right_of(flight[c].position_ned);
        conv.bends(out, detail::max_course_bend_rad, out, flight.size());
    }

private:
    void fill_bank(std::span<const FlightSample> flight) noexcept
    {
        if (bank_filled_) return;
        for (std::size_t c = 0; c < flight.size(); ++c) {
            const auto [sin_phi, cos_phi] = bank_sin_cos(flight[c]);
            bank_sin_[c] = sin_phi, bank_cos_[c] = cos_phi;
        }
        bank_filled_ = true;
    }
    bool bank_filled_ = false;
    double bend_reach_ = std::numeric_limits<double>::quiet_NaN(), bend_ref_down_ = 0.0; ///< NaN: none
    // Left uninitialised: written before they are read, and a chunk's are filled only if asked for.
    std::array<double, capacity> bank_sin_, bank_cos_, climb_bend_;
};

namespace detail {
/// f(part, part_acc) over b in parts that carry shared values: b whole when it brings its own (an
/// enclosing CostSum's), else chunks of at most SharedSampleValues::capacity, each its own.
template <class F>
void with_shared_values(const StageBlock& b, std::span<double> acc, F&& f)
{
    if (b.shared && b.size() <= SharedSampleValues::capacity) return f(b, acc);
    for (std::size_t c0 = 0; c0 < b.size(); c0 += SharedSampleValues::capacity) {
        const std::size_t n = std::min(SharedSampleValues::capacity, b.size() - c0);
        SharedSampleValues shared;
        f(b.part(c0, n, &shared), acc.subspan(c0, n));
    }
}
} // namespace detail

/// Course and climb angle (of the ground velocity) against the reference's, rad^2;
/// `convergence_time_s` > 0 bends them towards the reference point (see converging_course_climb).
struct CourseClimbTracking {
    double course_weight = 0.0, climb_weight = 0.0;
    double convergence_time_s = 0.0;
    void validate() const
    {
        detail::check_weight(course_weight, "CourseClimbTracking: course_weight");
        detail::check_weight(climb_weight, "CourseClimbTracking: climb_weight");
        detail::check_weight(convergence_time_s, "CourseClimbTracking: convergence_time_s");
    }
    double stage(const Stage& s) const
    {
        const detail::ConvergingReference conv(s.ref, convergence_time_s);
        return cost(s.flight, conv, conv.course_bend(s.flight.position_ned), conv.climb_bend(s.flight.position_ned));
    }
    void add_stage_costs(const StageBlock& b, std::span<double> acc) const
    {
        const detail::ConvergingReference conv(b.ref, convergence_time_s, b.course_trig);
        detail::with_shared_values(b, acc, [&](const StageBlock& part, std::span<double> part_acc) {
            const double* bends = part.shared->climb_bends(conv, part.flight);
            std::array<double, SharedSampleValues::capacity> course_bends;
            SharedSampleValues::course_bends(conv, part.flight, course_bends.data());
            detail::add_each(part, part_acc, [&](const FlightSample& f, std::size_t c) {
                return cost(f, conv, course_bends[c], bends[c]);
            });
        });
    }
    /// The stage cost with the course and climb bends `course_bend` and `climb_bend`
    /// (conv.course_bend() and conv.climb_bend() of the sample's position).
    double cost(const FlightSample& f, const detail::ConvergingReference& conv, double course_bend,
                double climb_bend) const noexcept
    {
        const auto [course, climb] = ground_course_climb(f);
        const auto [course_ref, climb_ref] = conv.course_climb(course_bend, climb_bend);
        return detail::weighted_square(course_weight, angle_diff(course, course_ref)) +
               detail::weighted_square(climb_weight, climb - climb_ref);
    }
};

/// Attitude against the reference's (eq. 10's Q on phi and theta): the coordinated bank of the
/// path's turn, phi* = atan(V chi_dot / g), and theta* = gamma + pitch_offset (the trim angle of
/// attack). With a 1 s horizon this is what keeps the prediction from ending in a bank or pitch
/// the next solve cannot take back (the paper weights the whole state, eq. 18).
/// A fixed pitch offset is a steady tracking bias wherever the trim alpha differs from it (other
/// speed, altitude, bank): the climb term then settles against the pitch term, and the position
/// term, weak over a 1 s horizon, leaves metres of altitude offset (2-5 m on the Aerosonde).
/// `offset_from_measured_alpha` re-centres the offset on the measured alpha at every solve, so
/// the pitch term asks for theta - alpha = gamma*, which steady flight on the path satisfies.
struct AttitudeTracking {
    double bank_weight = 0.0, pitch_weight = 0.0;
    double pitch_offset_rad = 0.0;
    double gravity = 9.81;
    bool offset_from_measured_alpha = false;
    double convergence_time_s = 0.0; ///< pitch about the converging climb (CourseClimbTracking's)
    /// The bank reference of each point of the solve's window (begin_solve): the coordinated bank
    /// of the ground track's turn, atan(ground speed x course rate / g), with the speed and
    /// turn rate it came from (and, for all of them, the gravity): it depends on the reference
    /// alone, and one atan per candidate and stage was 9 % of an NMPC solve at the paper's
    /// settings (sampled). A stage whose point is not the cached one (a term scored outside a
    /// solve) computes it.
    struct BankRef {
        double ground_speed, course_rate, bank;
    };
    std::vector<BankRef> bank_refs = {};
    double bank_refs_gravity = 0.0;
    void begin_solve(const SolveStart& s)
    {
        if (offset_from_measured_alpha && std::isfinite(s.flight.alpha)) pitch_offset_rad = s.flight.alpha;
        bank_refs.clear();
        bank_refs_gravity = gravity;
        for (const auto& p : s.reference)
            bank_refs.push_back(
                {ground_speed_of(p), p.course_rate, coordinated_bank(ground_speed_of(p), p.course_rate)});
    }
    double coordinated_bank(double ground_speed, double course_rate) const noexcept
    {
        return std::atan(ground_speed * course_rate / gravity);
    }
    double reference_bank(const Stage& s) const noexcept { return reference_bank(s.k, s.ref); }
    double reference_bank(int step, const ReferencePoint& ref) const noexcept
    {
        const auto k = static_cast<std::size_t>(step);
        if (k < bank_refs.size() && bank_refs_gravity == gravity) {
            const BankRef& b = bank_refs[k];
            if (b.ground_speed == ground_speed_of(ref) && b.course_rate == ref.course_rate) return b.bank;
        }
        return coordinated_bank(ground_speed_of(ref), ref.course_rate);
    }
    void validate() const
    {
        detail::check_weight(bank_weight, "AttitudeTracking: bank_weight");
        detail::check_weight(pitch_weight, "AttitudeTracking: pitch_weight");
        require_finite(pitch_offset_rad, "AttitudeTracking: pitch_offset_rad");
        require_positive(gravity, "AttitudeTracking: gravity");
        detail::check_weight(convergence_time_s, "AttitudeTracking: convergence_time_s");
    }
    double stage(const Stage& s) const
    {
        const detail::ConvergingReference conv(s.ref, convergence_time_s);
        const double cos_bank = offset_from_measured_alpha ? bank_sin_cos(s.flight).second : 1.0;
        return cost(s.flight, reference_bank(s), conv, conv.climb_bend(s.flight.position_ned), cos_bank);
    }
    void add_stage_costs(const StageBlock& b, std::span<double> acc) const
    {
        const double bank = reference_bank(b.k, b.ref);
        const detail::ConvergingReference conv(b.ref, convergence_time_s, b.course_trig);
        detail::with_shared_values(b, acc, [&](const StageBlock& part, std::span<double> part_acc) {
            const double* bends = part.shared->climb_bends(conv, part.flight);
            const double* cos_banks = offset_from_measured_alpha ? part.shared->bank_cos(part.flight) : nullptr;
            detail::add_each(part, part_acc, [&](const FlightSample& f, std::size_t c) {
                return cost(f, bank, conv, bends[c], cos_banks ? cos_banks[c] : 1.0);
            });
        });
    }
    /// The stage cost with the climb bend `bend` (conv.climb_bend() of the sample's position) and
    /// the bank's cosine `cos_bank` (read only with offset_from_measured_alpha).
    double cost(const FlightSample& f, double bank, const detail::ConvergingReference& conv, double bend,
                double cos_bank) const noexcept
    {
        // Banked, gamma ~ theta - alpha cos(phi): the offset scaled so a steady banked turn on the
        // path's climb is not asked for extra pitch (which it would pay for in altitude).
        const double offset = offset_from_measured_alpha ? pitch_offset_rad * cos_bank : pitch_offset_rad;
        const double climb = conv.climb(bend) * conv.air_climb_ratio;
        return detail::weighted_square(bank_weight, wrap_pi(f.phi - bank)) +
               detail::weighted_square(pitch_weight, f.theta - climb - offset);
    }
};

/// Airspeed hold at the reference speed (the paper: "keep this speed constant"), (m/s)^2;
/// `convergence_time_s` > 0 bends it to close an along-track lag (see converging_airspeed).
/// `energy_weight` (per m^2) also weighs the specific total energy error, height plus V^2 / 2g
/// against the reference's (TECS's quantity): over a 1 s horizon thrust moves the energy, not
/// the height, so without it the throttle is nearly free in the prediction and a climb is taken
/// from the airspeed alone. Measured on the mission in light turbulence (5 m/s from 90 deg, 2 Hz,
/// docs/wind_matrix.md): the throttle at 0 for 25 s while the airspeed fell from 22 to 16 m/s,
/// then a downdraft took 26 m of height the elevator could not win back.
/// `bend_floor_mps` (> 0) keeps the bent speed at or above min(floor, the reference's own speed):
/// an aircraft ahead of its clock may slow down to let it catch up, but not into the speed band
/// just above the best climb, or a downdraft finds it with no kinetic energy to trade for height
/// and the throttle at idle (the moderate campaign's missions 44 and 57, docs/campaign.md).
struct AirspeedHold {
    double weight = 0.0;
    double convergence_time_s = 0.0;
    double energy_weight = 0.0;
    double bend_floor_mps = 0.0;
    static constexpr double gravity = 9.81; ///< m/s^2, the energy's V^2 / 2g
    void validate() const
    {
        detail::check_weight(weight, "AirspeedHold: weight");
        detail::check_weight(convergence_time_s, "AirspeedHold: convergence_time_s");
        detail::check_weight(energy_weight, "AirspeedHold: energy_weight");
        detail::check_weight(bend_floor_mps, "AirspeedHold: bend_floor_mps");
    }
    double stage(const Stage& s) const noexcept
    {
        return cost(s.flight, detail::ConvergingReference(s.ref, convergence_time_s));
    }
    void add_stage_costs(const StageBlock& b, std::span<double> acc) const noexcept
    {
        const detail::ConvergingReference conv(b.ref, convergence_time_s, b.course_trig);
        detail::add_each(b, acc, [&](const FlightSample& f, std::size_t) { return cost(f, conv); });
    }
    double cost(const FlightSample& f, const detail::ConvergingReference& conv) const noexcept
    {
        const double v_ref = std::max(conv.airspeed(f.position_ned), std::min(bend_floor_mps, conv.ref.airspeed));
        double c = detail::weighted_square(weight, f.airspeed - v_ref);
        if (energy_weight > 0.0) {
            // Specific energy (m): height (-z) plus V^2 / 2g, each against the reference's.
            const double e = (conv.ref.position_ned.z() - f.position_ned.z()) +
                             (f.airspeed * f.airspeed - v_ref * v_ref) / (2.0 * gravity);
            c += detail::weighted_square(energy_weight, e);
        }
        return c;
    }
};

/// Sideslip driven to zero (the paper's coordinated turns), rad^2.
struct SideslipPenalty {
    double weight = 0.0;
    void validate() const { detail::check_weight(weight, "SideslipPenalty: weight"); }
    double stage(const Stage& s) const noexcept { return detail::weighted_square(weight, s.flight.beta); }
};

/// Body rates beyond |p|, |q|, |r| limits (the paper bounds them "to avoid aggressive
/// manoeuvres"): weight * sum of squared excess, (rad/s)^2.
/// `about_reference_turn`: the excess is taken about the body rates of a steady turn at the
/// reference's course rate (q = chi_dot sin(phi) cos(theta), r = chi_dot cos(phi) cos(theta)),
/// so damping does not resist the turns the path asks for (a cross-track lag in every turn).
struct RateLimits {
    Vec3 limit_radps = Vec3(1.0, 0.5, 0.5);
    double weight = 0.0;
    bool about_reference_turn = false;
    void validate() const
    {
        detail::check_weight(weight, "RateLimits: weight");
        for (int i = 0; i < 3; ++i) detail::check_weight(limit_radps[i], "RateLimits: limit_radps");
    }
    double stage(const Stage& s) const noexcept
    {
        if (!about_reference_turn) return cost(s.flight, s.ref.course_rate, SinCos{});
        const auto [sin_phi, cos_phi] = bank_sin_cos(s.flight);
        return cost(s.flight, s.ref.course_rate, SinCos{sin_phi, cos_phi});
    }
    void add_stage_costs(const StageBlock& b, std::span<double> acc) const noexcept
    {
        const double course_rate = b.ref.course_rate;
        if (!about_reference_turn) {
            detail::add_each(b, acc, [&](const FlightSample& f, std::size_t) { return cost(f, course_rate, {}); });
            return;
        }
        detail::with_shared_values(b, acc, [&](const StageBlock& part, std::span<double> part_acc) {
            const double *sin_banks = part.shared->bank_sin(part.flight),
                         *cos_banks = part.shared->bank_cos(part.flight);
            detail::add_each(part, part_acc, [&](const FlightSample& f, std::size_t c) {
                return cost(f, course_rate, SinCos{sin_banks[c], cos_banks[c]});
            });
        });
    }
    /// The stage cost with the bank's sine and cosine `bank` (read only about_reference_turn).
    double cost(const FlightSample& f, double course_rate, const SinCos& bank) const noexcept
    {
        Vec3 nominal = Vec3::Zero();
        if (about_reference_turn) {
            const double w = course_rate * pitch_cos(f);
            nominal = Vec3(0.0, w * bank.sin, w * bank.cos);
        }
        double c = 0.0;
        for (int i = 0; i < 3; ++i)
            c +=
                detail::weighted_square(weight, std::max(0.0, std::abs(f.rates_body[i] - nominal[i]) - limit_radps[i]));
        return c;
    }
};

/// Bank and pitch beyond limits: weight * squared excess, rad^2.
struct AttitudeLimits {
    double max_bank_rad = 0.7, max_pitch_rad = 0.35;
    double weight = 0.0;
    void validate() const
    {
        detail::check_weight(weight, "AttitudeLimits: weight");
        detail::check_weight(max_bank_rad, "AttitudeLimits: max_bank_rad");
        detail::check_weight(max_pitch_rad, "AttitudeLimits: max_pitch_rad");
    }
    double stage(const Stage& s) const noexcept { return cost(s.flight); }
    /// The same per candidate, without a Stage built for each (1.3 % of an NMPC solve).
    void add_stage_costs(const StageBlock& b, std::span<double> acc) const noexcept
    {
        detail::add_each(b, acc, [&](const FlightSample& f, std::size_t) { return cost(f); });
    }
    double cost(const FlightSample& f) const noexcept
    {
        return detail::weighted_square(weight, std::max(0.0, std::abs(f.phi) - max_bank_rad)) +
               detail::weighted_square(weight, std::max(0.0, std::abs(f.theta) - max_pitch_rad));
    }
};

namespace detail {
/// The stage of a term with one weight per control (`weight`, empty = none) scoring `values`
/// (the command or the slope) by its `cost(values)`: the size checked, named after the term.
template <class Term>
double per_control_stage(const Term& t, const char* name, std::span<const double> values)
{
    if (t.weight.size() == 0) return 0.0;
    MMS_CHECK(static_cast<std::size_t>(t.weight.size()) == values.size(), name, ": ", t.weight.size(), " weights for ",
              values.size(), " controls");
    return t.cost(values);
}
/// The batch form of a term whose cost() is sum_i weighted_square(weight_i, v_i - nominal_i):
/// `values` is the block's command or slope (column-major, control_dim rows), `nominal` null for
/// zeros. The size checked once per block, not per candidate; each candidate's sum in cost()'s
/// order (v - 0 = v exactly), so the same bits (a build that contracts to FMA may contract the
/// two forms apart, as the batch tests allow), but eight candidates' sums side by side: one
/// candidate at a time, each sum is a chain of dependent additions behind a branch on e = 0, and
/// the two effort terms took 6 % of an NMPC solve. With every weight finite that branch is left
/// out: w e^2 at e = +-0 is already +0, as weighted_square() gives (only an infinite weight
/// needs it, inf * 0 being NaN).
template <bool FiniteWeights>
void add_weighted_squares(const double* w, const double* values, const double* nominal, std::size_t n,
                          std::span<double> acc) noexcept
{
    constexpr std::size_t chunk = 8;
    for (std::size_t c0 = 0; c0 < acc.size(); c0 += chunk) {
        const std::size_t m = std::min(chunk, acc.size() - c0);
        const double* v = values + c0 * n;
        double sum[chunk] = {};
        for (std::size_t i = 0; i < n; ++i) {
            const double wi = w[i], nom = nominal ? nominal[i] : 0.0;
            for (std::size_t j = 0; j < m; ++j) {
                const double e = v[j * n + i] - nom;
                sum[j] += FiniteWeights ? wi * e * e : weighted_square(wi, e);
            }
        }
        for (std::size_t j = 0; j < m; ++j) acc[c0 + j] += sum[j];
    }
}
template <class Term>
void add_per_control(const Term& t, const char* name, const StageBlock& b, const double* values, const double* nominal,
                     std::span<double> acc)
{
    if (t.weight.size() == 0) return;
    MMS_CHECK(static_cast<std::size_t>(t.weight.size()) == b.control_dim, name, ": ", t.weight.size(), " weights for ",
              b.control_dim, " controls");
    const std::span<double> block = acc.first(b.size());
    if (t.weight.allFinite())
        add_weighted_squares<true>(t.weight.data(), values, nominal, b.control_dim, block);
    else
        add_weighted_squares<false>(t.weight.data(), values, nominal, b.control_dim, block);
}
} // namespace detail

/// Eq. 10's u^T R u, about a nominal command (the paper's form is nominal = 0; a trim nominal
/// keeps the throttle from being penalised for holding level flight). One weight per control.
/// A fixed trim nominal is a bias wherever flight needs another command (a trim taken in a turn
/// asks for its elevator and throttle on the straights); `nominal_from_applied` re-centres it on
/// the command applied at each solve, so the term penalises departures, not the level needed.
struct CommandEffort {
    Eigen::VectorXd weight; ///< R diagonal, empty = no effort cost
    Eigen::VectorXd nominal; ///< empty = zeros
    bool nominal_from_applied = false;
    void begin_solve(const SolveStart& s)
    {
        if (!nominal_from_applied || weight.size() == 0) return;
        MMS_CHECK(static_cast<std::size_t>(weight.size()) == s.command.size(), "CommandEffort: ", weight.size(),
                  " weights for ", s.command.size(), " controls");
        nominal.resize(weight.size()); // no allocation once sized
        for (Eigen::Index i = 0; i < weight.size(); ++i) nominal[i] = s.command[static_cast<std::size_t>(i)];
    }
    void validate() const
    {
        for (Eigen::Index i = 0; i < weight.size(); ++i) detail::check_weight(weight[i], "CommandEffort: weight");
        MMS_CHECK(nominal.size() == 0 || nominal.size() == weight.size(), "CommandEffort: nominal has ", nominal.size(),
                  " entries, weight has ", weight.size());
        MMS_CHECK(nominal.allFinite(), "CommandEffort: nominal must be finite");
    }
    double stage(const Stage& s) const { return detail::per_control_stage(*this, "CommandEffort", s.control); }
    void add_stage_costs(const StageBlock& b, std::span<double> acc) const
    {
        detail::add_per_control(*this, "CommandEffort", b, b.control, nominal.size() ? nominal.data() : nullptr, acc);
    }
    double cost(std::span<const double> control) const noexcept
    {
        double c = 0.0;
        for (Eigen::Index i = 0; i < weight.size(); ++i)
            c += detail::weighted_square(weight[i],
                                         control[static_cast<std::size_t>(i)] - (nominal.size() ? nominal[i] : 0.0));
        return c;
    }
};

/// Command rate cost: weight_i * A_i^2 on the slopes (eq. 13's A). An infinite weight forbids
/// any change: the commands are held.
struct SlopeEffort {
    Eigen::VectorXd weight; ///< one per control, empty = none
    void validate() const
    {
        for (Eigen::Index i = 0; i < weight.size(); ++i) detail::check_weight(weight[i], "SlopeEffort: weight");
    }
    double stage(const Stage& s) const { return detail::per_control_stage(*this, "SlopeEffort", s.slope); }
    void add_stage_costs(const StageBlock& b, std::span<double> acc) const
    {
        detail::add_per_control(*this, "SlopeEffort", b, b.slope, nullptr, acc);
    }
    double cost(std::span<const double> slope) const noexcept
    {
        double c = 0.0;
        for (Eigen::Index i = 0; i < weight.size(); ++i)
            c += detail::weighted_square(weight[i], slope[static_cast<std::size_t>(i)]);
        return c;
    }
};

/// Terrain clearance barrier along the prediction: zero above `margin_m`, then
/// weight * (margin - clearance)^2, and +inf below `min_clearance_m` (the loop's stop limit).
/// Off the map: no penalty (the grid says nothing there). No grid: no term. Softenable: the
/// violation is the depth below min_clearance_m.
struct TerrainClearance {
    static constexpr ConstraintKind hard_constraint = ConstraintKind::terrain;
    const terrain::ElevationGrid* grid = nullptr;
    double margin_m = 60.0;
    double min_clearance_m = 0.0;
    double weight = 1.0;
    void validate() const
    {
        detail::check_weight(weight, "TerrainClearance: weight");
        MMS_CHECK(std::isfinite(margin_m) && std::isfinite(min_clearance_m) && min_clearance_m <= margin_m,
                  "TerrainClearance: need finite min_clearance_m <= margin_m, got ", min_clearance_m, " and ",
                  margin_m);
    }
    double stage(const Stage& s) const noexcept { return grid ? cost(s.flight.position_ned) : 0.0; }
    /// No grid: nothing to add, and no loop over the candidates.
    void add_stage_costs(const StageBlock& b, std::span<double> acc) const noexcept
    {
        if (!grid) return;
        detail::add_each(b, acc, [&](const FlightSample& f, std::size_t) { return cost(f.position_ned); });
    }
    double cost(const Vec3& p) const noexcept
    {
        if (!grid->contains(p.x(), p.y())) return 0.0;
        const double c = -p.z() - grid->elevation_unchecked(p.x(), p.y());
        if (c >= margin_m) return 0.0;
        if (c < min_clearance_m) return std::numeric_limits<double>::infinity();
        return detail::weighted_square(weight, margin_m - c);
    }
    /// How far below min_clearance_m the stage is, m (0 above it, off the map, without a grid).
    double violation(const Stage& s) const noexcept
    {
        if (!grid) return 0.0;
        const Vec3& p = s.flight.position_ned;
        if (!grid->contains(p.x(), p.y())) return 0.0;
        const double c = -p.z() - grid->elevation_unchecked(p.x(), p.y());
        return c < min_clearance_m ? min_clearance_m - c : 0.0;
    }
};
static_assert(SoftConstraint<TerrainClearance>);

/// A sum of cost terms with typed access: `cost.get<PositionTracking>().weight = ...` or
/// `cost.get<0>()` between solves.
template <CostTerm... Terms>
class CostSum {
    static_assert((!PartialSoftConstraint<Terms> && ...),
                  "CostSum: a term has half of SoftConstraint (hard_constraint or violation() missing or misspelled)");
    static_assert(
        (!PartialBatchCostTerm<Terms> && ...),
        "CostSum: a term's add_stage_costs is not `void add_stage_costs(const StageBlock&, std::span<double>) const` "
        "(BatchCostTerm): misspelled or mistyped");

public:
    CostSum() = default;
    explicit CostSum(Terms... terms) : terms_(std::move(terms)...) {}

    double stage(const Stage& s) const
    {
        return std::apply([&s](const auto&... t) { return (0.0 + ... + static_cast<double>(t.stage(s))); }, terms_);
    }
    /// The batch form, term after term (each term's batch form, or its stage() per candidate):
    /// acc[c] gets the terms in stage()'s order, so from acc[c] = 0 it ends at stage()'s sum. The
    /// terms share what they take of the same sample (SharedSampleValues), a chunk of the block
    /// at a time (a block that brings its own, an enclosing CostSum's, is scored whole).
    void add_stage_costs(const StageBlock& b, std::span<double> acc) const
    {
        detail::with_shared_values(b, acc, [&](const StageBlock& part, std::span<double> part_acc) {
            std::apply([&](const auto&... t) { (detail::add_stage_costs(t, part, part_acc), ...); }, terms_);
        });
    }
    /// The stage with every SoftConstraint term softened (their depth instead of their +inf).
    SoftStageCost soft_stage(const Stage& s) const
    {
        SoftStageCost acc;
        std::apply([&](const auto&... t) { (detail::add_soft_stage(t, s, acc), ...); }, terms_);
        return acc;
    }
    void validate() const
    {
        std::apply([](const auto&... t) { (detail::validate_term(t), ...); }, terms_);
    }
    void begin_solve(const SolveStart& s)
    {
        std::apply([&s](auto&... t) { (detail::begin_solve_term(t, s), ...); }, terms_);
    }

    template <std::size_t I>
    [[nodiscard]] auto& get() noexcept
    {
        return std::get<I>(terms_);
    }
    template <std::size_t I>
    [[nodiscard]] const auto& get() const noexcept
    {
        return std::get<I>(terms_);
    }
    template <class T>
    [[nodiscard]] T& get() noexcept
    {
        return std::get<T>(terms_);
    }
    template <class T>
    [[nodiscard]] const T& get() const noexcept
    {
        return std::get<T>(terms_);
    }

    /// Each term's stage cost at s, in order (for diagnostics and tests).
    [[nodiscard]] std::array<double, sizeof...(Terms)> breakdown(const Stage& s) const
    {
        return std::apply(
            [&s](const auto&... t) { return std::array<double, sizeof...(Terms)>{static_cast<double>(t.stage(s))...}; },
            terms_);
    }

    [[nodiscard]] std::tuple<Terms...>& terms() noexcept { return terms_; }
    [[nodiscard]] const std::tuple<Terms...>& terms() const noexcept { return terms_; }

private:
    std::tuple<Terms...> terms_;
};

/// A CostSum extended by one more term (how sense & avoid adds its feature term to a tracking
/// cost without editing it): `with_term(tracking_cost(...), FeatureTerm{...})`.
template <CostTerm... Terms, CostTerm Extra>
[[nodiscard]] CostSum<Terms..., Extra> with_term(const CostSum<Terms...>& sum, Extra extra)
{
    return std::apply([&extra](const auto&... t) { return CostSum<Terms..., Extra>(t..., std::move(extra)); },
                      sum.terms());
}

/// The tracking cost of the paper's tracking task, term by term (weights set by the caller).
using TrackingCost = CostSum<PositionTracking, CourseClimbTracking, AttitudeTracking, AirspeedHold, SideslipPenalty,
                             RateLimits, AttitudeLimits, CommandEffort, SlopeEffort, TerrainClearance>;

} // namespace mms::control
