# scripts/deps.sh — sourced by demo.sh and test.sh: installs the Debian packages mms needs.
# `mms_need_packages PKG...` installs whichever are missing (apt-get as root, or sudo -n), and is
# silent when all are present. Without root or sudo it prints the one apt line to run and stops.

mms_missing_packages() {
  local p missing=()
  for p in "$@"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q 'install ok installed' || missing+=("$p")
  done
  echo "${missing[@]}"
}

mms_need_packages() {
  local missing
  missing=$(mms_missing_packages "$@")
  [ -z "$missing" ] && return 0
  local sudo=""
  if [ "$(id -u)" -ne 0 ]; then
    if command -v sudo >/dev/null 2>&1 && sudo -n true 2>/dev/null; then
      sudo="sudo -n"
    else
      echo "mms: missing Debian packages. Run this once, then again:" >&2
      echo "  sudo apt-get update && sudo apt-get install -y --no-install-recommends $missing" >&2
      exit 1
    fi
  fi
  echo "mms: installing $missing"
  local log
  log=$(mktemp)
  export DEBIAN_FRONTEND=noninteractive
  # shellcheck disable=SC2086
  if ! { $sudo apt-get update -q && $sudo apt-get install -y -q --no-install-recommends $missing; } >"$log" 2>&1; then
    tail -n 30 "$log" >&2
    echo "mms: apt-get failed (full log: $log)" >&2
    exit 1
  fi
  rm -f "$log"
}

# What each job needs. Core: a C++20 compiler, CMake + Ninja, Eigen. Examples: CLI11 and
# nlohmann-json. Plots: matplotlib (Debian's python3), three.js for the 3-D replay page
# (scripts/replay.py inlines it). Tests: Catch2 v2, Google Benchmark, clang (second compiler +
# libFuzzer runtime), the optional optimizer peers pagmo2 and NLopt so CI builds their adapters
# too, chromium + libjs-three (the replay page's headless-browser test), GNU parallel (the
# campaign's shards), Slurm and munge (the campaign's Slurm recipe on a one-node cluster,
# scripts/slurm_local.sh: the slurm stage), python3 with matplotlib: the script tests run
# /usr/bin/python3, and tests/io draws with scripts/plot.py; GDAL (libgdal-dev: the GeoTIFF
# reader mms::gdal; gdal-bin: tests/gdal makes its GeoTIFFs from the shared .hgt with
# gdal_translate / gdalwarp), clang-format-19 (scripts/format_check.sh against .clang-format; 14
# and 16 break requires-expressions apart), git (scripts/test_cache.py lists the checkout's files
# for the key of scripts/test.sh's reuse of passing tests).
MMS_PKGS_BUILD="g++ cmake ninja-build libeigen3-dev"
MMS_PKGS_EXAMPLES="libcli11-dev nlohmann-json3-dev"
MMS_PKGS_PLOTS="python3 python3-matplotlib libjs-three"
MMS_PKGS_TESTS="ccache parallel slurm-wlm munge catch2 libbenchmark-dev clang libclang-rt-14-dev libpagmo-dev libnlopt-cxx-dev chromium libjs-three libompl-dev python3 python3-matplotlib libgdal-dev gdal-bin clang-format-19 git"
# The test job (scripts/test.sh) installs exactly these; tests/robustness/test_job_tools.sh
# checks that every program the tests call comes from one of them (or what they depend on).
MMS_PKGS_TEST_JOB="$MMS_PKGS_BUILD $MMS_PKGS_EXAMPLES $MMS_PKGS_TESTS"

# Debian's python3 (has matplotlib); a python3 earlier on PATH (pyenv, venv) may not.
MMS_PYTHON=${MMS_PYTHON:-/usr/bin/python3}
