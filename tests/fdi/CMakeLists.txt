# FDI tests (gtest) and the Monte Carlo benchmark driver (make bench).
add_executable(test_fdi test_fdi.cpp)
target_link_libraries(test_fdi PRIVATE sins_core Eigen3::Eigen GTest::gtest_main)
sins_cxx_warnings(test_fdi)
gtest_discover_tests(test_fdi DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)

add_executable(bench_fdi bench_fdi.cpp)
target_link_libraries(bench_fdi PRIVATE sins_core Eigen3::Eigen)
sins_cxx_warnings(bench_fdi)

add_test(NAME fdi.replay_end_to_end
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/test_fdi_replay.sh ${CMAKE_BINARY_DIR}/bin
                 ${PROJECT_SOURCE_DIR}/tests/data)

# The inter-chip skew estimated from a replayed sins-sim recording whose
# chip B samples a known skew after chip A (issue 21 item 2).
add_test(NAME fdi.skew_replay COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/test_skew_replay.sh ${CMAKE_BINARY_DIR}/bin)
set_tests_properties(fdi.skew_replay PROPERTIES TIMEOUT 600)
