# Calibration: cal_six_compute unit tests (exact recovery, model in
# truth.hpp), sins-calib accuracy on sins-sim scenarios (truth from
# --cal-out), on the real Xsens and T265 data through sins-import, bad input.
find_package(Eigen3 3.3 REQUIRED NO_MODULE)

add_executable(test_cal_six test_cal_six.cpp)
target_link_libraries(test_cal_six PRIVATE sins_core Eigen3::Eigen GTest::gtest_main)
sins_cxx_warnings(test_cal_six)
gtest_discover_tests(test_cal_six DISCOVERY_TIMEOUT 60 PROPERTIES LABELS check)

# Accuracy and behaviour of the sins-calib tool (runs the binary).
add_executable(test_calib_tool test_calib_tool.cpp)
target_link_libraries(test_calib_tool PRIVATE sins_core sins_caljson Eigen3::Eigen GTest::gtest_main)
target_compile_definitions(test_calib_tool PRIVATE
    SINS_CALIB_BIN="$<TARGET_FILE:sins-calib>"
    SINS_REPLAY_BIN="$<TARGET_FILE:sins-replay>"
    SINS_SIM_BIN="$<TARGET_FILE:sins-sim>"
    SINS_IMPORT_BIN="$<TARGET_FILE:sins-import>"
    SINS_REAL_DATA="${SINS_REAL_DATA}")
add_dependencies(test_calib_tool sins-calib sins-sim sins-import sins-replay)
sins_cxx_warnings(test_calib_tool)
sins_gtest_tiers(test_calib_tool PROPERTIES TIMEOUT 300
    SLOW "CalibTool.GyroConvergesFromNominalScales50PercentOff:CalibTool.LocalGravityFromLatitudeAndTheCostOfStandardG:CalibTool.LsqWith24RandomPosesIsWithinTargetsInItsFrame:CalibTool.PositionsFromTheTurnsWithin1MmOfTheTruthRelativeToAx:CalibTool.GyroTriadFromTheTurnsIsWithinTheIssueTargetsInTheAccelFrame:CalibTool.GyroGSensitivityFromThePosesWithinTheIssueTarget")
# Issue 23's targets not met this round: each asserted by its own test, an
# expected failure (prints XFAIL with the figure, tests/CMakeLists.txt).
# (The Xsens gravity-direction targets are met since the gyro g-sensitivity
# fit: asserted in RealXsensAgainstImuTkIssue23Targets.)
function(sins_calib_xfail name gtest)
  add_test(NAME calib.${name}
           COMMAND test_calib_tool --gtest_also_run_disabled_tests --gtest_filter=CalibTool.DISABLED_${gtest})
  set_tests_properties(calib.${name} PROPERTIES TIMEOUT 300)
  sins_expected_failure(calib.${name})
  sins_check(calib.${name})
endfunction()
sins_calib_xfail(t265_insample_on_imutk_intervals RealT265InSampleOnImuTksIntervalsNoWorseThanToday)

# Benchmark input: make bench times sins-calib on a one-hour 1 kHz sins-sim
# recording; this writes its scenario.
add_executable(bench_calib_gen bench_calib_gen.cpp)
target_link_libraries(bench_calib_gen PRIVATE sins_core)
sins_cxx_warnings(bench_calib_gen)

# The same six-position case on the host and on a Cortex-M4F under qemu:
# bit-identical results (soft double vs SSE2, -ffp-contract=off).
add_executable(m4_case_host m4/m4_case_host.c)
target_link_libraries(m4_case_host PRIVATE sins_core)
target_include_directories(m4_case_host PRIVATE m4)
sins_c_warnings(m4_case_host)
add_test(NAME calib.cal_six_bit_identical_on_cortex_m4
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/m4/test_m4_bitexact.sh $<TARGET_FILE:m4_case_host>
                 ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/m4)

# sins-calib --method thermal on sins-sim sweeps (issue 11): the fitted
# model against the thermal truth on another warm-up, bias only, refusals.
add_executable(test_calib_thermal test_calib_thermal.cpp)
target_link_libraries(test_calib_thermal PRIVATE sins_core sins_caljson GTest::gtest_main)
target_compile_definitions(test_calib_thermal PRIVATE
    SINS_CALIB_BIN="$<TARGET_FILE:sins-calib>"
    SINS_REPLAY_BIN="$<TARGET_FILE:sins-replay>"
    SINS_SIM_BIN="$<TARGET_FILE:sins-sim>")
add_dependencies(test_calib_thermal sins-calib sins-sim sins-replay)
sins_cxx_warnings(test_calib_thermal)
sins_gtest_tiers(test_calib_thermal PROPERTIES TIMEOUT 600
    SLOW "Thermal.VibratingWarmingFlightWithTheFittedModelHolds:Thermal.WarmingFlightWithTheFittedModelHolds")
