// mms/mission/flight_setup.hpp — the flight kit: what every program that flies the Aerosonde
// sets up the same way. The horizon optimizer by name, the steady wind and the Dryden turbulence
// by name (dynamics::turbulence_from_name, the one table), the flight's time limit in that wind,
// and the trimmed start on a path in the air mass: trimmed at the path's
// airspeed and climb angle, headed into the wind (crabbed) so that its ground track starts along
// the path's course, with the body velocity over the ground (the plant's state) that flight in
// that air mass gives, so the aircraft starts flying in the wind, not with a wind step at t = 0.
// And the controller by name (`--controller`): the NMPC or the L1/TECS autopilot.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <string_view>

#include "mms/core/angles.hpp"
#include "mms/core/error.hpp"
#include "mms/core/frames.hpp"
#include "mms/core/random.hpp"
#include "mms/dynamics/fixed_wing.hpp"
#include "mms/dynamics/trim.hpp"
#include "mms/dynamics/turbulence_mil_f_8785c.hpp"
#include "mms/dynamics/wind.hpp"
#include "mms/guidance/reference.hpp"
#include "mms/mission/solve_rate.hpp"
#include "mms/optim.hpp"
#include "mms/planning/path.hpp"
#include "mms/planning/wind_field.hpp"

namespace mms::mission {

/// Random shooting's draws per batch in make_optimizer (the GA's population).
inline constexpr Eigen::Index shooting_samples = 48;

/// The horizon optimizer by name, seeded from the flight's seed (its stream 1): the one meaning
/// of `--optimizer` in every program. ga: the paper's GA (SBX + polynomial mutation, 48
/// individuals, tolerance 1e-3); pcx: G3-PCX at its published population (100: 48 collapses
/// early); rs: 48 Gaussian draws about the warm start per batch (uniform draws over the command
/// box are mostly wasted on a receding horizon); cem: the cross-entropy method, 48 samples.
inline optim::AnyOptimizer make_optimizer(const std::string& name, std::uint64_t seed)
{
    const std::uint64_t s = Rng::stream(seed, 1)();
    if (name == "pcx") {
        optim::GeneticAlgorithmSettings g;
        g.seed = s;
        return optim::AnyOptimizer(optim::GeneticAlgorithm<optim::PcxG3>(g));
    }
    if (name == "rs") {
        optim::RandomShootingSettings r;
        r.samples = shooting_samples;
        r.sampling = optim::Sampling::gaussian;
        r.seed = s;
        return optim::AnyOptimizer(optim::RandomShooting(r));
    }
    if (name == "cem") {
        optim::CrossEntropySettings c;
        c.seed = s;
        return optim::AnyOptimizer(optim::CrossEntropy(c));
    }
    MMS_CHECK(name == "ga", "optimizer must be ga, pcx, rs or cem, got '", name, "'");
    optim::GeneticAlgorithmSettings g;
    g.seed = s;
    return optim::AnyOptimizer(optim::GeneticAlgorithm<>(g));
}

/// The candidates make_optimizer(name) scores per generation (what a summary records): 48 for
/// ga, rs and cem, 100 for pcx.
inline Eigen::Index optimizer_population(const std::string& name)
{
    if (name == "pcx") return optim::PcxG3::default_population;
    if (name == "rs") return shooting_samples;
    if (name == "cem") return optim::CrossEntropySettings{}.samples;
    MMS_CHECK(name == "ga", "optimizer must be ga, pcx, rs or cem, got '", name, "'");
    return optim::SbxPolynomial::default_population;
}

/// The closed loop's controller: the one meaning of `--controller` in every program.
enum class ControllerKind : int {
    nmpc = 0,   ///< the paper's NMPC (control/nmpc.hpp), solved at the flight's solve rate
    l1tecs = 1, ///< the conventional L1 + TECS + PID autopilot (control/l1_tecs.hpp), every 40 Hz step
};

inline std::string_view to_string(ControllerKind k) noexcept { return k == ControllerKind::l1tecs ? "l1tecs" : "nmpc"; }

/// The controller by name (nmpc | l1tecs); mms::Error on any other.
inline ControllerKind controller_from_string(std::string_view name)
{
    if (name == "l1tecs") return ControllerKind::l1tecs;
    MMS_CHECK(name == "nmpc", "controller must be nmpc or l1tecs, got '", std::string(name), "'");
    return ControllerKind::nmpc;
}

/// Steady wind of `speed` blowing FROM `from_deg` (deg from north), i.e. the air moving towards
/// the opposite direction (NED velocity of the air).
inline dynamics::Wind steady_wind(double speed_mps, double from_deg)
{
    MMS_CHECK(std::isfinite(speed_mps) && speed_mps >= 0.0 && std::isfinite(from_deg),
              "wind: speed must be >= 0 and finite, direction finite; got ", speed_mps, " m/s from ", from_deg, " deg");
    dynamics::Wind w;
    w.steady_ned = wind_from(speed_mps, from_deg);
    return w;
}

/// The same steady wind as the planner's forecast (planning::WindField, local frame x north,
/// y east): one meaning of a wind's speed and direction for the flight and the plan.
inline planning::WindField forecast_wind(double speed_mps, double from_deg)
{
    return planning::WindField::constant(local_from_ned(steady_wind(speed_mps, from_deg).steady_ned));
}

/// The flight's time limit when none is given: the path's duration at the ground speed the full
/// steady wind leaves as a headwind (at least a fifth of the airspeed), plus the margin. The planner's
/// speeds are airspeeds in still air, and the NMPC holds the airspeed: a 5 m/s headwind makes a
/// 20 m/s leg a third longer. A limit that ignored the wind stopped missions on their way (the
/// light campaign: 43 of its 53 failures were time limits, at a mean headwind of 3.1 m/s along
/// the leg, against 0.1 m/s for the missions that succeeded).
inline double default_time_limit_s(const planning::Path& path, double wind_mps, double margin_s)
{
    MMS_CHECK(!path.dense().empty(), "default_time_limit_s: the path is empty");
    MMS_CHECK(std::isfinite(wind_mps) && std::isfinite(margin_s) && margin_s >= 0.0, "default_time_limit_s: wind ",
              wind_mps, " m/s and margin ", margin_s, " s must be finite, the margin >= 0");
    double v = std::numeric_limits<double>::infinity();
    for (const auto& w : path.dense()) v = std::min(v, planning::airspeed(w));
    // A waypoint at rest has no duration to scale (0 / 0): such a path is not flyable.
    MMS_CHECK(std::isfinite(v) && v > 0.0, "default_time_limit_s: the path's slowest speed must be > 0, got ", v,
              " m/s");
    // The floor only bounds the limit where the wind nears the airspeed. At half the airspeed it
    // stopped the strong campaign's missions (12 m/s at 20 m/s: 8 m/s over the ground into it)
    // on their way, on the path and in time with it, when the path ran into the wind.
    const double ground = std::max(v - std::abs(wind_mps), 0.2 * v);
    return path.duration() * v / ground + margin_s;
}

/// Offsets of the initial state from the trim at the path's start (the campaign's dispersions, the
/// tracking task's start below the path).
struct InitialOffset {
    Vec3 position_m = Vec3::Zero(); ///< local frame (z up)
    double heading_rad = 0.0;
    double airspeed_mps = 0.0;
};

/// The trimmed start: the trim (its control is the NMPC's warm start) and the plant state.
struct StartOnPath {
    dynamics::TrimResult<dynamics::Aerosonde> trim;
    dynamics::Aerosonde::State x0;
    double crab_rad = 0.0; ///< heading minus the path's course
};

/// The Aerosonde trimmed at the path's first sample in the steady wind `wind_ned`: the air-mass
/// velocity (airspeed the path's, direction the one whose sum with the wind runs along the path's
/// course and climb, guidance::ground_speed_in_wind) gives the trim's heading and climb angle;
/// `in_turn` trims in the path's initial turn rate (the paper's start "in trim"). The state's body
/// velocity is over the ground (air velocity plus the wind), as the plant integrates it.
inline StartOnPath start_on_path(const dynamics::Aerosonde& model, const planning::Path& path, const Vec3& wind_ned,
                                 const InitialOffset& off = {}, bool in_turn = false)
{
    MMS_CHECK(!path.dense().empty(), "start_on_path: the path is empty");
    MMS_CHECK(wind_ned.allFinite(), "start_on_path: non-finite wind");
    const planning::Waypoint w0 = path.dense().front();
    const double va = planning::airspeed(w0); // the plan's airspeed: its ground velocity less its own wind
    const Vec3 d = guidance::direction_ned(w0.chi, w0.gamma);
    const double vg = guidance::ground_speed_in_wind(d, va, wind_ned);
    const Vec3 air = vg * d - wind_ned;
    // The wind triangle has no solution when the wind blows harder against the track than the
    // airspeed (ground_speed_in_wind then keeps a floor, and |air| is not the airspeed).
    MMS_CHECK(std::abs(air.norm() - va) <= 1e-6 * va, "start_on_path: a ", wind_ned.norm(),
              " m/s wind leaves no flight along the path's start at its ", va, " m/s");
    dynamics::TrimTarget tt;
    tt.airspeed = va;
    tt.altitude = w0.position.z();
    tt.heading = std::atan2(air.y(), air.x());
    tt.flight_path = std::asin(std::clamp(-air.z() / air.norm(), -1.0, 1.0));
    if (in_turn) {
        const double chi_rate = angle_diff(path.sample(1.0).chi, w0.chi) / 1.0;
        if (std::abs(chi_rate) > 1e-4) tt.turn_radius = va / chi_rate;
    }
    StartOnPath st{dynamics::trim(model, tt), {}, angle_diff(tt.heading, w0.chi)};
    MMS_CHECK(static_cast<bool>(st.trim), "no trim of the Aerosonde at the path's start (", va, " m/s, ",
              w0.position.z(), " m): ", dynamics::to_string(st.trim.status));
    auto& x0 = st.x0;
    x0 = st.trim.state;
    namespace ix = dynamics::idx;
    const Vec3 ned = ned_from_local(w0.position + off.position_m);
    x0[ix::x] = ned.x();
    x0[ix::y] = ned.y();
    x0[ix::z] = ned.z();
    if (off.heading_rad != 0.0) x0[ix::psi] = wrap_pi(x0[ix::psi] + off.heading_rad);
    const Vec3 v_air_body(x0[ix::u], x0[ix::v], x0[ix::w]);
    const double v_trim = v_air_body.norm();
    const Vec3 v_air = v_air_body * ((v_trim + off.airspeed_mps) / v_trim);
    const Eigen::Matrix3d r = ned_from_body(x0[ix::phi], x0[ix::theta], x0[ix::psi]);
    const Vec3 v_ground_body = v_air + r.transpose() * wind_ned;
    for (int k = 0; k < 3; ++k) x0[ix::u + k] = v_ground_body[k];
    return st;
}

} // namespace mms::mission
