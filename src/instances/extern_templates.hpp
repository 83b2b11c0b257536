// src/instances/extern_templates.hpp — the heavy template specializations mms's own programs
// (tests, examples, benchmarks) share, declared `extern template` so that each translation unit
// calls the one copy compiled in the internal library mms_instances (src/instances/*.cpp) instead
// of instantiating and optimising it again. Internal: never installed, never seen by a user's
// build (cmake/mms_helpers.cmake force-includes it into mms_add_program targets only).
//
// One list, two uses: every entry is `MMS_INSTANCE_<unit> <declaration>;`. Included plainly, the
// macro is `extern template` (a declaration: use the library's copy); src/instances/<unit>.cpp
// defines MMS_INSTANCE_<unit> as `template` first, which makes the same lines the explicit
// instantiation definitions. The same code compiled once per configuration with the same flags:
// results are bit-identical. Inline member functions stay available for inlining (the standard
// leaves them out of extern template); what is saved is every out-of-line copy (the lane kernels,
// the NMPC's rollout blocks, the GA's generations, trim, the KA* search) and its optimisation.
//
// Only the combinations mms's own programs use several times are listed (measured: the weak
// symbols of the release objects, docs/testing.md). A target compiled with other flags that
// change the code (MMS_NATIVE_ARCH's -march=native: other lane widths; pagmo's
// EIGEN_MALLOC_ALREADY_ALIGNED) defines MMS_NO_EXTERN_TEMPLATES and instantiates its own.
#pragma once

#ifndef MMS_NO_EXTERN_TEMPLATES

#include "mms/control/cost_terms.hpp"
#include "mms/control/nmpc.hpp"
#include "mms/control/solve_situation.hpp"
#include "mms/dynamics/fixed_wing.hpp"
#include "mms/dynamics/quaternion_fixed_wing.hpp"
#include "mms/dynamics/trim.hpp"
#include "mms/optim/any_optimizer.hpp"
#include "mms/optim/cross_entropy.hpp"
#include "mms/optim/genetic_algorithm.hpp"
#include "mms/optim/random_shooting.hpp"
#include "mms/planning/kinematic_astar.hpp"
#include "mms/planning/search_costs.hpp"
#include "mms/planning/terrain_validity.hpp"

#ifndef MMS_INSTANCE_dynamics
#define MMS_INSTANCE_dynamics extern template
#endif
#ifndef MMS_INSTANCE_optim
#define MMS_INSTANCE_optim extern template
#endif
#ifndef MMS_INSTANCE_control
#define MMS_INSTANCE_control extern template
#endif
#ifndef MMS_INSTANCE_planning
#define MMS_INSTANCE_planning extern template
#endif

// --- dynamics: the Aerosonde (AeroSim, piston engine), its lane kernels, its quaternion plant, trim
MMS_INSTANCE_dynamics class mms::dynamics::FixedWing<mms::dynamics::PistonPropeller>;
// The lane kernels of every ISA pass (dynamics/detail/lanes_foreach_isa.hpp): the flattened
// per-airframe-variant kernels are the heaviest code the programs share.
#define MMS_FIXED_WING_LANES(ISA, W, A)                                                                                \
    MMS_INSTANCE_dynamics void mms::dynamics::lanes::ISA::Kernels<mms::dynamics::Aerosonde>::eval_lanes<W, A>(         \
        const mms::dynamics::Aerosonde&, const mms::dynamics::Aerosonde::StateBatch&,                                  \
        const mms::dynamics::Aerosonde::ControlBatch&, Eigen::Index, Eigen::Index,                                     \
        mms::dynamics::Aerosonde::StateBatch&);                                                                        \
    MMS_INSTANCE_dynamics void mms::dynamics::lanes::ISA::Kernels<mms::dynamics::Aerosonde>::derive_lanes<W, A>(       \
        const mms::dynamics::Aerosonde&, mms::dynamics::lanes::ISA::Kernels<mms::dynamics::Aerosonde>::LaneBlock&,     \
        Eigen::Index, const char*, mms::dynamics::lanes::ISA::V(&)[13],                                                \
        mms::dynamics::lanes::ISA::V(*)[mms::dynamics::Aerosonde::air_row::count]);                                    \
    MMS_INSTANCE_dynamics void mms::dynamics::lanes::ISA::Kernels<mms::dynamics::Aerosonde>::rk4_lanes<W, A>(          \
        const mms::dynamics::Aerosonde&, const mms::dynamics::Aerosonde::StateBatch&,                                  \
        const mms::dynamics::Aerosonde::ControlBatch&, Eigen::Index, Eigen::Index, double, bool,                       \
        mms::dynamics::Aerosonde::AirDataBatch*, mms::dynamics::Aerosonde::StateBatch&)
#define MMS_FIXED_WING_LANES_ISA(ISA)                                                                                  \
    MMS_FIXED_WING_LANES(ISA, false, false);                                                                           \
    MMS_FIXED_WING_LANES(ISA, false, true);                                                                            \
    MMS_FIXED_WING_LANES(ISA, true, false);                                                                            \
    MMS_FIXED_WING_LANES(ISA, true, true)
MMS_FIXED_WING_LANES_ISA(sse2);
#if MMS_LANES_DISPATCH
MMS_FIXED_WING_LANES_ISA(avx2);
MMS_FIXED_WING_LANES_ISA(avx512);
#endif
#undef MMS_FIXED_WING_LANES_ISA
#undef MMS_FIXED_WING_LANES
MMS_INSTANCE_dynamics void mms::dynamics::Aerosonde::body_rates<14>(const Eigen::Matrix<double, 14, 1>&,
                                                                    const Eigen::Matrix3d&,
                                                                    const mms::dynamics::Aerosonde::Control&,
                                                                    Eigen::Matrix<double, 14, 1>&,
                                                                    mms::dynamics::FlightOutputs*) const noexcept;
MMS_INSTANCE_dynamics class mms::dynamics::QuaternionFixedWing<mms::dynamics::PistonPropeller>;
MMS_INSTANCE_dynamics mms::dynamics::TrimResult<mms::dynamics::Aerosonde>
mms::dynamics::trim<mms::dynamics::PistonPropeller>(const mms::dynamics::Aerosonde&, const mms::dynamics::TrimTarget&,
                                                    const mms::dynamics::TrimSettings&);
MMS_INSTANCE_dynamics mms::control::FlightSample
mms::control::flight_sample<mms::dynamics::PistonPropeller>(const mms::dynamics::Aerosonde&,
                                                            const mms::dynamics::Aerosonde::State&);

// --- optim: the GA (SBX + polynomial mutation, PCX-G3), random shooting and CEM behind AnyOptimizer
MMS_INSTANCE_optim class mms::optim::GeneticAlgorithm<mms::optim::SbxPolynomial>;
MMS_INSTANCE_optim class mms::optim::GeneticAlgorithm<mms::optim::PcxG3>;
#define MMS_OPTIMIZER_MINIMIZE(Opt, Objective)                                                                         \
    MMS_INSTANCE_optim mms::optim::OptimResult Opt::minimize<Objective&>(                                              \
        Objective&, const mms::optim::Bounds&, const Eigen::VectorXd&, const mms::optim::Budget&) const
MMS_OPTIMIZER_MINIMIZE(mms::optim::GeneticAlgorithm<mms::optim::SbxPolynomial>, mms::optim::BatchObjectiveRef);
MMS_OPTIMIZER_MINIMIZE(mms::optim::GeneticAlgorithm<mms::optim::PcxG3>, mms::optim::BatchObjectiveRef);
MMS_OPTIMIZER_MINIMIZE(mms::optim::RandomShooting, mms::optim::BatchObjectiveRef);
MMS_OPTIMIZER_MINIMIZE(mms::optim::CrossEntropy, mms::optim::BatchObjectiveRef);

// --- control: the Aerosonde's NMPC with the GA (tracking cost, + sense & avoid's feature term) and
// with AnyOptimizer (the flight kit's optimizer by name), their rollout blocks and the GA's search
#define MMS_AEROSONDE_NMPC(Opt, Cost)                                                                                  \
    MMS_INSTANCE_control class mms::control::Nmpc<mms::dynamics::Aerosonde, Opt, Cost>;                                \
    MMS_INSTANCE_control void mms::control::Nmpc<mms::dynamics::Aerosonde, Opt, Cost>::score_as<false>(                \
        Eigen::Ref<const Eigen::MatrixXd>, Eigen::Ref<Eigen::VectorXd>);                                               \
    MMS_INSTANCE_control void mms::control::Nmpc<mms::dynamics::Aerosonde, Opt, Cost>::score_as<true>(                 \
        Eigen::Ref<const Eigen::MatrixXd>, Eigen::Ref<Eigen::VectorXd>)
MMS_AEROSONDE_NMPC(mms::optim::GeneticAlgorithm<mms::optim::SbxPolynomial>, mms::control::TrackingCost);
MMS_AEROSONDE_NMPC(mms::optim::GeneticAlgorithm<mms::optim::SbxPolynomial>, mms::control::SituationCost);
MMS_AEROSONDE_NMPC(mms::optim::AnyOptimizer, mms::control::SituationCost);
#undef MMS_AEROSONDE_NMPC
#define MMS_NMPC_OBJECTIVE(Opt, Cost) mms::control::Nmpc<mms::dynamics::Aerosonde, Opt, Cost>::Objective
MMS_OPTIMIZER_MINIMIZE(mms::optim::GeneticAlgorithm<mms::optim::SbxPolynomial>,
                       MMS_NMPC_OBJECTIVE(mms::optim::GeneticAlgorithm<mms::optim::SbxPolynomial>,
                                          mms::control::TrackingCost));
MMS_OPTIMIZER_MINIMIZE(mms::optim::GeneticAlgorithm<mms::optim::SbxPolynomial>,
                       MMS_NMPC_OBJECTIVE(mms::optim::GeneticAlgorithm<mms::optim::SbxPolynomial>,
                                          mms::control::SituationCost));
#undef MMS_NMPC_OBJECTIVE
#undef MMS_OPTIMIZER_MINIMIZE

// --- planning: Kinematic A* over the paper's kinematic model and the terrain, A* and greedy costs
MMS_INSTANCE_planning class mms::planning::KinematicAStar<mms::planning::KinematicModel, mms::planning::AStarCost,
                                                          mms::planning::TerrainValidity>;
MMS_INSTANCE_planning class mms::planning::KinematicAStar<mms::planning::KinematicModel, mms::planning::GreedyPaperCost,
                                                          mms::planning::TerrainValidity>;

#endif // MMS_NO_EXTERN_TEMPLATES
