// mms/core.hpp — the core unit: error type, angles, frames and seeded random streams.
#pragma once

#include "mms/core/angles.hpp"
#include "mms/core/error.hpp"
#include "mms/core/frames.hpp"
#include "mms/core/random.hpp"
