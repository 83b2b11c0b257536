// mms/optim.hpp — the optimizer unit: the Optimizer plug-in point (paper section 5's horizon
// search), the paper's GA (SBX/PM and PCX-G3 schemes), random shooting, CEM/MPPI, the thread
// pool helper. The pagmo2 / NLopt adapters (mms/optim/adapters/) need those libraries and are
// included on their own.
#pragma once

#include "mms/core/thread_pool.hpp"
#include "mms/optim/any_optimizer.hpp"
#include "mms/optim/batch_objective.hpp"
#include "mms/optim/concepts.hpp"
#include "mms/optim/cross_entropy.hpp"
#include "mms/optim/evaluator.hpp"
#include "mms/optim/genetic_algorithm.hpp"
#include "mms/optim/operators.hpp"
#include "mms/optim/problem.hpp"
#include "mms/optim/random_shooting.hpp"
