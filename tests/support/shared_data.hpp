// tests/support/shared_data.hpp — locating the real data in ../shared/data for tests.
//
// A user's clone has no ../shared: such tests print why and skip. Under CI=true the data must be
// there (CI always has it), so a missing folder fails instead of passing silently.
#pragma once

#include <catch2/catch.hpp>

#include <cstdlib>
#include <filesystem>
#include <optional>
#include <string>

#include "mms_build_paths.hpp"

namespace mms::test {

/// The shared data file `relative` (e.g. "dem/N45E007_srtm3/N45E007.hgt"), or nullopt (with a
/// WARN saying so) when it is absent outside CI. Under CI a missing file fails the test.
inline std::optional<std::filesystem::path> shared_data(const std::string& relative)
{
    namespace fs = std::filesystem;
    const char* env = std::getenv("MMS_SHARED_DATA_DIR");
    const fs::path root = env && *env ? fs::path(env) : fs::path(MMS_SHARED_DATA_DIR);
    const fs::path file = root / relative;
    if (fs::exists(file)) return file;
    const char* ci = std::getenv("CI");
    if (ci && std::string(ci) == "true") {
        FAIL("shared data " << file << " is missing, and CI must have it");
    }
    WARN("skipped: shared data " << file << " not present (a clone without ../shared)");
    return std::nullopt;
}

} // namespace mms::test
