// examples/common/mission_config.hpp — the options of the mission program (examples/mission.cpp, the
// paper's Fig. 1 run: plan, fly, sense & avoid) and their JSON config file: one key per flag, the
// flag's name without "--" ("wind-mps"), flags given on the command line win over the file.
//
// The file is a JSON object; // and /* */ comments are allowed (nlohmann-json's ignore_comments)
// so a config documents itself (examples/mission.json). Values: strings for text flags, numbers
// for numeric ones, non-negative integers for counts and the seed, true/false for a flag
// ("no-obstacle"); a position ("start", "goal") is
// "a,b,c" or [a, b, c]; "obstacle" / "intruder" are one such entry or an array of them. Any
// unknown key, wrong type or document that is not JSON throws mms::Error naming the key and the
// type, in one line. The reader takes bytes (std::string_view): a fuzzer can drive it directly.
// A program's flags are not library API: this file lives with the examples and is not installed
// (its names stay in mms::io, whose JSON it reads through).
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "mms/core/error.hpp"
#include "mms/dynamics/turbulence_mil_f_8785c.hpp"
#include "mms/io/json.hpp"
#include "mms/mission/solve_rate.hpp"

namespace mms::io {

/// Everything the mission program takes (defaults here are the program's defaults).
struct MissionOptions {
    std::string dem;              ///< DEM file (.hgt / .asc); empty: the embedded synthetic valley
    std::string start, goal;      ///< "lat,lon,alt_m" on a geographic tile, "x,y,z" metres otherwise
    /// The closed loop's controller: nmpc (the paper's) | l1tecs (the L1/TECS autopilot: no sense
    /// & avoid, so only with no_obstacle and no obstacle, intruder or no-fly volume)
    std::string controller = "nmpc";
    std::string optimizer = "ga"; ///< NMPC horizon search: ga | pcx | rs | cem
    std::uint64_t seed = 1;
    std::vector<std::string> obstacles; ///< "lat,lon,alt_m,radius_m" (x,y,z,r on metric terrain)
    /// obstacle + velocity: "...,radius_m,vn_mps,ve_mps,vu_mps", then ",cooperative" for traffic that
    /// broadcasts its state (ADS-B-like reports instead of the camera's track)
    std::vector<std::string> intruders;
    /// No default obstacle on the path ("obstacle" lists the mission's own, flown either way)
    bool no_obstacle = false;
    /// Where a non-cooperative obstacle's range and velocity come from: tracked (the camera's
    /// bearings-only tracker) | oracle (the simulator's truth, studies only; every obstacle then).
    std::string range_source = "oracle";
    /// The avoidance rules switched off for studies (SenseAndAvoidSettings::judge_along_plan,
    /// terrain_back_to_path).
    bool present_course_only = false, no_terrain_back_to_path = false;
    double wind_mps = 0.0;
    double wind_from_deg = 0.0;         ///< direction the wind blows from, deg from north
    std::string turbulence = "none";    ///< none | light | moderate | severe (MIL-F-8785C at the height)
    std::string wind_source = "estimated"; ///< the controller's wind: estimated | oracle | still-air
    /// The wind the plan assumes (docs/planning.md, wind-aware planning): "mission" (the flight's
    /// wind-mps / wind-from-deg), "none" (still air) or "SPEED,FROM_DEG" (m/s, deg from north).
    std::string plan_wind = "mission";
    double duration_s = 0.0;            ///< simulated time; 0: until the goal (bounded by the path)
    double solve_hz = mission::default_solve_hz; ///< NMPC solves per second (mission/solve_rate.hpp; 1: the paper's)
    std::uint64_t threads = 0;          ///< 0: the hardware's
    /// What sense & avoid keeps free: safety-radius (150 m from the obstacle's surface) or
    /// well-clear (the DO-365B non-cooperative cylinder, the two sizes below).
    std::string protection = "safety-radius";
    double well_clear_h_m = 2200.0 * 0.3048, well_clear_v_m = 450.0 * 0.3048;
    /// No-fly volumes announced in flight: "lat,lon,alt_m,radius_m,announced_s" (x,y,z,... metric)
    std::vector<std::string> no_fly;
    std::uint64_t max_replans = 3; ///< re-plans in flight when the path is blocked (0: never)
    std::string out = "out/mission";
};

/// What a config value may be.
enum class ConfigType { text, number, count, flag, position, position_list };

inline const char* to_string(ConfigType t) noexcept
{
    switch (t) {
    case ConfigType::text: return "a string";
    case ConfigType::number: return "a number";
    case ConfigType::count: return "a non-negative integer";
    case ConfigType::flag: return "true or false";
    case ConfigType::position: return "a position (\"a,b,c\" or [a, b, c])";
    case ConfigType::position_list: return "an entry (\"a,b,...\" or [a, b, ...]) or an array of them";
    }
    return "?";
}

/// One key of the config file = one flag of the program (`--` + key).
struct MissionConfigKey {
    const char* key;
    ConfigType type;
    std::variant<std::string MissionOptions::*, double MissionOptions::*, std::uint64_t MissionOptions::*,
                 bool MissionOptions::*, std::vector<std::string> MissionOptions::*>
        member;
};

/// The keys, in the order --help lists the flags.
inline const std::vector<MissionConfigKey>& mission_config_keys()
{
    using O = MissionOptions;
    static const std::vector<MissionConfigKey> keys{
        {"dem", ConfigType::text, &O::dem},
        {"start", ConfigType::position, &O::start},
        {"goal", ConfigType::position, &O::goal},
        {"controller", ConfigType::text, &O::controller},
        {"optimizer", ConfigType::text, &O::optimizer},
        {"seed", ConfigType::count, &O::seed},
        {"obstacle", ConfigType::position_list, &O::obstacles},
        {"no-obstacle", ConfigType::flag, &O::no_obstacle},
        {"intruder", ConfigType::position_list, &O::intruders},
        {"wind-mps", ConfigType::number, &O::wind_mps},
        {"wind-from-deg", ConfigType::number, &O::wind_from_deg},
        {"turbulence", ConfigType::text, &O::turbulence},
        {"wind-source", ConfigType::text, &O::wind_source},
        {"plan-wind", ConfigType::text, &O::plan_wind},
        {"range-source", ConfigType::text, &O::range_source},
        {"present-course-only", ConfigType::flag, &O::present_course_only},
        {"no-terrain-back-to-path", ConfigType::flag, &O::no_terrain_back_to_path},
        {"duration-s", ConfigType::number, &O::duration_s},
        {"solve-hz", ConfigType::number, &O::solve_hz},
        {"threads", ConfigType::count, &O::threads},
        {"protection", ConfigType::text, &O::protection},
        {"well-clear-h-m", ConfigType::number, &O::well_clear_h_m},
        {"well-clear-v-m", ConfigType::number, &O::well_clear_v_m},
        {"no-fly", ConfigType::position_list, &O::no_fly},
        {"max-replans", ConfigType::count, &O::max_replans},
        {"out", ConfigType::text, &O::out},
    };
    return keys;
}

namespace detail {

inline std::string json_type_name(const Json& v)
{
    std::string out = v.is_number_float() ? "number" : v.is_number() ? "integer" : v.type_name();
    std::string dump = v.dump();
    if (dump.size() > 40) {
        dump.resize(37);
        dump += "...";
    }
    out += ' ';
    out += dump;
    return out;
}

/// "a,b,c" from a string or an array of numbers; throws naming `key` otherwise.
inline std::string config_entry(const Json& v, const char* key, ConfigType type, std::string_view source)
{
    if (v.is_string()) {
        // An empty position would read as "not given" and fly the default.
        MMS_CHECK(!v.get<std::string>().empty(), source, ": key '", key, "' must be ", to_string(type), ", got \"\"");
        return v.get<std::string>();
    }
    if (v.is_array() && !v.empty() && std::all_of(v.begin(), v.end(), [](const Json& e) { return e.is_number(); })) {
        std::string s;
        for (const auto& e : v) {
            if (!s.empty()) s += ',';
            s += e.dump();
        }
        return s;
    }
    fail(source, ": key '", key, "' must be ", to_string(type), ", got ", json_type_name(v));
}

inline void apply_config_value(const MissionConfigKey& k, const Json& v, MissionOptions& o, std::string_view source)
{
    auto wrong = [&]() {
        fail(source, ": key '", k.key, "' must be ", to_string(k.type), ", got ", json_type_name(v));
    };
    switch (k.type) {
    case ConfigType::text:
        if (!v.is_string()) wrong();
        o.*std::get<std::string MissionOptions::*>(k.member) = v.get<std::string>();
        break;
    case ConfigType::number:
        if (!v.is_number()) wrong();
        o.*std::get<double MissionOptions::*>(k.member) = v.get<double>();
        break;
    case ConfigType::count:
        if (!v.is_number_unsigned()) wrong();
        o.*std::get<std::uint64_t MissionOptions::*>(k.member) = v.get<std::uint64_t>();
        break;
    case ConfigType::flag:
        if (!v.is_boolean()) wrong();
        o.*std::get<bool MissionOptions::*>(k.member) = v.get<bool>();
        break;
    case ConfigType::position:
        o.*std::get<std::string MissionOptions::*>(k.member) = config_entry(v, k.key, k.type, source);
        break;
    case ConfigType::position_list: {
        std::vector<std::string> list;
        // One entry (string or array of numbers), or an array of entries.
        const bool one = v.is_string() || (v.is_array() && !v.empty() && v.front().is_number());
        if (one) {
            list.push_back(config_entry(v, k.key, k.type, source));
        } else if (v.is_array()) {
            for (const auto& e : v) list.push_back(config_entry(e, k.key, k.type, source));
        } else {
            wrong();
        }
        o.*std::get<std::vector<std::string> MissionOptions::*>(k.member) = std::move(list);
        break;
    }
    }
}

} // namespace detail

/// Parses a config document and applies every key for which `given_on_command_line(key)` is false
/// to `o` (flags win). `source` names the document in errors. Throws mms::Error (one line) when
/// the bytes are not JSON, the top level is not an object, a key is unknown or a value has the
/// wrong type.
template <class GivenOnCommandLine>
void apply_mission_config(std::string_view bytes, MissionOptions& o, GivenOnCommandLine&& given_on_command_line,
                          std::string_view source = "config")
{
    Json doc;
    try {
        doc = Json::parse(bytes.begin(), bytes.end(), nullptr, /*allow_exceptions=*/true,
                          /*ignore_comments=*/true);
    } catch (const Json::exception& e) {
        std::string what = e.what();
        std::replace(what.begin(), what.end(), '\n', ' ');
        fail(source, ": not JSON: ", what);
    }
    MMS_CHECK(doc.is_object(), source, ": the top level must be a JSON object {...}, got ", doc.type_name());
    const auto& keys = mission_config_keys();
    for (auto entry = doc.begin(); entry != doc.end(); ++entry) {
        const std::string& name = entry.key(); // not a structured binding: clang 14 cannot capture one
        const Json& value = entry.value();
        const auto it =
            std::find_if(keys.begin(), keys.end(), [&](const MissionConfigKey& k) { return name == k.key; });
        if (it == keys.end()) {
            std::string known;
            for (const auto& k : keys) {
                if (!known.empty()) known += ", ";
                known += k.key;
            }
            fail(source, ": unknown key '", name, "' (known: ", known, ")");
        }
        if (given_on_command_line(std::string_view(it->key))) continue;
        detail::apply_config_value(*it, value, o, source);
    }
}

/// Reads the config file `file` and applies it as apply_mission_config does.
template <class GivenOnCommandLine>
void apply_mission_config_file(const std::filesystem::path& file, MissionOptions& o,
                               GivenOnCommandLine&& given_on_command_line)
{
    std::ifstream in(file, std::ios::binary);
    MMS_CHECK(in.good(), "config ", file.string(), ": cannot open");
    const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    MMS_CHECK(!in.bad(), "config ", file.string(), ": read failed");
    apply_mission_config(bytes, o, given_on_command_line, "config " + file.string());
}

/// Upper bounds of the mission's numbers (a value beyond them is a typo, not a mission).
inline constexpr double max_wind_mps = 100.0;
inline constexpr double max_obstacle_radius_m = 10000.0;
inline constexpr double max_intruder_speed_mps = 1000.0;

/// Checks the values that have a fixed set or range (after flags and config are merged).
/// Throws mms::Error naming the option and the value.
/// The mission integrates at the paper's 40 Hz (control::paper_nmpc_settings): a solve must fall
/// on a whole number of steps, so the rate divides 40 Hz. Below 1 Hz the aircraft would fly past
/// the paper's 1 s horizon before the next solve.
inline constexpr double mission_integration_hz = 40.0;

/// Throws naming `flag` unless `solve_hz` is at least 1 Hz and divides the 40 Hz integration rate.
inline void require_solve_rate(double solve_hz, std::string_view flag)
{
    const double steps_per_solve = mission_integration_hz / solve_hz;
    MMS_CHECK(std::isfinite(solve_hz) && solve_hz >= 1.0 && solve_hz <= mission_integration_hz &&
                  std::abs(steps_per_solve - std::round(steps_per_solve)) < 1e-9,
              flag, " must divide the 40 Hz integration rate (1, 2, 4, 5, 8, 10, 20, 40), got ", solve_hz);
}

/// The steady wind a plan assumes: speed (m/s) and the direction it blows from (deg from north).
struct PlanWind {
    double speed_mps = 0.0;
    double from_deg = 0.0;
};

/// --plan-wind read against the mission's wind. Throws mms::Error naming the value unless it is
/// "mission", "none" or two finite numbers "SPEED,FROM_DEG" with 0 <= SPEED <= max_wind_mps.
inline PlanWind plan_wind_of(const MissionOptions& o)
{
    if (o.plan_wind == "mission") return {o.wind_mps, o.wind_from_deg};
    if (o.plan_wind == "none") return {};
    const std::string& v = o.plan_wind;
    const auto comma = v.find(',');
    auto number = [&](const std::string& part) {
        char* end = nullptr;
        const double x = part.empty() ? std::nan("") : std::strtod(part.c_str(), &end);
        MMS_CHECK(end != nullptr && *end == '\0' && std::isfinite(x),
                  "plan-wind must be mission, none or SPEED,FROM_DEG (two finite numbers), got '", v, "'");
        return x;
    };
    MMS_CHECK(comma != std::string::npos, "plan-wind must be mission, none or SPEED,FROM_DEG, got '", v, "'");
    const PlanWind w{number(v.substr(0, comma)), number(v.substr(comma + 1))};
    MMS_CHECK(w.speed_mps >= 0.0 && w.speed_mps <= max_wind_mps, "plan-wind speed must be in [0, ", max_wind_mps,
              "] m/s, got ", w.speed_mps, " in '", v, "'");
    return w;
}

inline void validate_mission_options(const MissionOptions& o)
{
    auto one_of = [](const std::string& v, std::initializer_list<const char*> set) {
        return std::any_of(set.begin(), set.end(), [&](const char* s) { return v == s; });
    };
    MMS_CHECK(one_of(o.controller, {"nmpc", "l1tecs"}), "controller must be nmpc or l1tecs, got '", o.controller, "'");
    MMS_CHECK(!o.no_obstacle || (o.obstacles.empty() && o.intruders.empty()),
              "no-obstacle contradicts the obstacle(s) and intruder(s) given");
    // The autopilot has no cost for sense & avoid to steer and no re-planning: refused, not flown
    // through the obstacle.
    MMS_CHECK(o.controller != "l1tecs" || (o.no_obstacle && o.no_fly.empty()),
              "controller l1tecs has no sense & avoid and no re-planning: fly it with --no-obstacle and without "
              "obstacle, intruder or no-fly volumes (or fly them with the NMPC)");
    MMS_CHECK(one_of(o.optimizer, {"ga", "pcx", "rs", "cem"}), "optimizer must be ga, pcx, rs or cem, got '",
              o.optimizer, "'");
    (void)dynamics::turbulence_from_name(o.turbulence); // the flying programs' one table
    MMS_CHECK(one_of(o.wind_source, {"estimated", "oracle", "still-air"}),
              "wind-source must be estimated, oracle or still-air, got '", o.wind_source, "'");
    MMS_CHECK(one_of(o.range_source, {"tracked", "oracle"}), "range-source must be tracked or oracle, got '",
              o.range_source, "'");
    MMS_CHECK(std::isfinite(o.wind_mps) && o.wind_mps >= 0.0, "wind-mps must be finite and >= 0, got ", o.wind_mps);
    // Above the aircraft's own speed (~25 m/s) no mission can be flown; 100 m/s bounds the
    // numbers the dynamics see (a typo like 1e9 is refused, not integrated).
    MMS_CHECK(o.wind_mps <= max_wind_mps, "wind-mps must be at most ", max_wind_mps, " m/s, got ", o.wind_mps);
    MMS_CHECK(std::isfinite(o.wind_from_deg), "wind-from-deg must be finite, got ", o.wind_from_deg);
    (void)plan_wind_of(o);
    MMS_CHECK(std::isfinite(o.duration_s) && o.duration_s >= 0.0, "duration-s must be finite and >= 0, got ",
              o.duration_s);
    MMS_CHECK(o.threads <= 1024, "threads must be at most 1024, got ", o.threads);
    MMS_CHECK(one_of(o.protection, {"safety-radius", "well-clear"}),
              "protection must be safety-radius or well-clear, got '", o.protection, "'");
    for (const auto& [key, v] :
         {std::pair{"well-clear-h-m", o.well_clear_h_m}, std::pair{"well-clear-v-m", o.well_clear_v_m}})
        MMS_CHECK(std::isfinite(v) && v > 0.0 && v <= 1e4, key, " must be in (0, 10000] m, got ", v);
    MMS_CHECK(o.max_replans <= 100, "max-replans must be at most 100, got ", o.max_replans);
    MMS_CHECK(!o.out.empty(), "out must name a directory");
    require_solve_rate(o.solve_hz, "solve-hz");
}

} // namespace mms::io
