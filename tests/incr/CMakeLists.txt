# The navigation increments (issue 14, docs/increments.md): the coning and
# sculling comparison against the exact solution (also printed by the demo).
find_package(Eigen3 3.3 REQUIRED NO_MODULE) # also without tests/ (the demo preset)
add_executable(sins-coning coning.cpp)
target_link_libraries(sins-coning PRIVATE sins_sim sins_outfile Eigen3::Eigen)
target_include_directories(sins-coning PRIVATE ${PROJECT_SOURCE_DIR}/tests/lib) # the one sensor model
sins_cxx_warnings(sins-coning)
set_target_properties(sins-coning PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin) # a tool
add_test(NAME incr.coning_sculling_targets COMMAND sins-coning --seconds 20)
if(SINS_TESTS)
  sins_check(incr.coning_sculling_targets)
endif()
