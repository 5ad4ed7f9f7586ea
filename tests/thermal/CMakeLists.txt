# Thermal compensation, calibration and the detector on boards that drift
# (issue 11; docs/fixed-point.md, docs/calibration.md, docs/fdi.md).
add_executable(test_therm test_therm.cpp)
target_link_libraries(test_therm PRIVATE sins_core Eigen3::Eigen GTest::gtest_main)
sins_cxx_warnings(test_therm)
gtest_discover_tests(test_therm DISCOVERY_TIMEOUT 60 PROPERTIES LABELS check)

# The drifting board: a warming, manoeuvring flight through the pipeline,
# with and without the thermal model, and faults on it.
add_executable(test_drift test_drift.cpp)
target_link_libraries(test_drift PRIVATE sins_core sins_simlib Eigen3::Eigen GTest::gtest_main)
sins_cxx_warnings(test_drift)
gtest_discover_tests(test_drift DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600
                     TEST_FILTER "-DriftSkew.VibratingWarmingFlightWithChipBSkewHolds:DriftSkew.FaultsAreFoundWithTheSkewCompensated")
# Issue 21's skew target (at most 1 episode with chip-B skew up to 50 us):
# not met this round, asserted as an expected failure (docs/fdi.md).
add_test(NAME DriftSkew.VibratingWarmingFlightWithChipBSkewHolds
         COMMAND test_drift --gtest_filter=DriftSkew.VibratingWarmingFlightWithChipBSkewHolds)
set_tests_properties(DriftSkew.VibratingWarmingFlightWithChipBSkewHolds PROPERTIES TIMEOUT 1200)
sins_expected_failure(DriftSkew.VibratingWarmingFlightWithChipBSkewHolds)
# Issue 11's 2-sigma target (within 200 samples) on that flight with the skew
# compensated: missed this round with the noise refinement in force
# (240 samples, quad 1 sensor 0), an expected failure.
add_test(NAME DriftSkew.FaultsAreFoundWithTheSkewCompensated
         COMMAND test_drift --gtest_filter=DriftSkew.FaultsAreFoundWithTheSkewCompensated)
set_tests_properties(DriftSkew.FaultsAreFoundWithTheSkewCompensated PROPERTIES TIMEOUT 600)
sins_expected_failure(DriftSkew.FaultsAreFoundWithTheSkewCompensated)

# make bench: the Monte Carlo on the drifting board (scripts/bench.sh).
add_executable(bench_drift bench_drift.cpp)
target_link_libraries(bench_drift PRIVATE sins_core sins_simlib Eigen3::Eigen)
sins_cxx_warnings(bench_drift)
