// mms/control/solve_situation_file.hpp — the text file of a recorded NMPC solve situation
// (control/solve_situation.hpp): situation_text / write_situation, parse_situation /
// read_situation, and the situation files of a folder (bench/data holds the recorded ones).
//
// File format (UTF-8 text, one `key values...` line each, `#` starts a comment line; numbers
// round-trip exactly: shortest form of std::to_chars, inf and nan allowed where the code allows
// them). A malformed file throws mms::Error naming the file, the line and the problem.
#pragma once

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstddef>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <optional>
#include <sstream>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "mms/control/solve_situation.hpp"
#include "mms/core/error.hpp"

namespace mms::control {

namespace detail::situation_io {

inline void put(std::string& out, double v)
{
    char buf[40];
    const auto r = std::to_chars(buf, buf + sizeof buf, v);
    out += ' ';
    out.append(buf, r.ptr);
}
inline void put(std::string& out, float v)
{
    char buf[24];
    const auto r = std::to_chars(buf, buf + sizeof buf, v);
    out += ' ';
    out.append(buf, r.ptr);
}
inline void put(std::string& out, bool v) { out += v ? " 1" : " 0"; }
template <class Derived>
void put_all(std::string& out, const Eigen::DenseBase<Derived>& v)
{
    for (Eigen::Index i = 0; i < v.size(); ++i) put(out, static_cast<double>(v.derived().data()[i]));
}
template <class... V>
void line(std::string& out, std::string_view key, const V&... v)
{
    out += key;
    (..., put(out, v));
    out += '\n';
}
template <class Derived>
void vec_line(std::string& out, std::string_view key, const Eigen::DenseBase<Derived>& v, bool counted)
{
    out += key;
    if (counted) out += ' ' + std::to_string(v.size());
    put_all(out, v);
    out += '\n';
}

/// The lines of a file, by key, with their numbers (for error messages).
struct Line {
    int number = 0;
    std::vector<std::string> tokens; ///< after the key
    std::string rest;                ///< the raw text after the key (for `source`)
};

class Parsed {
public:
    Parsed(std::string file, std::istream& in) : file_(std::move(file))
    {
        std::string text;
        int number = 0;
        while (std::getline(in, text)) {
            ++number;
            if (!text.empty() && text.back() == '\r') text.pop_back();
            const auto first = text.find_first_not_of(" \t");
            if (first == std::string::npos || text[first] == '#') continue;
            std::istringstream ls(text.substr(first));
            std::string key;
            ls >> key;
            Line l;
            l.number = number;
            const auto after = text.find_first_not_of(" \t", first + key.size());
            if (after != std::string::npos) l.rest = text.substr(after);
            for (std::string tok; ls >> tok;) l.tokens.push_back(std::move(tok));
            if (key == "ref" || key == "terrain_row") {
                repeated_[key].push_back(std::move(l));
                continue;
            }
            if (!known(key)) fail(file_, ":", number, ": unknown key '", key, "'");
            if (auto it = lines_.find(key); it != lines_.end())
                fail(file_, ":", number, ": '", key, "' given twice (first on line ", it->second.number, ")");
            lines_.emplace(key, std::move(l));
        }
        MMS_CHECK(!in.bad(), file_, ": read error");
    }

    [[nodiscard]] const std::string& file() const noexcept { return file_; }
    [[nodiscard]] bool has(const std::string& key) const { return lines_.count(key) != 0; }
    [[nodiscard]] const Line& get(const std::string& key) const
    {
        const auto it = lines_.find(key);
        if (it == lines_.end()) fail(file_, ": missing line '", key, " ...'");
        return it->second;
    }
    [[nodiscard]] const std::vector<Line>& repeated(const std::string& key) const
    {
        static const std::vector<Line> none;
        const auto it = repeated_.find(key);
        return it == repeated_.end() ? none : it->second;
    }

    [[noreturn]] void bad(const Line& l, std::string_view key, const std::string& what) const
    {
        fail(file_, ":", l.number, ": '", key, "': ", what);
    }

    template <class T>
    T number(const Line& l, std::string_view key, std::size_t i) const
    {
        if (i >= l.tokens.size()) bad(l, key, "too few values");
        const std::string& t = l.tokens[i];
        T v{};
        const auto [end, ec] = std::from_chars(t.data(), t.data() + t.size(), v);
        if (ec != std::errc() || end != t.data() + t.size()) bad(l, key, "'" + t + "' is not a number");
        return v;
    }
    /// Exactly `n` numbers on the line.
    std::vector<double> numbers(const std::string& key, std::size_t n) const { return numbers(get(key), key, n); }
    std::vector<double> numbers(const Line& l, std::string_view key, std::size_t n) const
    {
        if (l.tokens.size() != n)
            bad(l, key, "needs " + std::to_string(n) + " values, got " + std::to_string(l.tokens.size()));
        std::vector<double> v(n);
        for (std::size_t i = 0; i < n; ++i) v[i] = number<double>(l, key, i);
        return v;
    }
    /// A count followed by that many numbers.
    Eigen::VectorXd counted(const std::string& key) const
    {
        const Line& l = get(key);
        const long n = count(l, key, 0, 100000);
        if (l.tokens.size() != static_cast<std::size_t>(n) + 1)
            bad(l, key, "announces " + std::to_string(n) + " values, has " + std::to_string(l.tokens.size() - 1));
        Eigen::VectorXd v(n);
        for (long i = 0; i < n; ++i) v[i] = number<double>(l, key, static_cast<std::size_t>(i) + 1);
        return v;
    }
    long count(const Line& l, std::string_view key, std::size_t i, long max) const
    {
        const long n = number<long>(l, key, i);
        if (n < 0 || n > max) bad(l, key, "count " + std::to_string(n) + " outside [0, " + std::to_string(max) + "]");
        return n;
    }
    bool flag(const Line& l, std::string_view key, std::size_t i) const
    {
        const double v = number<double>(l, key, i);
        if (v != 0.0 && v != 1.0) bad(l, key, "value " + std::to_string(i + 1) + " must be 0 or 1");
        return v == 1.0;
    }
    template <int N>
    Eigen::Matrix<double, N, 1> fixed(const std::string& key) const
    {
        const auto v = numbers(key, N);
        return Eigen::Matrix<double, N, 1>(v.data());
    }

private:
    static bool known(const std::string& k)
    {
        static const char* const keys[] = {"mms_solve_situation",
                                           "source",
                                           "model",
                                           "mode",
                                           "t_s",
                                           "state",
                                           "applied_command",
                                           "warm_start",
                                           "wind_steady_ned",
                                           "wind_gust_body",
                                           "horizon",
                                           "slope_lower",
                                           "slope_upper",
                                           "command_lower",
                                           "command_upper",
                                           "reference",
                                           "position_tracking",
                                           "position_axes",
                                           "course_climb_tracking",
                                           "attitude_tracking",
                                           "airspeed_hold",
                                           "sideslip_penalty",
                                           "rate_limits",
                                           "attitude_limits",
                                           "command_effort_weight",
                                           "command_effort_nominal",
                                           "command_effort_from_applied",
                                           "slope_effort_weight",
                                           "terrain_clearance",
                                           "terrain",
                                           "feature_term",
                                           "decision",
                                           "recorded_cost",
                                           "best_known_cost",
                                           "best_known_decision"};
        return std::find(std::begin(keys), std::end(keys), k) != std::end(keys);
    }

    std::string file_;
    std::map<std::string, Line> lines_;
    std::map<std::string, std::vector<Line>> repeated_;
};

inline void read_reference(const Parsed& p, SolveSituation& s)
{
    const Line& hdr = p.get("reference");
    if (hdr.tokens.size() != 2) p.bad(hdr, "reference", "needs 'dt points'");
    s.reference.dt = p.number<double>(hdr, "reference", 0);
    const long n = p.count(hdr, "reference", 1, 100001);
    s.reference.points.assign(static_cast<std::size_t>(n), {});
    std::vector<int> seen(static_cast<std::size_t>(n), 0);
    const auto& refs = p.repeated("ref");
    for (const Line& l : refs) {
        // 11 values; files written before the ground speed was recorded have 10 (ground speed = airspeed).
        auto v = p.numbers(l, "ref", l.tokens.size() == 10 ? 10 : 11);
        if (v.size() == 10) v.push_back(v[8]);
        const double k = v[0];
        if (!(k >= 0 && k < static_cast<double>(n)) || k != std::floor(k))
            p.bad(l, "ref", "index " + l.tokens[0] + " outside 0.." + std::to_string(n - 1));
        const auto i = static_cast<std::size_t>(k);
        if (seen[i]++) p.bad(l, "ref", "index " + l.tokens[0] + " given twice");
        auto& r = s.reference.points[i];
        r.t_s = v[1];
        r.path_t_s = v[2];
        r.position_ned = Vec3(v[3], v[4], v[5]);
        r.course = v[6];
        r.climb = v[7];
        r.airspeed = v[8];
        r.course_rate = v[9];
        r.ground_speed = v[10];
        for (double x : v)
            if (!std::isfinite(x)) p.bad(l, "ref", "values must be finite");
    }
    if (refs.size() != static_cast<std::size_t>(n))
        fail(p.file(), ":", hdr.number, ": 'reference' announces ", n, " points, the file has ", refs.size(),
             " 'ref' lines");
}

inline void read_terrain(const Parsed& p, SolveSituation& s)
{
    const Line& hdr = p.get("terrain");
    if (hdr.tokens.size() == 1 && hdr.tokens[0] == "none") {
        s.terrain.reset();
        MMS_CHECK(p.repeated("terrain_row").empty(), p.file(), ": 'terrain none' with 'terrain_row' lines");
        return;
    }
    const auto v = p.numbers(hdr, "terrain", 6);
    terrain::GridGeometry g{v[0],
                            v[1],
                            v[2],
                            v[3],
                            static_cast<int>(p.count(hdr, "terrain", 4, 4096)),
                            static_cast<int>(p.count(hdr, "terrain", 5, 4096))};
    const auto& rows = p.repeated("terrain_row");
    if (rows.size() != static_cast<std::size_t>(g.rows))
        fail(p.file(), ":", hdr.number, ": 'terrain' announces ", g.rows, " rows, the file has ", rows.size(),
             " 'terrain_row' lines");
    std::vector<float> h(static_cast<std::size_t>(g.rows) * static_cast<std::size_t>(g.cols));
    std::vector<int> seen(static_cast<std::size_t>(g.rows), 0);
    for (const Line& l : rows) {
        if (l.tokens.size() != static_cast<std::size_t>(g.cols) + 1)
            p.bad(l, "terrain_row", "needs the row index and " + std::to_string(g.cols) + " heights");
        const long r = p.count(l, "terrain_row", 0, g.rows - 1);
        if (seen[static_cast<std::size_t>(r)]++) p.bad(l, "terrain_row", "row " + std::to_string(r) + " given twice");
        for (int c = 0; c < g.cols; ++c)
            h[static_cast<std::size_t>(r) * static_cast<std::size_t>(g.cols) + static_cast<std::size_t>(c)] =
                p.number<float>(l, "terrain_row", static_cast<std::size_t>(c) + 1);
    }
    try {
        s.terrain.emplace(g, std::move(h));
    } catch (const Error& e) {
        fail(p.file(), ":", hdr.number, ": 'terrain': ", e.what());
    }
}

inline void read_cost(const Parsed& p, SolveSituation& s)
{
    auto& c = s.cost;
    c.get<PositionTracking>().weight = p.fixed<3>("position_tracking");
    if (p.has("position_axes")) { // absent in files written before the path axes: NED
        const double a = p.numbers("position_axes", 1)[0];
        MMS_CHECK(a == 0.0 || a == 1.0, p.file(), ": 'position_axes' must be 0 (ned) or 1 (path), got ", a);
        c.get<PositionTracking>().axes = static_cast<PositionAxes>(static_cast<int>(a));
    }
    {
        const auto v = p.numbers("course_climb_tracking", 3);
        c.get<CourseClimbTracking>() = {v[0], v[1], v[2]};
    }
    {
        const Line& l = p.get("attitude_tracking");
        const auto v = p.numbers(l, "attitude_tracking", 6);
        c.get<AttitudeTracking>() = {v[0], v[1], v[2], v[3], p.flag(l, "attitude_tracking", 4), v[5]};
    }
    {
        // Two values (weight, convergence time) before the energy weight was recorded, three
        // before the bend's floor.
        const Line& l = p.get("airspeed_hold");
        const auto v = p.numbers(l, "airspeed_hold", std::clamp<std::size_t>(l.tokens.size(), 2, 4));
        const auto at = [&](std::size_t i) { return i < v.size() ? v[i] : 0.0; };
        c.get<AirspeedHold>() = {v[0], v[1], at(2), at(3)};
    }
    c.get<SideslipPenalty>().weight = p.numbers("sideslip_penalty", 1)[0];
    {
        const Line& l = p.get("rate_limits");
        const auto v = p.numbers(l, "rate_limits", 5);
        c.get<RateLimits>() = {Vec3(v[0], v[1], v[2]), v[3], p.flag(l, "rate_limits", 4)};
    }
    {
        const auto v = p.numbers("attitude_limits", 3);
        c.get<AttitudeLimits>() = {v[0], v[1], v[2]};
    }
    {
        auto& e = c.get<CommandEffort>();
        e.weight = p.counted("command_effort_weight");
        e.nominal = p.counted("command_effort_nominal");
        const Line& l = p.get("command_effort_from_applied");
        p.numbers(l, "command_effort_from_applied", 1);
        e.nominal_from_applied = p.flag(l, "command_effort_from_applied", 0);
    }
    c.get<SlopeEffort>().weight = p.counted("slope_effort_weight");
    {
        const auto v = p.numbers("terrain_clearance", 3);
        auto& t = c.get<TerrainClearance>();
        t.margin_m = v[0];
        t.min_clearance_m = v[1];
        t.weight = v[2];
    }
    {
        const Line& l = p.get("feature_term");
        const auto v = p.numbers(l, "feature_term", 17);
        auto& f = c.get<FeatureTerm>();
        f.active = p.flag(l, "feature_term", 0);
        f.t0_s = v[1];
        f.obstacle_ned = Vec3(v[2], v[3], v[4]);
        f.obstacle_velocity_ned = Vec3(v[5], v[6], v[7]);
        f.obstacle_radius_m = v[8];
        f.reference = sensing::Feature{v[9], v[10], p.flag(l, "feature_term", 11)};
        f.sigma_weight = v[12];
        f.zeta_weight = v[13];
        f.zeta_one_sided = p.flag(l, "feature_term", 14);
        f.zeta_clear_side = v[15];
        f.level_frame = p.flag(l, "feature_term", 16);
    }
}

} // namespace detail::situation_io

/// The situation as the text of its file (see the format in the header comment).
[[nodiscard]] inline std::string situation_text(const SolveSituation& s)
{
    using namespace detail::situation_io;
    s.validate();
    std::string o;
    o += "# mms NMPC solve situation (mms/control/solve_situation.hpp); regenerate: bench/data/README.md\n";
    o += "mms_solve_situation " + std::to_string(SolveSituation::format_version) + "\n";
    std::string src = s.source;
    std::replace(src.begin(), src.end(), '\n', ' ');
    o += "source " + src + "\n";
    o += std::string("model ") + SolveSituation::model_name + "\n";
    o += "mode " + s.mode + "\n";
    line(o, "t_s", s.t_s);
    vec_line(o, "state", s.state, false);
    vec_line(o, "applied_command", s.applied_command, false);
    vec_line(o, "warm_start", s.warm_start, true);
    vec_line(o, "wind_steady_ned", s.wind.steady_ned, false);
    vec_line(o, "wind_gust_body", s.wind.gust_body, false);
    line(o, "horizon", s.horizon.prediction_s, s.horizon.command_s, s.horizon.command_hz, s.horizon.integration_hz);
    vec_line(o, "slope_lower", s.slope_lower, false);
    vec_line(o, "slope_upper", s.slope_upper, false);
    vec_line(o, "command_lower", s.command_lower, false);
    vec_line(o, "command_upper", s.command_upper, false);
    o += "# ref k t_s path_t_s north_m east_m down_m course_rad climb_rad airspeed_mps course_rate_radps "
         "ground_speed_mps\n";
    line(o, "reference", s.reference.dt);
    o.pop_back();
    o += ' ' + std::to_string(s.reference.points.size()) + '\n';
    for (std::size_t k = 0; k < s.reference.points.size(); ++k) {
        const auto& r = s.reference.points[k];
        o += "ref " + std::to_string(k);
        for (double v : {r.t_s, r.path_t_s, r.position_ned.x(), r.position_ned.y(), r.position_ned.z(), r.course,
                         r.climb, r.airspeed, r.course_rate, ground_speed_of(r)})
            put(o, v);
        o += '\n';
    }
    const auto& c = s.cost;
    vec_line(o, "position_tracking", c.get<PositionTracking>().weight, false);
    line(o, "position_axes", static_cast<double>(static_cast<int>(c.get<PositionTracking>().axes)));
    const auto& cc = c.get<CourseClimbTracking>();
    line(o, "course_climb_tracking", cc.course_weight, cc.climb_weight, cc.convergence_time_s);
    const auto& at = c.get<AttitudeTracking>();
    line(o, "attitude_tracking", at.bank_weight, at.pitch_weight, at.pitch_offset_rad, at.gravity,
         at.offset_from_measured_alpha, at.convergence_time_s);
    line(o, "airspeed_hold", c.get<AirspeedHold>().weight, c.get<AirspeedHold>().convergence_time_s,
         c.get<AirspeedHold>().energy_weight, c.get<AirspeedHold>().bend_floor_mps);
    line(o, "sideslip_penalty", c.get<SideslipPenalty>().weight);
    const auto& rl = c.get<RateLimits>();
    line(o, "rate_limits", rl.limit_radps.x(), rl.limit_radps.y(), rl.limit_radps.z(), rl.weight,
         rl.about_reference_turn);
    const auto& al = c.get<AttitudeLimits>();
    line(o, "attitude_limits", al.max_bank_rad, al.max_pitch_rad, al.weight);
    const auto& ce = c.get<CommandEffort>();
    vec_line(o, "command_effort_weight", ce.weight, true);
    vec_line(o, "command_effort_nominal", ce.nominal, true);
    line(o, "command_effort_from_applied", ce.nominal_from_applied);
    vec_line(o, "slope_effort_weight", c.get<SlopeEffort>().weight, true);
    const auto& tc = c.get<TerrainClearance>();
    line(o, "terrain_clearance", tc.margin_m, tc.min_clearance_m, tc.weight);
    const auto& f = c.get<FeatureTerm>();
    o +=
        "# feature_term active t0_s obstacle_ned(3) velocity_ned(3) radius_m sigma_ref zeta_ref at_pole sigma_w zeta_w one_sided clear_side level_frame\n";
    line(o, "feature_term", f.active, f.t0_s, f.obstacle_ned.x(), f.obstacle_ned.y(), f.obstacle_ned.z(),
         f.obstacle_velocity_ned.x(), f.obstacle_velocity_ned.y(), f.obstacle_velocity_ned.z(), f.obstacle_radius_m,
         f.reference.sigma, f.reference.zeta, f.reference.at_pole, f.sigma_weight, f.zeta_weight, f.zeta_one_sided,
         f.zeta_clear_side, f.level_frame);
    if (!s.terrain) {
        o += "terrain none\n";
    } else {
        const auto& g = s.terrain->geometry();
        o +=
            "# terrain origin_north_m origin_east_m spacing_north_m spacing_east_m rows cols; terrain_row r heights_m (row 0 south)\n";
        line(o, "terrain", g.origin_north_m, g.origin_east_m, g.spacing_north_m, g.spacing_east_m);
        o.pop_back();
        o += ' ' + std::to_string(g.rows) + ' ' + std::to_string(g.cols) + '\n';
        for (int r = 0; r < g.rows; ++r) {
            o += "terrain_row " + std::to_string(r);
            for (int col = 0; col < g.cols; ++col) put(o, static_cast<float>(s.terrain->at(r, col)));
            o += '\n';
        }
    }
    vec_line(o, "decision", s.decision, true);
    line(o, "recorded_cost", s.recorded_cost);
    if (s.best_known_decision.size() > 0) {
        line(o, "best_known_cost", s.best_known_cost);
        vec_line(o, "best_known_decision", s.best_known_decision, true);
    }
    return o;
}

/// Writes the situation to `file` (throws mms::Error when it cannot).
inline void write_situation(const std::filesystem::path& file, const SolveSituation& s)
{
    const std::string text = situation_text(s);
    std::ofstream out(file, std::ios::binary | std::ios::trunc);
    MMS_CHECK(out.good(), file.string(), ": cannot open for writing");
    out << text;
    out.close();
    MMS_CHECK(out.good(), file.string(), ": write failed");
}

/// Parses a situation from `in`; `name` is the file name the messages give.
[[nodiscard]] inline SolveSituation parse_situation(std::istream& in, const std::string& name)
{
    using namespace detail::situation_io;
    const Parsed p(name, in);
    SolveSituation s;
    {
        const Line& l = p.get("mms_solve_situation");
        const auto v = p.numbers(l, "mms_solve_situation", 1);
        if (v[0] != SolveSituation::format_version)
            p.bad(l, "mms_solve_situation",
                  "format " + l.tokens[0] + " is not the supported " + std::to_string(SolveSituation::format_version));
    }
    {
        const Line& l = p.get("model");
        if (l.tokens.size() != 1 || l.tokens[0] != SolveSituation::model_name)
            p.bad(l, "model", "'" + l.rest + "' is not " + SolveSituation::model_name);
    }
    s.source = p.has("source") ? p.get("source").rest : std::string();
    {
        const Line& l = p.get("mode");
        if (l.tokens.size() != 1) p.bad(l, "mode", "needs one word");
        s.mode = l.tokens[0];
        if (s.mode != "tracking" && s.mode != "avoiding" && s.mode != "rejoining")
            p.bad(l, "mode", "'" + s.mode + "' is not tracking, avoiding or rejoining");
    }
    s.t_s = p.numbers("t_s", 1)[0];
    s.state = p.fixed<13>("state");
    s.applied_command = p.fixed<4>("applied_command");
    s.warm_start = p.counted("warm_start");
    s.wind.steady_ned = p.fixed<3>("wind_steady_ned");
    s.wind.gust_body = p.fixed<3>("wind_gust_body");
    {
        const auto v = p.numbers("horizon", 4);
        s.horizon = Horizon{v[0], v[1], v[2], v[3]};
    }
    s.slope_lower = p.fixed<4>("slope_lower");
    s.slope_upper = p.fixed<4>("slope_upper");
    s.command_lower = p.fixed<4>("command_lower");
    s.command_upper = p.fixed<4>("command_upper");
    read_reference(p, s);
    read_cost(p, s);
    read_terrain(p, s);
    s.decision = p.counted("decision");
    s.recorded_cost = p.numbers("recorded_cost", 1)[0];
    if (p.has("best_known_cost") || p.has("best_known_decision")) {
        s.best_known_cost = p.numbers("best_known_cost", 1)[0];
        s.best_known_decision = p.counted("best_known_decision");
    }
    try {
        s.validate();
    } catch (const Error& e) {
        fail(name, ": ", e.what());
    }
    return s;
}

/// Reads a situation file (throws mms::Error naming the file and line of a problem).
[[nodiscard]] inline SolveSituation read_situation(const std::filesystem::path& file)
{
    std::ifstream in(file, std::ios::binary);
    MMS_CHECK(in.good(), file.string(), ": cannot open");
    return parse_situation(in, file.string());
}

/// The `*.situation` files of a directory, sorted by name (throws when there is none).
[[nodiscard]] inline std::vector<std::filesystem::path> situation_files(const std::filesystem::path& dir)
{
    MMS_CHECK(std::filesystem::is_directory(dir), dir.string(), ": not a directory of situations");
    std::vector<std::filesystem::path> files;
    for (const auto& e : std::filesystem::directory_iterator(dir))
        if (e.is_regular_file() && e.path().extension() == ".situation") files.push_back(e.path());
    std::sort(files.begin(), files.end());
    MMS_CHECK(!files.empty(), dir.string(), ": no *.situation files");
    return files;
}

} // namespace mms::control
