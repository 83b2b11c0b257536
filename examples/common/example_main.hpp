// examples/common/example_main.hpp — plumbing shared by the examples: the exit-code convention
// (0 ok, 1 the mission/planning failed, 2 bad input or usage, one line), small flag parsers and
// the closing line's words.
// Outputs go through io::StagedOutputFolder (io/output_folder.hpp), the one safe-output mechanism.
#pragma once

#include <cmath>
#include <cstdio>
#include <exception>
#include <sstream>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "mms/core/error.hpp"

namespace mms::examples {

inline constexpr int exit_ok = 0;
inline constexpr int exit_failed = 1;
inline constexpr int exit_bad_input = 2;

/// Parses "a,b,c" into three finite numbers; `flag` names the option in the error.
inline std::vector<double> parse_triple(const std::string& text, const char* flag)
{
    std::vector<double> v;
    std::stringstream ss(text);
    std::string item;
    while (std::getline(ss, item, ',')) {
        try {
            std::size_t used = 0;
            const double d = std::stod(item, &used);
            MMS_CHECK(used == item.size() && std::isfinite(d), flag, ": '", item, "' is not a finite number");
            v.push_back(d);
        } catch (const std::logic_error&) {
            fail(flag, ": '", item, "' is not a number");
        }
    }
    MMS_CHECK(v.size() == 3, flag, " needs three comma-separated numbers, got '", text, "'");
    return v;
}

/// The closing line's words for the nearest obstacle: "obstacle passed at 184 m", or "no
/// obstacle flown" when there was none (the separation is then +inf, not a distance to print).
inline std::string obstacle_passed(double min_separation_m)
{
    if (std::isinf(min_separation_m) && min_separation_m > 0.0) return "no obstacle flown";
    char buf[64];
    std::snprintf(buf, sizeof buf, "obstacle passed at %.0f m", min_separation_m);
    return buf;
}

/// The flags that switch sense & avoid's two newest rules off for studies (mission, campaign):
/// --present-course-only (SenseAndAvoidSettings::judge_along_plan) and --no-terrain-back-to-path
/// (terrain_back_to_path); `scope` opens each help text ("--encounters: " for the campaign).
inline void add_avoidance_rule_flags(CLI::App& app, bool& present_course_only, bool& no_terrain_back_to_path,
                                     const std::string& scope = "")
{
    app.add_flag("--present-course-only", present_course_only,
                 scope + "a collision course judged on the present course only, not also along the planned path "
                         "ahead (a study of SenseAndAvoidSettings::judge_along_plan)");
    app.add_flag("--no-terrain-back-to-path", no_terrain_back_to_path,
                 scope + "where no course of the cone clears the terrain, its clearest course and a climb, not the "
                         "way back to the planned path (a study of SenseAndAvoidSettings::terrain_back_to_path)");
}

/// Runs `body()` (which returns the exit code) after CLI11 parsing: usage errors and mms::Error
/// print one line on stderr and return 2; --help prints the usage and returns 0.
template <class Body>
int run_example(CLI::App& app, int argc, char** argv, Body&& body)
{
    try {
        app.parse(argc, argv);
    } catch (const CLI::Success& e) {
        return app.exit(e);
    } catch (const CLI::ParseError& e) {
        std::fprintf(stderr, "%s: %s (see --help)\n", app.get_name().c_str(), e.what());
        return exit_bad_input;
    }
    try {
        return body();
    } catch (const mms::Error& e) {
        std::fprintf(stderr, "%s: error: %s\n", app.get_name().c_str(), e.what());
        return exit_bad_input;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "%s: error: %s\n", app.get_name().c_str(), e.what());
        return exit_bad_input;
    }
}

} // namespace mms::examples
