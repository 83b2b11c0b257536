// The mission program's JSON config (examples/common/mission_config.hpp): every key of the table applies, flags
// given on the command line win, comments are allowed; unknown keys, wrong types and documents
// that are not JSON throw one-line mms::Error naming the key and the type.
#include <catch2/catch.hpp>

#include <string>
#include <string_view>

#include "mms/control/presets.hpp"
#include "common/mission_config.hpp"
#include "mms_build_paths.hpp"

using namespace mms;
using io::MissionOptions;

namespace {
auto none = [](std::string_view) { return false; };

std::string error_of(std::string_view doc)
{
    MissionOptions o;
    try {
        io::apply_mission_config(doc, o, none, "cfg.json");
    } catch (const Error& e) {
        return e.what();
    }
    return "";
}
} // namespace

TEST_CASE("mission config: every key sets its option, comments allowed", "[io][config]")
{
    const std::string doc = R"({
        // the Aosta tile
        "dem": "N45E007.hgt", "start": [45.737, 7.32, 950], "goal": "45.598,7.795,750",
        "controller": "nmpc", "optimizer": "cem", "seed": 77, /* two obstacles */
        "obstacle": [[45.7, 7.4, 900, 50], "45.65,7.6,800,30"],
        "intruder": [45.7, 7.5, 900, 20, 0, -15, 0], "no-obstacle": false,
        "wind-mps": 5, "wind-from-deg": 270.5, "turbulence": "light", "plan-wind": "6,250",
        "wind-source": "oracle", "range-source": "tracked", "present-course-only": true,
        "no-terrain-back-to-path": true, "protection": "well-clear", "well-clear-h-m": 700, "well-clear-v-m": 150,
        "duration-s": 30.5, "solve-hz": 10, "threads": 2, "no-fly": [45.7, 7.45, 900, 300, 60], "max-replans": 2,
        "out": "out/x"
    })";
    MissionOptions o;
    o.no_obstacle = true; // the document's false must be applied, not the default kept
    io::apply_mission_config(doc, o, none);
    CHECK(o.dem == "N45E007.hgt");
    CHECK(o.start == "45.737,7.32,950");
    CHECK(o.goal == "45.598,7.795,750");
    CHECK(o.controller == "nmpc");
    CHECK(o.optimizer == "cem");
    CHECK(o.seed == 77);
    REQUIRE(o.obstacles.size() == 2);
    CHECK(o.obstacles[0] == "45.7,7.4,900,50");
    CHECK(o.obstacles[1] == "45.65,7.6,800,30");
    REQUIRE(o.intruders.size() == 1);
    CHECK(o.intruders[0] == "45.7,7.5,900,20,0,-15,0");
    CHECK(o.wind_mps == 5.0);
    CHECK(o.wind_from_deg == 270.5);
    CHECK(o.turbulence == "light");
    CHECK_FALSE(o.no_obstacle); // true would contradict the obstacles above: the next case sets it
    CHECK(o.wind_source == "oracle");
    CHECK(o.range_source == "tracked");
    CHECK(o.present_course_only);
    CHECK(o.no_terrain_back_to_path);
    CHECK(o.protection == "well-clear");
    CHECK(o.well_clear_h_m == 700.0);
    CHECK(o.well_clear_v_m == 150.0);
    CHECK(o.plan_wind == "6,250");
    CHECK(io::plan_wind_of(o).speed_mps == 6.0);
    CHECK(io::plan_wind_of(o).from_deg == 250.0);
    CHECK(o.duration_s == 30.5);
    CHECK(o.solve_hz == 10.0);
    CHECK(o.threads == 2);
    REQUIRE(o.no_fly.size() == 1);
    CHECK(o.no_fly[0] == "45.7,7.45,900,300,60");
    CHECK(o.max_replans == 2);
    CHECK(o.out == "out/x");
    CHECK_NOTHROW(io::validate_mission_options(o));
    // Every key of the table was exercised by this document.
    const io::Json j = io::Json::parse(doc, nullptr, true, true);
    for (const auto& k : io::mission_config_keys()) CHECK(j.contains(k.key));
    CHECK(j.size() == io::mission_config_keys().size());
}

TEST_CASE("mission config: the no-obstacle flag is true or false", "[io][config]")
{
    MissionOptions o;
    io::apply_mission_config(R"({"no-obstacle": true})", o, none);
    CHECK(o.no_obstacle);
    CHECK_NOTHROW(io::validate_mission_options(o));
    io::apply_mission_config(R"({"no-obstacle": false})", o, none);
    CHECK_FALSE(o.no_obstacle);
}

TEST_CASE("mission config: flags given on the command line win", "[io][config]")
{
    MissionOptions o;
    o.seed = 5;
    o.optimizer = "pcx";
    io::apply_mission_config(R"({"seed": 9, "optimizer": "rs", "wind-mps": 3})", o,
                             [](std::string_view k) { return k == "seed" || k == "optimizer"; });
    CHECK(o.seed == 5);
    CHECK(o.optimizer == "pcx");
    CHECK(o.wind_mps == 3.0);
}

TEST_CASE("mission config: bad documents name the key and the type in one line", "[io][config]")
{
    auto has = [](const std::string& msg, const char* part) {
        INFO(msg);
        CHECK(msg.find(part) != std::string::npos);
        CHECK(msg.find('\n') == std::string::npos);
    };
    has(error_of("{\"seed\": 1,"), "cfg.json: not JSON");
    has(error_of("not json"), "not JSON");
    has(error_of(""), "not JSON");
    has(error_of("[1, 2]"), "top level must be a JSON object");
    has(error_of(R"({"sed": 1})"), "unknown key 'sed'");
    has(error_of(R"({"seed": "1"})"), "key 'seed' must be a non-negative integer, got string");
    has(error_of(R"({"seed": -1})"), "key 'seed' must be a non-negative integer, got integer -1");
    has(error_of(R"({"threads": 1.5})"), "key 'threads' must be a non-negative integer");
    has(error_of(R"({"wind-mps": "fast"})"), "key 'wind-mps' must be a number, got string");
    has(error_of(R"({"optimizer": 3})"), "key 'optimizer' must be a string, got integer");
    has(error_of(R"({"no-obstacle": 1})"), "key 'no-obstacle' must be true or false, got integer 1");
    has(error_of(R"({"no-obstacle": "yes"})"), "key 'no-obstacle' must be true or false, got string");
    has(error_of(R"({"start": [1, "2", 3]})"), "key 'start' must be a position");
    has(error_of(R"({"obstacle": {"x": 1}})"), "key 'obstacle' must be an entry");
    has(error_of(R"({"obstacle": [true]})"), "key 'obstacle' must be an entry");
    has(error_of(R"({"config": "other.json"})"), "unknown key 'config'");
}

TEST_CASE("mission config: value checks after the merge", "[io][config]")
{
    MissionOptions o;
    CHECK_NOTHROW(io::validate_mission_options(o));
    o.optimizer = "sgd";
    CHECK_THROWS_WITH(io::validate_mission_options(o), Catch::Contains("optimizer must be ga, pcx, rs or cem"));
    o = {};
    o.controller = "pid";
    CHECK_THROWS_WITH(io::validate_mission_options(o), Catch::Contains("controller must be nmpc or l1tecs"));
    // L1/TECS has no sense & avoid: only without the default obstacle, and with no other.
    o.controller = "l1tecs";
    CHECK_THROWS_WITH(io::validate_mission_options(o), Catch::Contains("controller l1tecs has no sense & avoid"));
    o.no_obstacle = true;
    CHECK_NOTHROW(io::validate_mission_options(o));
    o.no_fly = {"1,2,900,50,10"};
    CHECK_THROWS_WITH(io::validate_mission_options(o), Catch::Contains("controller l1tecs has no sense & avoid"));
    o = {};
    o.turbulence = "gusty";
    CHECK_THROWS_WITH(io::validate_mission_options(o), Catch::Contains("turbulence"));
    o = {};
    o.wind_mps = -1.0;
    CHECK_THROWS_WITH(io::validate_mission_options(o), Catch::Contains("wind-mps"));
    o = {};
    o.duration_s = std::nan("");
    CHECK_THROWS_WITH(io::validate_mission_options(o), Catch::Contains("duration-s"));
    // The solve rate must fall on whole 40 Hz steps: 1, 2, 4, 5, 8, 10, 20, 40 and nothing else.
    for (double hz : {1.0, 2.0, 4.0, 5.0, 8.0, 10.0, 20.0, 40.0}) {
        o = {};
        o.solve_hz = hz;
        CHECK_NOTHROW(io::validate_mission_options(o));
    }
    for (double hz : {3.0, 0.0, -10.0, 80.0, 0.5, std::nan(""), HUGE_VAL}) {
        o = {};
        o.solve_hz = hz;
        CHECK_THROWS_WITH(io::validate_mission_options(o), Catch::Contains("solve-hz must divide the 40 Hz"));
    }
    // The rate named in io is the one the NMPC integrates at.
    CHECK(io::mission_integration_hz == control::paper_nmpc_settings().horizon.integration_hz);
}

TEST_CASE("mission config: arbitrary bytes never crash, only throw mms::Error", "[io][config]")
{
    // A poor man's fuzz pass over mutations of a valid document (the real fuzzer can reuse the
    // same entry point: apply_mission_config on a byte buffer).
    const std::string base = R"({"seed": 3, "obstacle": [[1,2,3,4]], "start": "1,2,3", "wind-mps": 2.5})";
    std::uint64_t x = 0x9e3779b97f4a7c15ULL;
    int errors = 0, ok = 0;
    for (int i = 0; i < 3000; ++i) {
        std::string doc = base;
        for (int m = 0; m < 3; ++m) {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            doc[x % doc.size()] = static_cast<char>((x >> 20) & 0xff);
        }
        MissionOptions o;
        try {
            io::apply_mission_config(doc, o, none);
            ++ok;
        } catch (const Error&) {
            ++errors;
        }
    }
    CHECK(errors > 0);
    CHECK(ok + errors == 3000);
}

TEST_CASE("mission config: the documented example examples/mission.json is valid", "[io][config]")
{
    MissionOptions o;
    io::apply_mission_config_file(std::string(MMS_SOURCE_DIR) + "/examples/mission.json", o, none);
    CHECK_NOTHROW(io::validate_mission_options(o));
    CHECK(o.dem.find("N45E007.hgt") != std::string::npos);
    CHECK(o.obstacles.size() == 1);
    CHECK(o.intruders.empty());
}
