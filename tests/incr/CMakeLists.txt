# The navigation increments (issue 14, docs/increments.md): the coning and
# sculling comparison against the exact solution (also printed by the demo).
add_executable(sins-coning coning.cpp)
target_link_libraries(sins-coning PRIVATE sins_sim Eigen3::Eigen)
sins_cxx_warnings(sins-coning)
add_test(NAME incr.coning_sculling_targets COMMAND sins-coning --seconds 20)
