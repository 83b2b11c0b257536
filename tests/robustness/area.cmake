# test_robustness: the bad-input matrix needs mms::io (the config reader).
if(MMS_HAVE_IO)
  target_link_libraries(${MMS_TEST_TARGET} PRIVATE mms::io)
  # the mission program's config reader (examples/common/mission_config.hpp)
  target_include_directories(${MMS_TEST_TARGET} PRIVATE ${PROJECT_SOURCE_DIR}/examples)
else()
  set_target_properties(${MMS_TEST_TARGET} PROPERTIES EXCLUDE_FROM_ALL ON)
endif()

# Determinism: the mission program replayed with the same seed on 1 and 2 threads writes the same
# trajectory (a 4 s flight on the embedded valley; solve_ms, a wall-clock timing, excluded).
if(mission IN_LIST MMS_BUILT_EXAMPLES)
  add_test(NAME "robustness: mission same seed on 1 and 2 threads gives a byte-identical trajectory"
    COMMAND bash ${CMAKE_CURRENT_LIST_DIR}/same_seed_replay.sh $<TARGET_FILE:mission>
      ${CMAKE_CURRENT_BINARY_DIR}/out/same_seed_replay --duration-s 4 --solve-hz 1)
endif()

# The mission program in the bad-input matrix: the classes tests/io's cases do not cover (NaN/inf,
# wrong entry sizes, out of range, huge). Each: exit 2, one stderr line naming the problem, no output.
if(mission IN_LIST MMS_BUILT_EXAMPLES)
  set(_mms_cli_cases
    "wind-nan|wind-mps must be finite|--wind-mps|nan"
    "wind-inf|wind-mps must be finite|--wind-mps|inf"
    "wind-from-nan|wind-from-deg must be finite|--wind-from-deg|nan"
    "duration-minus-inf|duration-s must be finite and >= 0|--duration-s|-inf"
    "duration-huge|duration_s above 1e6 s|--duration-s|1e300"
    "threads-huge|threads must be at most 1024|--threads|5000"
    "solve-hz-three|solve-hz must divide the 40 Hz integration rate|--solve-hz|3"
    "solve-hz-nan|solve-hz must divide the 40 Hz integration rate|--solve-hz|nan"
    "goal-two-numbers|--goal needs 3 comma-separated numbers|--goal|1,2"
    "start-overflow|'1e999' is not a number|--start|1e999,0,900"
    "obstacle-nan-radius|'nan' is not a finite number|--obstacle|1,2,3,nan"
    "intruder-six-numbers|--intruder needs 7 comma-separated numbers|--intruder|1000,1000,900,30,1,2"
    "seed-negative|must be a non-negative integer, got '-1'|--seed|-1"
    "threads-negative|must be a non-negative integer, got '-1'|--threads|-1"
    "wind-huge|wind-mps must be at most 100 m/s|--wind-mps|1e9"
    "obstacle-huge-radius|the radius must be at most 10000 m|--obstacle|19200,6300,882,1e300"
    "intruder-huge-speed|the speed must be at most 1000 m/s|--intruder|19200,6300,882,30,1e9,0,0"
    "start-empty|--start was given an empty value|--start="
    "protection-unknown|protection must be safety-radius or well-clear, got 'sphere'|--protection|sphere"
    "well-clear-negative|well-clear-h-m must be in (0, 10000|--well-clear-h-m|-5"
    "plan-wind-nan|plan-wind must be mission, none or SPEED,FROM_DEG (two finite numbers), got '8,nan'|--plan-wind|8,nan"
    "plan-wind-one-number|plan-wind must be mission, none or SPEED,FROM_DEG, got '8'|--plan-wind|8"
    "plan-wind-huge|plan-wind speed must be in [0, 100] m/s, got 1000000000|--plan-wind|1e9,0"
    "plan-wind-above-airspeed|m/s must be below the airspeed|--plan-wind|30,0"
    "plan-wind-empty|--plan-wind was given an empty value|--plan-wind="
    "range-source-unknown|range-source must be tracked or oracle, got 'truth'|--range-source|truth"
    "intruder-cooperative-typo|'coop' is not a number|--intruder|1000,1000,900,30,1,2,3,coop"
    "no-fly-four-numbers|--no-fly needs 5 comma-separated numbers|--no-fly|19200,6300,882,300"
    "no-fly-negative-radius|--no-fly 19200,6300,882,-3,60: the radius must be in (0, 10000|--no-fly|19200,6300,882,-3,60"
    "no-fly-negative-time|the announcement time must be in [0, 1e6] s, got -5 s|--no-fly|19200,6300,882,300,-5"
    "no-fly-nan-time|'nan' is not a finite number|--no-fly|19200,6300,882,300,nan"
    "max-replans-huge|max-replans must be at most 100, got 1000|--max-replans|1000"
    "controller-unknown|--controller: pid not in {nmpc,l1tecs}|--controller|pid"
    "controller-l1tecs-default-obstacle|controller l1tecs has no sense & avoid|--controller|l1tecs"
    "controller-l1tecs-obstacle|controller l1tecs has no sense & avoid|--controller|l1tecs|--obstacle|19200,6300,882,30"
    "controller-l1tecs-no-fly|controller l1tecs has no sense & avoid|--controller|l1tecs|--no-obstacle|--no-fly|19200,6300,882,300,60"
    "no-obstacle-with-obstacle|no-obstacle contradicts the obstacle(s)|--no-obstacle|--obstacle|19200,6300,882,30")
  foreach(_cell IN LISTS _mms_cli_cases)
    string(REPLACE "|" ";" _cell "${_cell}")
    list(POP_FRONT _cell _case _needle)
    add_test(NAME "robustness: mission bad input ${_case}: exit 2, one stderr line naming it, no output"
      COMMAND bash ${CMAKE_CURRENT_LIST_DIR}/cli_bad_input.sh $<TARGET_FILE:mission>
        ${CMAKE_CURRENT_BINARY_DIR}/out/cli_bad_input ${_case} ${_needle} ${_cell})
  endforeach()
endif()

# The campaign (examples/campaign.cpp): 2 shards through GNU parallel merged by
# scripts/campaign_merge.py equal one run byte for byte (wall-clock columns aside), and --replay
# reproduces a mission's row. 3 missions on a 30 s leg (the mechanics, not the outcomes): ~20 s in
# release on an idle machine (7 runs, each planning the valley once).
if(campaign IN_LIST MMS_BUILT_EXAMPLES)
  set(_name "robustness: campaign 2 shards through GNU parallel merged == one run; replay reproduces a row")
  add_test(NAME "${_name}"
    COMMAND bash ${CMAKE_CURRENT_LIST_DIR}/campaign_shards.sh $<TARGET_FILE:campaign>
      ${PROJECT_SOURCE_DIR}/scripts/campaign_merge.py ${CMAKE_CURRENT_BINARY_DIR}/out/campaign_shards
      --conditions light --missions 3 --leg-s 30 --solve-hz 1)
  set_tests_properties("${_name}" PROPERTIES SKIP_REGULAR_EXPRESSION "^skipped:")
  # The same contract for the L1/TECS autopilot's campaign (no obstacle flown), on a longer leg
  # (the autopilot costs ~1/10 of the NMPC's CPU): its rows, summary and replay name l1tecs.
  set(_name "robustness: campaign --controller l1tecs --no-obstacle in 2 shards merged == one run; replay reproduces a row")
  add_test(NAME "${_name}"
    COMMAND bash ${CMAKE_CURRENT_LIST_DIR}/campaign_shards.sh $<TARGET_FILE:campaign>
      ${PROJECT_SOURCE_DIR}/scripts/campaign_merge.py ${CMAKE_CURRENT_BINARY_DIR}/out/campaign_shards_l1tecs
      --conditions light --missions 3 --leg-s 60 --controller l1tecs --no-obstacle)
  set_tests_properties("${_name}" PROPERTIES SKIP_REGULAR_EXPRESSION "^skipped:")
  # The Slurm recipe of docs/campaign.md (its campaign.sbatch block, extracted by the test) as an
  # array job on a one-node cluster (scripts/slurm_local.sh): merged == one run; a failed and a
  # cancelled shard reported by index, refused by the merge, rerun alone. Its own stage
  # (scripts/test.sh --stage slurm; the release and clang test presets leave "slurm:" out):
  # 39-54 s in release here under other sessions' load (4 missions on a 30 s leg, 10 shard runs;
  # idle not measured). Skips (77) where Slurm cannot start; under CI=true an installed Slurm
  # that does not start fails.
  set(_name "slurm: campaign as a Slurm array job (the docs/campaign.md recipe) merged == one run; a failed and a cancelled shard named by the merge, rerun alone")
  add_test(NAME "${_name}"
    COMMAND bash ${CMAKE_CURRENT_LIST_DIR}/campaign_slurm.sh $<TARGET_FILE:campaign>
      ${PROJECT_SOURCE_DIR}/scripts/campaign_merge.py ${PROJECT_SOURCE_DIR}/docs/campaign.md
      ${PROJECT_SOURCE_DIR}/scripts/slurm_local.sh ${CMAKE_CURRENT_BINARY_DIR}/out/campaign_slurm
      --conditions light --missions 4 --leg-s 30 --solve-hz 1)
  set_tests_properties("${_name}" PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 900)
  # Missions fly in parallel: 1 and 2 threads give the same rows. Named "campaign:" so the TSan
  # stage (its test preset's filter) runs it: ~3 s in release, under a minute under TSan.
  add_test(NAME "campaign: 2 missions on 2 threads give the rows and summary of 1 thread"
    COMMAND bash ${CMAKE_CURRENT_LIST_DIR}/campaign_threads.sh $<TARGET_FILE:campaign>
      ${CMAKE_CURRENT_BINARY_DIR}/out/campaign_threads --conditions light --missions 2 --leg-s 20 --solve-hz 1)
  # COST (ctest's first estimate, seconds under TSan; later runs use the measured times): the
  # longest tests start first, so that in a fresh build tree they do not run alone at the end
  # of ctest -j2 with the other core idle (docs/testing.md, the test order).
  set_tests_properties("campaign: 2 missions on 2 threads give the rows and summary of 1 thread" PROPERTIES COST 30)
  # The encounter campaign: deterministic across threads and shards, and its unmitigated rows at
  # CPA offset 0 are NMACs. 2 missions on a 40 s leg, each flown twice (with and without avoidance).
  # Two tests: the threaded part is named "campaign:" (the TSan stage runs it), the shards and
  # offset-0 part, single-threaded, runs in the other stages only.
  add_test(NAME "campaign: encounters on 1 and 2 threads give the same rows"
    COMMAND bash ${CMAKE_CURRENT_LIST_DIR}/campaign_encounters.sh $<TARGET_FILE:campaign>
      ${PROJECT_SOURCE_DIR}/scripts/campaign_merge.py ${CMAKE_CURRENT_BINARY_DIR}/out/campaign_encounters_threads
      threads --missions 2 --leg-s 40 --solve-hz 1)
  set_tests_properties("campaign: encounters on 1 and 2 threads give the same rows" PROPERTIES COST 100)
  add_test(NAME "robustness: encounter campaign in 2 shards merged == one run; CPA offset 0 unmitigated is an NMAC"
    COMMAND bash ${CMAKE_CURRENT_LIST_DIR}/campaign_encounters.sh $<TARGET_FILE:campaign>
      ${PROJECT_SOURCE_DIR}/scripts/campaign_merge.py ${CMAKE_CURRENT_BINARY_DIR}/out/campaign_encounters_shards
      shards --missions 2 --leg-s 40 --solve-hz 1)
  # A drawn encounter replayed: the campaign's mission 48 (a 33.8 m/s intruder from the beam seen
  # 6 s before its CPA, 30 m above, the terrain 90-110 m below the level line ahead) is an NMAC
  # without avoidance and, with the descent the terrain allows (terrain_descent_margin_m), none
  # with it (at the planned clearance's margin no descent was allowed: 31.2 m, an NMAC). ~7 s.
  add_test(NAME "robustness: encounter campaign mission 48, a late beam intruder above near the terrain, is escaped by a descent"
    COMMAND bash ${CMAKE_CURRENT_LIST_DIR}/campaign_encounter_replay.sh $<TARGET_FILE:campaign>
      ${CMAKE_CURRENT_BINARY_DIR}/out/campaign_encounter_replay_48 48 "mode,.*descend up to" --missions 100)
  # Mission 228: an intruder overtaking from behind at 52.5 m/s, seen 51 s before its CPA, passes
  # 161 m from the centre on the present course while the planned path leads to an NMAC; judged
  # along the planned path it is avoided from its detection (before: avoidance 15 s before the CPA
  # beside terrain, an NMAC at 87 m, 31.6 m vertical; now 228 m). ~10 s.
  add_test(NAME "robustness: encounter campaign mission 228, an overtaking intruder the planned path meets, is avoided from its detection"
    COMMAND bash ${CMAKE_CURRENT_LIST_DIR}/campaign_encounter_replay.sh $<TARGET_FILE:campaign>
      ${CMAKE_CURRENT_BINARY_DIR}/out/campaign_encounter_replay_228 228 "mode,.*on a collision course along the planned path" --missions 700)
  # Mission 574: a second intruder flies beside the aircraft at ~250 m for 40 s while the path
  # climbs at full throttle towards rising ground; no course of the cone clears the terrain.
  # Before terrain_back_to_path the clearest cone course and a climb ran 200-280 m off the path,
  # 40 m below it, into the ground at 149.5 s; now the aircraft heads back to the planned path
  # (terrain before traffic) and passes the intruder at 172.7 m. ~7 s.
  add_test(NAME "robustness: encounter campaign mission 574, no cone course clears the terrain, goes back to the planned path"
    COMMAND bash ${CMAKE_CURRENT_LIST_DIR}/campaign_encounter_replay.sh $<TARGET_FILE:campaign>
      ${CMAKE_CURRENT_BINARY_DIR}/out/campaign_encounter_replay_574 574 "terrain,.*back to the planned path" --missions 700)
  # ... and without the rule (--no-terrain-back-to-path) the same replay still ends on the terrain:
  # the rule is what clears it, and the test above can fail.
  add_test(NAME "robustness: encounter campaign mission 574 without the way back to the path ends on the terrain"
    COMMAND bash ${CMAKE_CURRENT_LIST_DIR}/campaign_encounter_outcome.sh $<TARGET_FILE:campaign>
      ${CMAKE_CURRENT_BINARY_DIR}/out/campaign_encounter_replay_574_off 574 terrain --missions 700
      --no-terrain-back-to-path)
  # The campaign's own bad input: exit 2, one stderr line naming it, no output.
  set(_mms_campaign_cases
    "campaign-shard-beyond|--shard must be i/n with 1 <= i <= n|--shard|3/2"
    "campaign-shard-zero|--shard must be i/n with 1 <= i <= n|--shard|0/2"
    "campaign-missions-zero|--missions must be in [1, 1e8]|--missions|0"
    "campaign-seed-negative|must be a non-negative integer, got '-1'|--seed|-1"
    "campaign-leg-too-long|is not inside the planned path|--leg-s|1e6"
    "campaign-conditions|--conditions: severe not in {calm,light,moderate,strong}|--conditions|severe"
    "campaign-solve-hz|--solve-hz must divide the 40 Hz integration rate|--solve-hz|3"
    "campaign-max-intruders-zero|--max-intruders must be in [1, 8]|--max-intruders|0"
    "campaign-protection|--protection must be safety-radius or well-clear|--protection|sphere"
    "campaign-cpa-offset-nan|--cpa-offset-max-m must be in [0, 5000]|--cpa-offset-max-m|nan"
    "campaign-range-source|--range-source must be tracked or oracle, got 'truth'|--range-source|truth"
    "campaign-cooperative-fraction|--cooperative-fraction must be a probability in [0, 1], got 2|--cooperative-fraction|2"
    "campaign-cooperative-fraction-nan|--cooperative-fraction must be a probability in [0, 1]|--cooperative-fraction|nan"
    "campaign-controller-unknown|controller must be nmpc or l1tecs, got 'pid'|--controller|pid"
    "campaign-controller-l1tecs-obstacle|--controller l1tecs has no sense & avoid: it flies only with --no-obstacle|--controller|l1tecs"
    "campaign-controller-l1tecs-encounters|--controller l1tecs has no sense & avoid|--controller|l1tecs|--no-obstacle|--encounters"
    "campaign-no-obstacle-encounters|--no-obstacle and --encounters do not combine|--no-obstacle|--encounters")
  foreach(_cell IN LISTS _mms_campaign_cases)
    string(REPLACE "|" ";" _cell "${_cell}")
    list(POP_FRONT _cell _case _needle)
    add_test(NAME "robustness: ${_case}: exit 2, one stderr line naming it, no output"
      COMMAND bash ${CMAKE_CURRENT_LIST_DIR}/cli_bad_input.sh $<TARGET_FILE:campaign>
        ${CMAKE_CURRENT_BINARY_DIR}/out/cli_bad_input ${_case} ${_needle} ${_cell})
  endforeach()
endif()

# The test job's packages: every program, data path and Python module the test scripts and these
# registrations call comes from a Debian package scripts/test.sh installs (MMS_PKGS_TEST_JOB in
# scripts/deps.sh) or the base system, so a fresh machine has it (python3 once came only with
# the demo's list). Skips (77) without dpkg, fails then under CI=true. Not C++: not in the
# sanitizer builds, the release and clang runs cover it.
if(NOT CMAKE_CXX_FLAGS MATCHES "sanitize")
  set(_name "robustness: every program the test scripts call comes from a package scripts/test.sh installs")
  add_test(NAME "${_name}" COMMAND bash ${CMAKE_CURRENT_LIST_DIR}/test_job_tools.sh ${PROJECT_SOURCE_DIR})
  set_tests_properties("${_name}" PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 120)
endif()

# scripts/test_shards.py, which splits a stage's tests into the shards scripts/test.sh runs on its
# pool and merges their JUnit files: no test lost or run twice, the shards balanced (a script: no
# build).
add_test(NAME "robustness: test_shards.py puts each test in one shard, balanced, and merges the shards' JUnit files"
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_LIST_DIR}/test_shards_check.py ${PROJECT_SOURCE_DIR})

# The include direction of include/mms against the table in docs/ARCHITECTURE.md (a script: no build).
add_test(NAME "robustness: include direction of include/mms follows docs/ARCHITECTURE.md"
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_LIST_DIR}/include_direction.py ${PROJECT_SOURCE_DIR})

# No issue numbers in the code, and the headers cite only files of the repository (a script: no
# build): comments cite the doc that holds the fact. The self-test first proves that each form of
# an issue number and a citation of a missing file is caught.
add_test(NAME "robustness: no issue numbers in the code, headers cite only repository files"
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_LIST_DIR}/no_issue_numbers.py --self-test ${PROJECT_SOURCE_DIR})

# The C++ against .clang-format (scripts/format_check.sh: clang-format-19; skips where it is
# absent, fails so under CI=true). The self-test: a misformatted file fails by name, --fix
# formats it. The tree check: every .hpp/.inl/.cpp under include/ examples/ tests/ bench/ src/
# as .clang-format lays it out; once, in the g++ release configuration (the other trees hold the
# same sources), docs/testing.md.
add_test(NAME "robustness: format_check.sh fails on a misformatted file and --fix formats it"
  COMMAND bash ${PROJECT_SOURCE_DIR}/scripts/format_check.sh --self-test)
set_tests_properties("robustness: format_check.sh fails on a misformatted file and --fix formats it"
  PROPERTIES SKIP_RETURN_CODE 77)
if(CMAKE_BUILD_TYPE STREQUAL "Release" AND CMAKE_CXX_COMPILER_ID STREQUAL "GNU"
   AND NOT CMAKE_CXX_FLAGS MATCHES "sanitize")
  add_test(NAME "robustness: the C++ tree is laid out as .clang-format says"
    COMMAND bash ${PROJECT_SOURCE_DIR}/scripts/format_check.sh)
  set_tests_properties("robustness: the C++ tree is laid out as .clang-format says"
    PROPERTIES SKIP_RETURN_CODE 77)
endif()

# scripts/test_cache.py on a small project of its own (a header, two test files in one unity batch):
# an edit to one test file re-runs its cases and reuses the other's, a header edit or a helper at
# namespace scope re-runs both, a preset's option or a CMakeLists comment re-runs none, a failed
# case and a crashed step keep no key. Its outcome depends on
# test_cache.py and the toolchain, not on mms's C++ (label mms-cache:reads-no-sources: not re-run
# after every C++ edit); once, in the g++ release configuration, as the format check.
if(CMAKE_BUILD_TYPE STREQUAL "Release" AND CMAKE_CXX_COMPILER_ID STREQUAL "GNU"
   AND NOT CMAKE_CXX_FLAGS MATCHES "sanitize")
  set(_name "robustness: test_cache.py re-runs an edited test file's cases only, all after a header edit; keeps no failure")
  add_test(NAME "${_name}"
    COMMAND bash ${CMAKE_CURRENT_LIST_DIR}/test_cache.sh ${PROJECT_SOURCE_DIR}/scripts/test_cache.py
      ${CMAKE_CURRENT_BINARY_DIR}/out/test_cache)
  set_tests_properties("${_name}" PROPERTIES LABELS "mms-cache:reads-no-sources" TIMEOUT 600)
endif()

# Determinism across compilers: in the clang configuration, its mission program and the release
# (g++) tree's, run with the same seed, write the same trajectory byte for byte (the default
# mission, avoidance included, 383 s: measured identical on 7678 rows). The same lane ISA runs in
# both (chosen from the CPU); across ISAs results agree to ~1e-12 only (README, MMS_ISA).
if(CMAKE_CXX_COMPILER_ID MATCHES "Clang" AND mission IN_LIST MMS_BUILT_EXAMPLES)
  set(MMS_REFERENCE_MISSION ${PROJECT_SOURCE_DIR}/build/release/examples/mission CACHE FILEPATH
    "the g++ (release preset) mission program the clang build's must match")
  set(_name "robustness: mission built by g++ and by clang writes the same trajectory for the same seed")
  add_test(NAME "${_name}"
    COMMAND bash ${CMAKE_CURRENT_LIST_DIR}/cross_compiler_replay.sh ${MMS_REFERENCE_MISSION}
      $<TARGET_FILE:mission> ${CMAKE_CURRENT_BINARY_DIR}/out/cross_compiler_replay)
  set_tests_properties("${_name}" PROPERTIES SKIP_RETURN_CODE 77)
endif()
