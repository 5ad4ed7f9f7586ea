# sins-sim: scenario reader, simulation engine and the tool (docs/scenario.md).
find_package(Eigen3 REQUIRED NO_MODULE)

add_library(sins_simlib STATIC scenario.cpp simulator.cpp vibration.cpp true_cal.cpp)
target_include_directories(sins_simlib PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(sins_simlib PUBLIC Eigen3::Eigen PkgConfig::JANSSON sins_caljson)
sins_cxx_warnings(sins_simlib)

# The tool: the one recording writer, output files renamed on success.
add_executable(sins-sim sins_sim.cpp)
target_link_libraries(sins-sim PRIVATE sins_simlib sins_rec_write sins_outfile)
sins_cxx_warnings(sins-sim)
