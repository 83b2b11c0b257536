// bench_planning — the path planner's speed (paper section 2): the valley way out on the embedded
// synthetic valley (90 m spacing) for KA* with both cost policies, grid A* and Theta*, side by
// side; start/goal pairs on the real Aosta tile (../shared/data, skipped when absent) planned on
// the conservative 90 m grid and verified on the SOURCE tile; then KA*'s scaling with map size
// and with obstacle density.
//
// Reproduce: bench_planning --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
//            bench_planning --benchmark_filter=RealTile   (the real-tile table)
// The CI smoke run (bench/CMakeLists.txt) excludes the slow ones with
// --benchmark_filter='-BM_OMPL|BM_RealTile|BM_MapSize_KAStar_AStar/1201' (seconds each).
// Counters: expansions, path length (m), found (1/0), length / straight line, and on the real
// tile source_clearance_m (minimum clearance on the source DEM) and feasible (source verifier).
#include <benchmark/benchmark.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>
#include <map>
#include <memory>
#include <optional>

#include "mms/core/random.hpp"
#include "mms/planning.hpp"
#include "mms/planning/dubins.hpp"
#include "mms/terrain.hpp"
#include "mms/terrain/planning_terrain.hpp"
#include "mms_build_paths.hpp"

namespace {

using namespace mms;
namespace pl = mms::planning;

struct Valley {
    terrain::SyntheticValley v;
    double heading = 0.0;
};

const Valley& valley(int size)
{
    static std::map<int, std::unique_ptr<Valley>> cache;
    auto& slot = cache[size];
    if (!slot) {
        terrain::SyntheticValleyParams p;
        if (size > 0) p.rows = p.cols = size;
        slot = std::make_unique<Valley>();
        slot->v = terrain::make_synthetic_valley(p);
        const Vec3 d = slot->v.centreline[1] - slot->v.centreline[0];
        slot->heading = std::atan2(d.y(), d.x());
    }
    return *slot;
}

pl::GoalRegion goal_at(const Vec3& p)
{
    pl::GoalRegion g;
    g.position = p;
    g.tolerance_m = 300.0;
    g.altitude_tolerance_m = 150.0;
    return g;
}

template <class Result>
void report(benchmark::State& st, const Result& r, const Vec3& a, const Vec3& b)
{
    st.counters["expansions"] = static_cast<double>(r.stats.expansions);
    st.counters["found"] = r ? 1.0 : 0.0;
    st.counters["length_m"] = r ? r.path.length() : 0.0;
    st.counters["length_ratio"] = r ? r.path.length() / (b - a).norm() : 0.0;
}

template <class Cost>
void run_kastar(benchmark::State& st, const terrain::ElevationGrid& grid, const Vec3& start,
                double heading, const Vec3& goal, Cost cost, std::size_t max_exp = 400000,
                std::size_t shot_every = 0)
{
    const pl::KinematicModel model;
    pl::TerrainValiditySettings vs;
    vs.min_clearance_m = 100.0;
    pl::SearchSettings ss;
    ss.max_expansions = max_exp;
    ss.shot.every = shot_every;
    pl::KinematicAStar planner(model, cost, pl::TerrainValidity(grid, vs), ss);
    const pl::KinematicModel::State s0{start, heading, 0.0};
    pl::PlanResult<pl::KinematicModel> r;
    for (auto _ : st) {
        r = planner.plan(s0, goal_at(goal));
        benchmark::DoNotOptimize(r.cost);
    }
    report(st, r, start, goal);
}

pl::AStarCost weighted(double w)
{
    pl::AStarCostSettings s;
    s.heuristic_weight = w;
    return pl::AStarCost(s);
}

/// A Dubins shot every 20 expansions, within 6 km of the goal (dubins_shot.hpp).
constexpr std::size_t shot_every = 20;
/// Weighted A* with the terrain/climb-aware table at the settings that find a path on every
/// real-tile pair (180 m cells, 45 m slabs, a 6 km window, a sky slab 1.5 km above the start and
/// the goal): the 600 m default cells see through the ridges between side valleys, so the search
/// floods the Cogne valley below the pass it must climb to (400k expansions, no path).
/// Weighted A* with the terrain/climb-aware table at the settings that find a path on every
/// real-tile pair (pl::terrain_astar_cost: 180 m cells, 45 m slabs, a 6 km window, a sky slab
/// 1.5 km above the start and the goal): the 600 m default cells see through the ridges between
/// side valleys, so the search floods the Cogne valley below the pass it must climb to.
pl::AStarCost weighted_table(double w) { return pl::AStarCost(pl::terrain_astar_cost(w)); }
/// Anytime KA*, the default planner (pl::terrain_anytime_settings: greedy probes without and with
/// the shot, A* stages with the table and the shot from weight 5 within 2000, full greedy only if
/// nothing).
pl::AnytimeSettings anytime_table() { return pl::terrain_anytime_settings(); }

// --- valley way out, side by side ------------------------------------------------------------

void BM_Valley_KAStar_Greedy(benchmark::State& st)
{
    const auto& v = valley(0);
    run_kastar(st, v.v.grid, v.v.start, v.heading, v.v.exit, pl::GreedyPaperCost{});
}
void BM_Valley_KAStar_AStar(benchmark::State& st)
{
    const auto& v = valley(0);
    run_kastar(st, v.v.grid, v.v.start, v.heading, v.v.exit, weighted(st.range(0) / 10.0));
}

void BM_Valley_KAStar_Anytime(benchmark::State& st)
{
    const auto& v = valley(0);
    pl::TerrainValiditySettings vs;
    vs.min_clearance_m = 100.0;
    pl::AnytimeSettings as;
    as.total_expansions = static_cast<std::size_t>(st.range(0));
    const pl::TerrainValidity valid(v.v.grid, vs);
    pl::AnytimeResult<pl::KinematicModel> r;
    for (auto _ : st) {
        r = pl::plan_anytime(pl::KinematicModel{}, valid, {v.v.start, v.heading, 0.0}, goal_at(v.v.exit), as);
        benchmark::DoNotOptimize(r.astar_cost);
    }
    report(st, r.best, v.v.start, v.v.exit);
    st.counters["expansions"] = static_cast<double>(r.expansions);
}
BENCHMARK(BM_Valley_KAStar_Anytime)->Arg(4000)->ArgName("astar_budget")->Unit(benchmark::kMillisecond);
void BM_Valley_KAStar_AnytimeTable(benchmark::State& st)
{
    const auto& v = valley(0);
    pl::TerrainValiditySettings vs;
    vs.min_clearance_m = 100.0;
    const pl::TerrainValidity valid(v.v.grid, vs);
    pl::AnytimeResult<pl::KinematicModel> r;
    for (auto _ : st) {
        r = pl::plan_anytime(pl::KinematicModel{}, valid, {v.v.start, v.heading, 0.0}, goal_at(v.v.exit), anytime_table());
        benchmark::DoNotOptimize(r.astar_cost);
    }
    report(st, r.best, v.v.start, v.v.exit);
    st.counters["expansions"] = static_cast<double>(r.expansions);
}
BENCHMARK(BM_Valley_KAStar_AnytimeTable)->Unit(benchmark::kMillisecond);

template <class Planner>
void run_grid(benchmark::State& st, bool climb_limit)
{
    const auto& v = valley(0);
    pl::GridSearchSettings gs;
    gs.min_clearance_m = 100.0;
    // Levels fine enough that a move to an adjacent sample may climb at up to gamma_max.
    gs.altitude_step_m = 0.95 * v.v.grid.geometry().spacing_north_m * std::tan(deg_to_rad(6.0));
    if (climb_limit) gs.max_climb_rad = deg_to_rad(6.0);
    Planner planner(v.v.grid, gs);
    pl::GridPlanResult r;
    for (auto _ : st) {
        r = planner.plan(v.v.start, goal_at(v.v.exit));
        benchmark::DoNotOptimize(r.cost);
    }
    report(st, r, v.v.start, v.v.exit);
}
void BM_Valley_GridAStar(benchmark::State& st) { run_grid<pl::GridAStar>(st, true); }
void BM_Valley_ThetaStar(benchmark::State& st) { run_grid<pl::ThetaStar>(st, true); }

BENCHMARK(BM_Valley_KAStar_Greedy)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Valley_KAStar_AStar)->Arg(13)->Arg(11)->Unit(benchmark::kMillisecond)->Iterations(1)
    ->ArgName("weight_x10");
void BM_Valley_KAStar_AStarTable(benchmark::State& st)
{
    const auto& v = valley(0);
    run_kastar(st, v.v.grid, v.v.start, v.heading, v.v.exit, weighted_table(st.range(0) / 10.0), 400000, shot_every);
}
BENCHMARK(BM_Valley_KAStar_AStarTable)->Arg(15)->Arg(30)->Arg(50)->Unit(benchmark::kMillisecond)->Iterations(1)->ArgName("weight_x10");
BENCHMARK(BM_Valley_GridAStar)->Unit(benchmark::kMillisecond)->Iterations(1);
BENCHMARK(BM_Valley_ThetaStar)->Unit(benchmark::kMillisecond)->Iterations(1);


// --- real tile N45E007: side valleys to the main valley and along it -------------------------

struct TilePair {
    const char* name;
    double lat0, lon0, alt0, lat1, lon1, alt1;
    std::optional<double> ceiling_m;
};
// Our choice of places (floors from the tile): start/goal altitudes 300-900 m above the floor.
const TilePair tile_pairs[] = {
    {"Aosta-PontStMartin_ceil1300", 45.7370, 7.3200, 950, 45.5980, 7.7950, 750, 1300.0},
    {"Cervinia-Chatillon", 45.930, 7.630, 2400, 45.750, 7.617, 900, std::nullopt},
    {"Cogne-Aosta", 45.608, 7.356, 1900, 45.737, 7.320, 950, std::nullopt},
    {"Gressoney-PontStMartin", 45.776, 7.826, 1700, 45.598, 7.795, 750, std::nullopt},
    {"Valpelline-Aosta", 45.826, 7.328, 1300, 45.737, 7.320, 950, std::nullopt},
    {"Arvier-Aosta", 45.700, 7.165, 1100, 45.737, 7.320, 950, std::nullopt},
    {"Aosta-Chatillon", 45.737, 7.320, 950, 45.750, 7.617, 900, std::nullopt},
    // Pairs added with issue 35's default planner and not tuned on (side valleys down to the
    // main valley and one along it; about 400 m above the floor, read from the tile).
    {"Champoluc-Verres", 45.833, 7.727, 2000, 45.667, 7.690, 900, std::nullopt},
    {"Degioz-Villeneuve", 45.592, 7.208, 1950, 45.702, 7.207, 1100, std::nullopt},
    {"Champorcher-Bard", 45.624, 7.622, 1850, 45.609, 7.744, 850, std::nullopt},
    {"Rhemes-Introd", 45.570, 7.119, 2150, 45.690, 7.185, 1250, std::nullopt},
    {"Etroubles-Aosta", 45.820, 7.232, 1700, 45.737, 7.320, 950, std::nullopt},
    {"StVincent-Nus", 45.750, 7.648, 1000, 45.740, 7.465, 950, std::nullopt},
};
constexpr int n_tile_pairs = static_cast<int>(sizeof(tile_pairs) / sizeof(tile_pairs[0]));

/// The tile around all pairs on the conservative 90 m planning grid, or nullptr when absent.
const terrain::PlanningTerrain* tile()
{
    static std::optional<terrain::PlanningTerrain> t;
    static bool tried = false;
    if (!tried) {
        tried = true;
        const auto file = std::filesystem::path(MMS_SHARED_DATA_DIR) / "dem/N45E007_srtm3/N45E007.hgt";
        if (std::filesystem::exists(file)) {
            terrain::TerrainLoadOptions o;
            o.crop_latlon = terrain::LatLonWindow{45.50, 46.0, 7.05, 7.95};
            o.origin = terrain::Geodetic{45.737, 7.320, 0.0};
            o.spacing_m = 90.0;
            t = terrain::load_planning_terrain(file, o);
        }
    }
    return t ? &*t : nullptr;
}

template <class Plan>
void run_tile(benchmark::State& st, Plan&& plan)
{
    const terrain::PlanningTerrain* t = tile();
    if (t == nullptr) {
        st.SkipWithError("skipped: ../shared/data/dem/N45E007_srtm3/N45E007.hgt not present");
        return;
    }
    const TilePair& p = tile_pairs[st.range(0)];
    st.SetLabel(p.name);
    const pl::KinematicModel model;
    pl::TerrainValiditySettings vs;
    vs.min_clearance_m = 100.0;
    vs.ceiling_m = p.ceiling_m;
    const pl::TerrainValidity valid(t->grid, vs);
    const Vec3 a = t->geo->to_local(p.lat0, p.lon0, p.alt0), b = t->geo->to_local(p.lat1, p.lon1, p.alt1);
    const pl::KinematicModel::State s0{a, std::atan2(b.y() - a.y(), b.x() - a.x()), 0.0};
    const pl::GoalRegion goal = goal_at(b);
    pl::PlanResult<pl::KinematicModel> r;
    std::size_t expansions = 0;
    for (auto _ : st) {
        r = plan(model, valid, s0, goal, expansions);
        benchmark::DoNotOptimize(r.cost);
    }
    st.counters["expansions"] = static_cast<double>(expansions);
    st.counters["found"] = r ? 1.0 : 0.0;
    st.counters["length_m"] = r ? r.path.length() : 0.0;
    st.counters["shot_m"] = r.shot_length_m;
    if (r) {
        const auto rep = pl::verify_path(r.path, t->source, model, 100.0, a, goal, p.ceiling_m);
        st.counters["source_clearance_m"] = rep.min_clearance_m;
        st.counters["feasible"] = rep.feasible ? 1.0 : 0.0;
    }
}

void BM_RealTile_KAStar_Greedy(benchmark::State& st)
{
    run_tile(st, [](const auto& m, const auto& v, const auto& s0, const auto& goal, std::size_t& e) {
        pl::SearchSettings ss;
        ss.max_expansions = 400000;
        pl::KinematicAStar p(m, pl::GreedyPaperCost{}, v, ss);
        auto r = p.plan(s0, goal);
        e = r.stats.expansions;
        return r;
    });
}
void BM_RealTile_KAStar_AStar(benchmark::State& st)
{
    run_tile(st, [](const auto& m, const auto& v, const auto& s0, const auto& goal, std::size_t& e) {
        pl::SearchSettings ss;
        ss.max_expansions = 400000;
        pl::KinematicAStar p(m, weighted(1.5), v, ss);
        auto r = p.plan(s0, goal);
        e = r.stats.expansions;
        return r;
    });
}
void BM_RealTile_KAStar_AStarTable(benchmark::State& st)
{
    const double w = static_cast<double>(st.range(1)) / 10.0;
    run_tile(st, [w](const auto& m, const auto& v, const auto& s0, const auto& goal, std::size_t& e) {
        pl::SearchSettings ss;
        ss.max_expansions = 400000;
        ss.shot.every = shot_every;
        pl::KinematicAStar p(m, weighted_table(w), v, ss); // the table is built inside plan()
        auto r = p.plan(s0, goal);
        e = r.stats.expansions;
        return r;
    });
}
void BM_RealTile_KAStar_Anytime(benchmark::State& st)
{
    run_tile(st, [](const auto& m, const auto& v, const auto& s0, const auto& goal, std::size_t& e) {
        pl::AnytimeSettings as;
        as.total_expansions = 4000; // ~50 ms of KA* on this machine
        as.search.max_expansions = 400000;
        auto r = pl::plan_anytime(m, v, s0, goal, as);
        e = r.expansions;
        return std::move(r.best);
    });
}
/// The stages of an anytime run for the label: name, length (km), time (ms), expansions, '*' on
/// the one kept. What each stage buys on each pair is read from here.
std::string describe_stages(const std::vector<pl::AnytimeStage>& stages)
{
    std::string out;
    char buf[96];
    for (const auto& x : stages) {
        std::snprintf(buf, sizeof buf, " | %s %.2fkm %.0fms %zu%s", x.name.c_str(), x.length_m / 1000.0,
                      x.time_s * 1000.0, x.expansions, x.improved ? "*" : "");
        out += buf;
    }
    return out;
}
/// Variant (second argument) 0: the preset; 1: without the plain greedy probe; 2: without the
/// greedy probe with the shot; 3: the two probes only (no A* stage). What each stage buys.
pl::AnytimeSettings anytime_variant(int variant)
{
    pl::AnytimeSettings as = anytime_table();
    if (variant == 1) as.plain_greedy_probe_expansions = 0;
    if (variant == 2) as.greedy_probe_expansions = 0;
    if (variant == 3) as.weights.clear();
    return as;
}
void BM_RealTile_KAStar_AnytimeTable(benchmark::State& st)
{
    std::vector<pl::AnytimeStage> stages;
    const pl::AnytimeSettings as = anytime_variant(static_cast<int>(st.range(1)));
    run_tile(st, [&](const auto& m, const auto& v, const auto& s0, const auto& goal, std::size_t& e) {
        auto r = pl::plan_anytime(m, v, s0, goal, as);
        e = r.expansions;
        stages = r.stages;
        return std::move(r.best);
    });
    if (tile()) st.SetLabel(tile_pairs[st.range(0)].name + describe_stages(stages));
}
/// The mission program's planner before issue 35: greedy first (400k), then A* at weights 3 ..
/// 1 with the terrain table within 60000 expansions.
void BM_RealTile_KAStar_AnytimeGreedyFirst(benchmark::State& st)
{
    std::vector<pl::AnytimeStage> stages;
    run_tile(st, [&](const auto& m, const auto& v, const auto& s0, const auto& goal, std::size_t& e) {
        pl::AnytimeSettings as;
        as.cost.terrain_heuristic = true;
        as.total_expansions = 60000;
        as.search.max_expansions = 400000;
        auto r = pl::plan_anytime(m, v, s0, goal, as);
        e = r.expansions;
        stages = r.stages;
        return std::move(r.best);
    });
    if (tile()) st.SetLabel(tile_pairs[st.range(0)].name + describe_stages(stages));
}
BENCHMARK(BM_RealTile_KAStar_AnytimeGreedyFirst)->DenseRange(0, n_tile_pairs - 1)->Unit(benchmark::kMillisecond)->Iterations(1);
BENCHMARK(BM_RealTile_KAStar_Greedy)->DenseRange(0, n_tile_pairs - 1)->Unit(benchmark::kMillisecond)->Iterations(3);
BENCHMARK(BM_RealTile_KAStar_AStar)->DenseRange(0, n_tile_pairs - 1)->Unit(benchmark::kMillisecond)->Iterations(1);
BENCHMARK(BM_RealTile_KAStar_AStarTable)->ArgsProduct({benchmark::CreateDenseRange(0, n_tile_pairs - 1, 1), {15, 30, 50}})
    ->ArgNames({"", "weight_x10"})->Unit(benchmark::kMillisecond)->Iterations(1);
BENCHMARK(BM_RealTile_KAStar_Anytime)->DenseRange(0, n_tile_pairs - 1)->Unit(benchmark::kMillisecond)->Iterations(3);
BENCHMARK(BM_RealTile_KAStar_AnytimeTable)->ArgsProduct({benchmark::CreateDenseRange(0, n_tile_pairs - 1, 1), {0, 1, 2, 3}})
    ->ArgNames({"", "variant"})->Unit(benchmark::kMillisecond)->Iterations(3);

// --- OMPL side by side (Debian libompl-dev, optional) ------------------------------------------
// The same start, goal region, clearance and climb limit: a Dubins (x, y, yaw) x altitude state
// space (turn radius R), a motion validator that checks the climb angle over the edge's Dubins
// length and the clearance along it (chords of at most 20 m, widened by the chord-to-arc bound
// times the terrain's slope bound, like TerrainValidity), and the same planning grid; then the
// path (interpolated every ~6 m) goes through the same verifier on the SOURCE DEM.
// OMPL 1.5.2's Dubins code asserts on some pairs (a precision check in dubinsLSR, reached by
// distance and interpolation, far pairs and some near ones inside RRTConnect's nearest-neighbour
// queries): MmsDubins overrides distance() and interpolate() with mms's closed-form Dubins path
// (planning/dubins.hpp, tested against known lengths and end poses), so OMPL's Dubins code is
// never called and nothing can assert; edges need no length bound for that (RRTConnect and
// Informed RRT* keep their range, ompl_range_m, as their extension step).
#ifdef MMS_BENCH_HAVE_OMPL
}  // namespace
#include <ompl/base/MotionValidator.h>
#include <ompl/base/ProblemDefinition.h>
#include <ompl/base/SpaceInformation.h>
#include <ompl/base/goals/GoalSampleableRegion.h>
#include <ompl/base/objectives/PathLengthOptimizationObjective.h>
#include <ompl/base/samplers/informed/RejectionInfSampler.h>
#include <ompl/base/spaces/DubinsStateSpace.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/geometric/PathGeometric.h>
#include <ompl/geometric/PathSimplifier.h>
#include <ompl/geometric/planners/informedtrees/BITstar.h>
#include <ompl/geometric/planners/rrt/InformedRRTstar.h>
#include <ompl/geometric/planners/rrt/RRTConnect.h>
#include <ompl/util/Console.h>
#include <ompl/util/RandomNumbers.h>
namespace {
namespace ob = ompl::base;
namespace og = ompl::geometric;

constexpr double ompl_range_m = 1200.0;
constexpr double ompl_chord_m = 20.0;

Vec3 ompl_pos(const ob::State* s)
{
    const auto* c = s->as<ob::CompoundState>();
    const auto* se2 = c->as<ob::SE2StateSpace::StateType>(0);
    return {se2->getX(), se2->getY(), c->as<ob::RealVectorStateSpace::StateType>(1)->values[0]};
}
double ompl_yaw(const ob::State* s)
{
    return s->as<ob::CompoundState>()->as<ob::SE2StateSpace::StateType>(0)->getYaw();
}

/// OMPL's Dubins space with mms's Dubins path for distance and interpolation (x north, y east,
/// yaw = course: the same closed form in either handedness).
class MmsDubins : public ob::DubinsStateSpace {
public:
    explicit MmsDubins(double r) : ob::DubinsStateSpace(r), r_(r) {}
    using ob::DubinsStateSpace::interpolate;
    double distance(const ob::State* a, const ob::State* b) const override { return path(a, b).length(); }
    void interpolate(const ob::State* a, const ob::State* b, double t, ob::State* out) const override
    {
        const pl::DubinsPath p = path(a, b);
        const Vec3 q = p.pose_at(t * p.length());
        auto* so = out->as<StateType>();
        so->setXY(q.x(), q.y());
        so->setYaw(q.z());
    }

private:
    pl::DubinsPath path(const ob::State* a, const ob::State* b) const
    {
        const auto* sa = a->as<StateType>();
        const auto* sb = b->as<StateType>();
        return pl::dubins_shortest(sa->getX(), sa->getY(), sa->getYaw(), sb->getX(), sb->getY(), sb->getYaw(), r_);
    }
    double r_;
};

class ClimbClearanceValidator : public ob::MotionValidator {
public:
    ClimbClearanceValidator(const ob::SpaceInformationPtr& si, const pl::TerrainValidity& v,
                            const pl::KinematicModel& m)
        : ob::MotionValidator(si), v_(v), tan_up_(std::tan(m.max_climb_angle())),
          tan_down_(std::tan(-m.min_climb_angle())), r_(m.settings().turn_radius_m)
    {
    }
    bool checkMotion(const ob::State* a, const ob::State* b) const override
    {
        const auto* space = si_->getStateSpace()->as<ob::CompoundStateSpace>();
        const double lh = space->getSubspace(0)->distance(a->as<ob::CompoundState>()->components[0],
                                                          b->as<ob::CompoundState>()->components[0]);
        const Vec3 pa = ompl_pos(a), pb = ompl_pos(b);
        const double dz = pb.z() - pa.z();
        if (dz > lh * tan_up_ + 1e-9 || -dz > lh * tan_down_ + 1e-9) return false;
        const int n = std::max(1, static_cast<int>(std::ceil(lh / ompl_chord_m)));
        const double chord = lh / n;
        const double need = v_.settings().min_clearance_m +
                            std::sqrt(1.0 + v_.slope_bound() * v_.slope_bound()) * chord * chord / (8.0 * r_);
        ob::State* tmp = si_->allocState();
        Vec3 prev = pa;
        bool ok = true;
        for (int k = 1; k <= n && ok; ++k) {
            si_->getStateSpace()->interpolate(a, b, static_cast<double>(k) / n, tmp);
            const Vec3 p = ompl_pos(tmp);
            ok = v_.point_valid(p) && terrain::min_clearance_along(v_.grid(), prev, p) >= need;
            prev = p;
        }
        si_->freeState(tmp);
        if (ok) ++valid_;
        else ++invalid_;
        return ok;
    }
    bool checkMotion(const ob::State* a, const ob::State* b, std::pair<ob::State*, double>& last) const override
    {
        const bool ok = checkMotion(a, b);
        if (!ok && last.first != nullptr) {
            si_->copyState(last.first, a);
            last.second = 0.0;
        }
        return ok;
    }

private:
    const pl::TerrainValidity& v_;
    double tan_up_, tan_down_, r_;
};

class CylinderGoal : public ob::GoalSampleableRegion {
public:
    CylinderGoal(const ob::SpaceInformationPtr& si, const pl::GoalRegion& g) : ob::GoalSampleableRegion(si), g_(g)
    {
        setThreshold(1e-9);
    }
    double distanceGoal(const ob::State* s) const override
    {
        const Vec3 p = ompl_pos(s);
        return std::max(0.0, g_.horizontal_distance(p) - g_.tolerance_m) +
               std::max(0.0, std::abs(p.z() - g_.position.z()) - g_.altitude_tolerance_m);
    }
    void sampleGoal(ob::State* s) const override
    {
        auto* c = s->as<ob::CompoundState>();
        auto* se2 = c->as<ob::SE2StateSpace::StateType>(0);
        const double r = g_.tolerance_m * std::sqrt(rng_.uniform01()), a = rng_.uniformReal(-pi, pi);
        se2->setXY(g_.position.x() + r * std::cos(a), g_.position.y() + r * std::sin(a));
        se2->setYaw(rng_.uniformReal(-pi, pi));
        c->as<ob::RealVectorStateSpace::StateType>(1)->values[0] =
            g_.position.z() + rng_.uniformReal(-g_.altitude_tolerance_m, g_.altitude_tolerance_m);
    }
    // Finite: BIT*'s setup adds every goal sample the region offers (with 2^30 it never returned
    // from setup); RRTConnect and Informed RRT* draw from these as they grow.
    unsigned int maxSampleCount() const override { return 64; }

private:
    pl::GoalRegion g_;
    mutable ompl::RNG rng_;
};

/// Path length with rejection sampling of the informed set: OMPL 1.5.2's direct informed sampler
/// only knows RealVector, SE2 and SE3 spaces, not Dubins x altitude (it throws in BIT* and
/// Informed RRT*).
class LengthObjective : public ob::PathLengthOptimizationObjective {
public:
    using ob::PathLengthOptimizationObjective::PathLengthOptimizationObjective;
    ob::InformedSamplerPtr allocInformedStateSampler(const ob::ProblemDefinitionPtr& pd, unsigned int max_calls) const override
    {
        return std::make_shared<ob::RejectionInfSampler>(pd, max_calls);
    }
};

/// The path as a mms::planning::Path: time = 3-D chord length / V, course = yaw, gamma per chord.
pl::Path ompl_to_path(og::PathGeometric path, double speed)
{
    path.interpolate(static_cast<unsigned>(std::max(2.0, std::ceil(path.length() / 6.0))));
    std::vector<pl::Waypoint> w(path.getStateCount());
    double t = 0.0;
    for (std::size_t i = 0; i < w.size(); ++i) {
        const Vec3 p = ompl_pos(path.getState(i));
        if (i > 0) t += (p - w[i - 1].position).norm() / speed;
        w[i].t_s = t;
        w[i].position = p;
        w[i].chi = ompl_yaw(path.getState(i));
        w[i].speed = speed;
    }
    for (std::size_t i = 0; i < w.size(); ++i) {
        const Vec3 d = i + 1 < w.size() ? Vec3(w[i + 1].position - w[i].position) : Vec3(w[i].position - w[i - 1].position);
        w[i].gamma = std::atan2(d.z(), std::hypot(d.x(), d.y()));
    }
    // Drop repeated samples (zero-length pieces) so time strictly increases.
    std::vector<pl::Waypoint> u;
    for (const auto& x : w)
        if (u.empty() || x.t_s > u.back().t_s + 1e-9) u.push_back(x);
    return pl::Path(u, u);
}

/// What one OMPL run plans over: the grid it searches, the source surface its path is verified
/// on, start, goal and ceiling (scenario as run_tile's pairs, or -1 for the embedded valley).
struct OmplScenario {
    const terrain::ElevationGrid* grid = nullptr;
    const terrain::SourceSurface* source = nullptr;
    Vec3 a, b;
    std::optional<double> ceiling;
    std::string name;
};
/// nullopt: the real tile is not present.
std::optional<OmplScenario> ompl_scenario(int scenario)
{
    if (scenario < 0) {
        const auto& v = valley(0);
        static const terrain::SourceSurface valley_source(v.v.grid);
        return OmplScenario{&v.v.grid, &valley_source, v.v.start, v.v.exit, std::nullopt, "valley"};
    }
    const terrain::PlanningTerrain* t = tile();
    if (t == nullptr) return std::nullopt;
    const TilePair& p = tile_pairs[scenario];
    return OmplScenario{&t->grid, &t->source, t->geo->to_local(p.lat0, p.lon0, p.alt0),
                        t->geo->to_local(p.lat1, p.lon1, p.alt1), p.ceiling_m, p.name};
}

/// The state space (Dubins curves in the plane at the model's turn radius x altitude between
/// the clearance floor and the ceiling) with mms's validity: `valid` must outlive it.
ob::SpaceInformationPtr ompl_space(const terrain::ElevationGrid& grid, const pl::TerrainValidity& valid,
                                   double min_clearance_m, const pl::KinematicModel& model)
{
    auto dubins = std::make_shared<MmsDubins>(model.settings().turn_radius_m);
    ob::RealVectorBounds xy(2);
    xy.setLow(0, grid.north_min());
    xy.setHigh(0, grid.north_max());
    xy.setLow(1, grid.east_min());
    xy.setHigh(1, grid.east_max());
    dubins->setBounds(xy);
    auto alt = std::make_shared<ob::RealVectorStateSpace>(1);
    alt->setBounds(grid.min_elevation() + min_clearance_m, valid.ceiling());
    auto space = std::make_shared<ob::CompoundStateSpace>();
    space->addSubspace(dubins, 1.0);
    space->addSubspace(alt, 1.0);
    space->lock();
    auto si = std::make_shared<ob::SpaceInformation>(space);
    si->setStateValidityChecker([&valid](const ob::State* s) { return valid.point_valid(ompl_pos(s)); });
    si->setMotionValidator(std::make_shared<ClimbClearanceValidator>(si, valid, model));
    si->setup();
    return si;
}

/// Start at `a` heading straight for `b`, the goal cylinder at `b`, shortest path wanted.
ob::ProblemDefinitionPtr ompl_problem(const ob::SpaceInformationPtr& si, const Vec3& a, const pl::GoalRegion& goal)
{
    auto pdef = std::make_shared<ob::ProblemDefinition>(si);
    ob::ScopedState<> s0(si->getStateSpace());
    auto* c = s0->as<ob::CompoundState>();
    const Vec3& b = goal.position;
    c->as<ob::SE2StateSpace::StateType>(0)->setXY(a.x(), a.y());
    c->as<ob::SE2StateSpace::StateType>(0)->setYaw(std::atan2(b.y() - a.y(), b.x() - a.x()));
    c->as<ob::RealVectorStateSpace::StateType>(1)->values[0] = a.z();
    pdef->addStartState(s0);
    pdef->setGoal(std::make_shared<CylinderGoal>(si, goal));
    pdef->setOptimizationObjective(std::make_shared<LengthObjective>(si));
    return pdef;
}

const char* const ompl_kinds[] = {"RRTConnect+simplify", "BIT*", "InformedRRT*"};
ob::PlannerPtr ompl_planner(int kind, const ob::SpaceInformationPtr& si)
{
    if (kind == 0) {
        auto p = std::make_shared<og::RRTConnect>(si);
        p->setRange(ompl_range_m);
        return p;
    }
    if (kind == 1) {
        auto p = std::make_shared<og::BITstar>(si);
        // 1.5.2 dereferences a pruned vertex in publishSolution on Aosta-Chatillon with pruning
        // on (segfault in bestPathFromGoalToStart): pruning off.
        p->setPruning(false);
        return p;
    }
    auto p = std::make_shared<og::InformedRRTstar>(si);
    p->setRange(ompl_range_m);
    return p;
}

/// One OMPL run: planner kind 0 RRTConnect+simplify, 1 BIT*, 2 Informed RRT*, on
/// ompl_scenario(scenario), for `seconds`; the path found is verified on the source surface.
void BM_OMPL(benchmark::State& st)
{
    const int kind = static_cast<int>(st.range(0));
    const double budget_s = static_cast<double>(st.range(2));
    const std::optional<OmplScenario> sc = ompl_scenario(static_cast<int>(st.range(1)));
    if (!sc) {
        st.SkipWithError("skipped: ../shared/data/dem/N45E007_srtm3/N45E007.hgt not present");
        return;
    }
    st.SetLabel(std::string(ompl_kinds[kind]) + " " + sc->name);
    ompl::msg::setLogLevel(ompl::msg::LOG_NONE);
    ompl::RNG::setSeed(42);
    const pl::KinematicModel model;
    pl::TerrainValiditySettings vs;
    vs.min_clearance_m = 100.0;
    vs.ceiling_m = sc->ceiling;
    const pl::TerrainValidity valid(*sc->grid, vs);
    const ob::SpaceInformationPtr si = ompl_space(*sc->grid, valid, vs.min_clearance_m, model);
    const pl::GoalRegion goal = goal_at(sc->b);
    double first_s = -1.0, length = 0.0, clearance = 0.0, feasible = 0.0, solve_s = 0.0;
    for (auto _ : st) {
        const ob::ProblemDefinitionPtr pdef = ompl_problem(si, sc->a, goal);
        const auto t0 = std::chrono::steady_clock::now();
        auto since = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(); };
        pdef->setIntermediateSolutionCallback([&](const ob::Planner*, const std::vector<const ob::State*>&, const ob::Cost&) {
            if (first_s < 0.0) first_s = since();
        });
        const ob::PlannerPtr planner = ompl_planner(kind, si);
        planner->setProblemDefinition(pdef);
        planner->setup();
        const ob::PlannerStatus status = planner->solve(budget_s);
        solve_s = since(); // against budget_s: how far a planner overruns its limit
        if (status != ob::PlannerStatus::EXACT_SOLUTION) continue;
        if (first_s < 0.0) first_s = since();
        og::PathGeometric path = *pdef->getSolutionPath()->as<og::PathGeometric>();
        if (kind == 0) og::PathSimplifier(si).simplify(path, std::max(0.1, budget_s - since()));
        const pl::Path mp = ompl_to_path(path, model.settings().speed_mps);
        const auto rep = pl::verify_path(mp, *sc->source, model, vs.min_clearance_m, sc->a, goal, sc->ceiling);
        length = mp.length();
        clearance = rep.min_clearance_m;
        feasible = rep.feasible ? 1.0 : 0.0;
    }
    st.counters["found"] = length > 0.0 ? 1.0 : 0.0;
    st.counters["first_solution_s"] = first_s;
    st.counters["length_m"] = length;
    st.counters["source_clearance_m"] = clearance;
    st.counters["feasible"] = feasible;
    st.counters["solve_wall_s"] = solve_s;
}
void ompl_args(benchmark::internal::Benchmark* b)
{
    for (int scenario = -1; scenario < n_tile_pairs; ++scenario)
        for (int kind = 0; kind < 3; ++kind)
            for (int t : {1, 5, 20}) b->Args({kind, scenario, t});
}
BENCHMARK(BM_OMPL)->Apply(ompl_args)->ArgNames({"planner", "scenario", "seconds"})->Iterations(1)->Unit(benchmark::kSecond);
#else
void BM_OMPL(benchmark::State& st)
{
    st.SkipWithError("skipped: OMPL not found at configure time (Debian libompl-dev); no OMPL comparison");
}
BENCHMARK(BM_OMPL);
#endif

// --- re-planning: one new obstacle on the path of the embedded valley ------------------------
// The first plan; a 300 m no-fly sphere at 40% of its states, the aircraft at 20%, with the
// terrain_anytime_settings preset. Replan reuses the goal's terrain table (Replanner::replan);
// Fresh builds everything anew with the sphere known.

struct ReplanCase {
    pl::AnytimeSettings as;
    pl::KinematicModel::State now;
    pl::NoFlySphere obstacle;
    pl::GoalRegion goal;
};
const ReplanCase& replan_case()
{
    static std::optional<ReplanCase> c;
    if (!c) {
        const auto& v = valley(0);
        ReplanCase rc;
        rc.as = pl::terrain_anytime_settings(); // the table + shot preset (the real-tile table's)
        rc.goal = goal_at(v.v.exit);
        pl::TerrainValiditySettings vs;
        vs.min_clearance_m = 100.0;
        pl::Replanner planner(pl::KinematicModel{}, pl::TerrainValidity(v.v.grid, vs), rc.as);
        const auto first = planner.plan({v.v.start, v.heading, 0.0}, rc.goal);
        const auto& st = first.best.states;
        rc.obstacle = {st[st.size() * 2 / 5].position, 300.0};
        rc.now = st[st.size() / 5];
        c = rc;
    }
    return *c;
}
void BM_Replan_OneObstacle(benchmark::State& st)
{
    const auto& v = valley(0);
    const ReplanCase& rc = replan_case();
    pl::TerrainValiditySettings vs;
    vs.min_clearance_m = 100.0;
    pl::Replanner planner(pl::KinematicModel{}, pl::TerrainValidity(v.v.grid, vs), rc.as);
    (void)planner.plan({v.v.start, v.heading, 0.0}, rc.goal); // builds the goal's table
    const pl::NoFlySphere added[] = {rc.obstacle};
    pl::AnytimeResult<pl::KinematicModel> r;
    for (auto _ : st) {
        r = planner.replan(rc.now, added);
        benchmark::DoNotOptimize(r.astar_cost);
    }
    st.counters["found"] = r ? 1.0 : 0.0;
    st.counters["length_m"] = r ? r.best.path.length() : 0.0;
    st.counters["expansions"] = static_cast<double>(r.expansions);
}
void BM_Replan_FreshPlan(benchmark::State& st)
{
    const auto& v = valley(0);
    const ReplanCase& rc = replan_case();
    pl::TerrainValiditySettings vs;
    vs.min_clearance_m = 100.0;
    pl::AnytimeResult<pl::KinematicModel> r;
    const pl::KinematicModel model;
    const pl::TerrainValidity ground(v.v.grid, vs);
    for (auto _ : st) {
        pl::AStarCost cost(rc.as.cost); // a fresh table, built for the goal in this iteration
        cost.prepare(model, ground, rc.goal, rc.now.position);
        r = pl::plan_anytime_with(model, pl::NoFlyValidity<pl::TerrainValidity>(ground, {rc.obstacle}),
                                  rc.now, rc.goal, rc.as, cost);
        benchmark::DoNotOptimize(r.astar_cost);
    }
    st.counters["found"] = r ? 1.0 : 0.0;
    st.counters["length_m"] = r ? r.best.path.length() : 0.0;
    st.counters["expansions"] = static_cast<double>(r.expansions);
}
BENCHMARK(BM_Replan_OneObstacle)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Replan_FreshPlan)->Unit(benchmark::kMillisecond);

// --- scaling with map size: the synthetic valley at 256^2, 512^2, 1201^2 samples (90 m) ------

void BM_MapSize_KAStar_Greedy(benchmark::State& st)
{
    const auto& v = valley(static_cast<int>(st.range(0)));
    run_kastar(st, v.v.grid, v.v.start, v.heading, v.v.exit, pl::GreedyPaperCost{});
}
void BM_MapSize_KAStar_AStar(benchmark::State& st)
{
    const auto& v = valley(static_cast<int>(st.range(0)));
    run_kastar(st, v.v.grid, v.v.start, v.heading, v.v.exit, weighted(1.3), 300000);
}
BENCHMARK(BM_MapSize_KAStar_Greedy)->Arg(256)->Arg(512)->Arg(1201)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_MapSize_KAStar_AStar)->Arg(256)->Arg(512)->Arg(1201)->Unit(benchmark::kMillisecond)->Iterations(1);

// --- scaling with obstacle density: flat 256^2 map at 90 m, random 3000 m towers -------------

const terrain::ElevationGrid& towers(int percent)
{
    static std::map<int, std::unique_ptr<terrain::ElevationGrid>> cache;
    auto& slot = cache[percent];
    if (!slot) {
        const int n = 256;
        std::vector<float> h(static_cast<std::size_t>(n) * n, 0.0f);
        Rng rng(Rng::stream(42, static_cast<std::uint64_t>(percent)));
        // 5x5-sample square towers, placed until `percent` of the map is covered; the corners
        // with the start and the goal stay free.
        const std::size_t target = static_cast<std::size_t>(n) * n * percent / 100;
        std::size_t covered = 0;
        while (covered < target) {
            const int r0 = static_cast<int>(rng.below(n - 5)), c0 = static_cast<int>(rng.below(n - 5));
            if ((r0 < 20 && c0 < 20) || (r0 > n - 26 && c0 > n - 26)) continue;
            for (int r = r0; r < r0 + 5; ++r)
                for (int c = c0; c < c0 + 5; ++c) {
                    float& x = h[static_cast<std::size_t>(r) * n + c];
                    if (x == 0.0f) ++covered;
                    x = 3000.0f;
                }
        }
        terrain::GridGeometry g;
        g.rows = g.cols = n;
        g.spacing_north_m = g.spacing_east_m = 90.0;
        slot = std::make_unique<terrain::ElevationGrid>(g, std::move(h));
    }
    return *slot;
}

void BM_Density_KAStar_Greedy(benchmark::State& st)
{
    const auto& g = towers(static_cast<int>(st.range(0)));
    run_kastar(st, g, Vec3(900, 900, 500), pi / 4, Vec3(22000, 22000, 500), pl::GreedyPaperCost{});
}
void BM_Density_KAStar_AStar(benchmark::State& st)
{
    const auto& g = towers(static_cast<int>(st.range(0)));
    run_kastar(st, g, Vec3(900, 900, 500), pi / 4, Vec3(22000, 22000, 500), weighted(1.3));
}
BENCHMARK(BM_Density_KAStar_Greedy)->Arg(0)->Arg(5)->Arg(10)->Arg(20)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Density_KAStar_AStar)->Arg(0)->Arg(5)->Arg(10)->Arg(20)->Unit(benchmark::kMillisecond)->Iterations(1);

} // namespace
