// A user's own test of their plug-ins, written against the installed package: the contract kits
// of <mms/testing.hpp> run on a user's dynamics model, vehicle model and optimizer choice, and the
// program fails (exit 1) with every broken rule printed. Registered with ctest (add_test).
#include <mms/dynamics.hpp>
#include <mms/optim.hpp>
#include <mms/planning.hpp>
#include <mms/testing.hpp>
#include <mms/testing/count_allocations.hpp> // once per test program: counts malloc for real

#include <cmath>
#include <cstdio>
#include <vector>

namespace {

/// The user's model: a unicycle at constant speed with a turn-rate command, x = (north, east, psi).
struct Unicycle {
    using State = Eigen::Vector3d;
    using Control = Eigen::Matrix<double, 1, 1>;
    double speed_mps = 20.0;
    State derivative(const State& x, const Control& u) const
    {
        return {speed_mps * std::cos(x[2]), speed_mps * std::sin(x[2]), u[0]};
    }
    Control control_lower() const { return Control(-0.5); }
    Control control_upper() const { return Control(0.5); }
};

int print(const mms::testing::ContractReport& r)
{
    std::printf("%s\n", r.to_string().c_str());
    return r.ok() ? 0 : 1;
}

} // namespace

int main()
{
    int broken = 0;
    broken += print(mms::testing::check_dynamics(Unicycle{}, Unicycle::State(0, 0, 0.3), Unicycle::Control(0.1),
                                                 "user's Unicycle"));
    const mms::planning::KinematicModel model;
    const std::vector<mms::planning::KinematicModel::State> samples{{mms::Vec3(0, 0, 500), 0.0, 0.0},
                                                                    {mms::Vec3(500, 200, 800), 1.0, 0.0}};
    broken += print(mms::testing::check_vehicle_model(model, samples, "KinematicModel"));
    broken += print(mms::testing::check_optimizer(
        [](std::uint64_t seed) {
            mms::optim::GeneticAlgorithmSettings s;
            s.seed = seed;
            return mms::optim::GeneticAlgorithm<mms::optim::PcxG3>(s);
        },
        "G3-PCX with default settings"));
    std::printf("kit_test: %s\n", broken == 0 ? "all contracts held" : "CONTRACT BROKEN");
    return broken == 0 ? 0 : 1;
}
