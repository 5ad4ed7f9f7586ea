# sins-sim tests (docs/scenario.md): engine and reader unit tests, the
# scenario bad-file corpus through the tool, and the bounded scenario fuzzer.
add_executable(test_sim test_sim.cpp)
target_link_libraries(test_sim PRIVATE sins_simlib sins_core Eigen3::Eigen GTest::gtest_main)
sins_cxx_warnings(test_sim)
gtest_discover_tests(test_sim DISCOVERY_TIMEOUT 60 PROPERTIES LABELS check)

add_test(NAME sim.cli COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/test_sim_cli.sh ${CMAKE_BINARY_DIR}/bin
                              ${CMAKE_CURRENT_SOURCE_DIR})

# Bounded fuzzing of the scenario reader (clang libFuzzer + ASan + UBSan), 20 s.
add_test(NAME fuzz.scenario COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run_fuzz.sh ${PROJECT_SOURCE_DIR}
                                    ${CMAKE_BINARY_DIR}/fuzz-scenario 20)
set_tests_properties(fuzz.scenario PROPERTIES TIMEOUT 300)

# make demo's script (scripts/demo.sh) on its embedded default, checked.
add_test(NAME demo.report COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/test_demo.sh ${PROJECT_SOURCE_DIR}
                                   ${CMAKE_BINARY_DIR}/bin)

# sins-sim's world: vibration, chip B's clock, anti-alias delays.
add_executable(test_sim_world test_world.cpp)
target_link_libraries(test_sim_world PRIVATE sins_simlib sins_core Eigen3::Eigen GTest::gtest_main)
sins_cxx_warnings(test_sim_world)
gtest_discover_tests(test_sim_world DISCOVERY_TIMEOUT 60 PROPERTIES LABELS check)
sins_check(sim.cli)
