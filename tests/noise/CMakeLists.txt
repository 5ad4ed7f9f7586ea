# Noise characterisation (sins-calib --method noise, calib/allan.hpp,
# docs/calibration.md): the estimator against a direct evaluation, the
# fitted coefficients against sins-sim's truth, the curves against
# allantools (PyPI, build/venv-allan from scripts/install-deps.sh test), bad
# input, the plot, and the detector on a wandering board (docs/fdi.md).
add_executable(test_allan test_allan.cpp)
target_link_libraries(test_allan PRIVATE sins_allan GTest::gtest_main)
sins_cxx_warnings(test_allan)
gtest_discover_tests(test_allan DISCOVERY_TIMEOUT 60 PROPERTIES LABELS check)

add_test(NAME noise.sim_truth COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/test_noise_sim.py
                                      ${CMAKE_BINARY_DIR}/bin)
set_tests_properties(noise.sim_truth PROPERTIES TIMEOUT 600)

# The venv is made by `make test` (scripts/install-deps.sh test); without
# it the test fails and says so.
add_test(NAME noise.allantools COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run_allantools.sh ${PROJECT_SOURCE_DIR}
                                        ${CMAKE_BINARY_DIR}/bin)
set_tests_properties(noise.allantools PROPERTIES TIMEOUT 600)

add_test(NAME noise.cli COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/test_noise_cli.sh ${CMAKE_BINARY_DIR}/bin)
set_tests_properties(noise.cli PROPERTIES TIMEOUT 600)

add_test(NAME noise.fdi_wander COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/test_fdi_wander.py
                                       ${CMAKE_BINARY_DIR}/bin)
set_tests_properties(noise.fdi_wander PROPERTIES TIMEOUT 900)

add_executable(test_sim_slow test_sim_slow.cpp)
target_link_libraries(test_sim_slow PRIVATE sins_simlib sins_allan sins_core GTest::gtest_main)
sins_cxx_warnings(test_sim_slow)
gtest_discover_tests(test_sim_slow DISCOVERY_TIMEOUT 60)
sins_check(noise.cli)
