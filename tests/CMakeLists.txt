# Tests, test helpers and benchmarks land in build/*/tests, apart from the
# tools in build/*/bin (sins-coning, the one tool defined under tests/, says
# so itself).
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
set(SINS_TESTS_BIN ${CMAKE_BINARY_DIR}/tests)

find_package(GTest REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)

# The tests' shared helpers: the one sensor model (lib/sensor_model.hpp).
include_directories(${CMAKE_CURRENT_SOURCE_DIR}/lib)

# The shared real IMU recordings (read-only): beside the clone in CI.
if(EXISTS ${PROJECT_SOURCE_DIR}/../shared/data/real)
  get_filename_component(_sins_real ${PROJECT_SOURCE_DIR}/../shared/data/real ABSOLUTE)
else()
  set(_sins_real /work/shared/data/real)
endif()
set(SINS_REAL_DATA ${_sins_real} CACHE PATH "shared real IMU recordings (read-only)")

add_executable(test_core unit/test_quad_ref.cpp unit/test_cal.cpp unit/test_fmt.cpp unit/test_dmath.cpp)
target_link_libraries(test_core PRIVATE sins_core sins_ref GTest::gtest_main)
target_include_directories(test_core PRIVATE ${PROJECT_SOURCE_DIR}/firmware/src) # dmath.h (private)
sins_cxx_warnings(test_core)

add_executable(test_rec unit/test_rec.cpp)
target_link_libraries(test_rec PRIVATE sins_rec GTest::gtest_main)
sins_cxx_warnings(test_rec)

include(GoogleTest)

# make check: the fast tier (unit, codec, calibration and golden tests; no
# VM, no bare root, no board emulation, no cross build) is every test labelled
# `check` (ctest --preset check); sins-check-deps builds what they run. A
# test of this directory joins with sins_check(TEST...), a gtest binary with
# `PROPERTIES LABELS check` on its gtest_discover_tests (set_property(TEST)
# reaches only the tests of its own directory).
function(sins_check)
  set_property(TEST ${ARGN} APPEND PROPERTY LABELS check)
endfunction()
add_custom_target(sins-check-deps)

# A gtest binary split in two tiers: the tests named in SLOW (a gtest filter,
# NAME:NAME...) are left out of `make check` (each takes 20 s or more under
# ASan: the long calibration and flight accuracy tests), the rest are labelled
# `check`; `make test` runs both. PROPERTIES go to both halves.
function(sins_gtest_tiers target)
  cmake_parse_arguments(PARSE_ARGV 1 T "" "SLOW" "PROPERTIES")
  gtest_discover_tests(${target} DISCOVERY_TIMEOUT 60 TEST_FILTER "-${T_SLOW}"
                       PROPERTIES ${T_PROPERTIES} LABELS check)
  gtest_discover_tests(${target} DISCOVERY_TIMEOUT 60 TEST_FILTER "${T_SLOW}"
                       PROPERTIES ${T_PROPERTIES} LABELS slow)
endfunction()

# A target missed this round stays asserted (a budget is a promise, never
# raised to pass): the test prints one line `XFAIL: FIGURE against TARGET`
# when, and only when, the target itself is the one thing that failed, and
# `XPASS: ...` when it is met. Marked with this function, such a test passes
# on its XFAIL line alone, so that a met target (no XFAIL line) or any other
# failure shows as a failure; `make test` lists every XFAIL line at the end
# (scripts/xfail-summary.sh), and so does `make check`.
function(sins_expected_failure test)
  set_tests_properties(${test} PROPERTIES PASS_REGULAR_EXPRESSION "(^|\n)XFAIL: ")
  set_property(TEST ${test} APPEND PROPERTY LABELS xfail)
endfunction()
gtest_discover_tests(test_core DISCOVERY_TIMEOUT 60 PROPERTIES LABELS check)
gtest_discover_tests(test_rec DISCOVERY_TIMEOUT 60 PROPERTIES LABELS check)

add_test(NAME replay.end_to_end
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/replay/test_replay.sh ${CMAKE_BINARY_DIR}/bin
                 ${CMAKE_CURRENT_SOURCE_DIR}/data)

add_test(NAME lint.cppcheck COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/lint/lint.sh cppcheck ${CMAKE_BINARY_DIR})
add_test(NAME lint.clang_tidy COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/lint/lint.sh clang-tidy ${CMAKE_BINARY_DIR})

# The banned-token scan must catch what it bans (a test that can fail).
add_test(NAME lint.per_sample_scan_catches_float
         COMMAND ${CMAKE_COMMAND} -E env bash -c
                 "printf 'int f(void) { float x = 1; return (int)x; }\\n' > per_sample_probe.c && ! ${PROJECT_SOURCE_DIR}/scripts/check-per-sample.sh per_sample_probe.c")

add_executable(bench_core bench/bench_core.cpp)
target_link_libraries(bench_core PRIVATE sins_core sins_ref)
sins_cxx_warnings(bench_core)
add_subdirectory(replay)
add_subdirectory(tools)
add_subdirectory(sim)
add_subdirectory(golden)
add_subdirectory(can)
add_subdirectory(incr)
add_subdirectory(import)
add_subdirectory(corpus)

# libFuzzer targets of the recording and calibration readers (clang, own
# configure in build/host/fuzz; about 20 s each, see tests/fuzz/run.sh).
add_test(NAME fuzz.readers COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/run.sh ${CMAKE_BINARY_DIR}/fuzz)
set_tests_properties(fuzz.readers PROPERTIES TIMEOUT 300 ENVIRONMENT "FUZZ_SECONDS=20")
add_subdirectory(qemu)
add_subdirectory(board)
add_subdirectory(calib)
add_subdirectory(fdi)
add_subdirectory(thermal)
add_subdirectory(linux)
add_subdirectory(noise)
add_subdirectory(bare)

# The suite's plot, emulator and client cases again with a foreign python3
# (one without the packages) first on PATH, and the tools under a foreign
# PYTHONPATH and PYTHONHOME (issue 22: one interpreter, chosen at install).
add_test(NAME python.foreign_python3_first_on_path
         COMMAND ${SINS_PYTHON} -I ${CMAKE_CURRENT_SOURCE_DIR}/foreign/test_foreign_python.py ${CMAKE_BINARY_DIR}
                 "^(noise\\.cli|demo\\.report|Thermal\\.SweepFitMeetsTheTargetsOnAnotherWarmup|can\\.end_to_end_replay|can\\.calmode_gyro_turns|linux\\.sins_can_dbc|board\\.refusals)$")
set_tests_properties(python.foreign_python3_first_on_path PROPERTIES TIMEOUT 2400 PROCESSORS 2)
sins_check(replay.end_to_end lint.per_sample_scan_catches_float)
# What the tests labelled check run (make check builds only these).
add_dependencies(sins-check-deps sins-replay sins-sim sins-calib sins-import sins-coning sins-cal2store
                 test_core test_rec test_sim test_sim_world test_can test_can_nav rec_probe test_cal_six
                 test_calib_tool test_calib_thermal test_therm test_allan test_icm42688_drv)
