// mms/io.hpp — the optional I/O unit (target mms::io, links nlohmann-json): CSV and JSON writers
// for the examples' outputs (path.csv, terrain.csv, summary.json).
#pragma once

#include "mms/io/csv.hpp"
#include "mms/io/json.hpp"
#include "mms/io/path_csv.hpp"
