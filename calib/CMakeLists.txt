# Host calibration tools and the double-precision reference (C++17, Eigen).
find_package(Eigen3 3.3 REQUIRED NO_MODULE)

# Double-precision reference of the per-sample math (tests and benchmarks).
add_library(sins_ref INTERFACE)
target_include_directories(sins_ref INTERFACE include)
target_link_libraries(sins_ref INTERFACE Eigen3::Eigen)

# sins-calib: poses from a recording, six-position (cal_six_compute, the
# board's function) or least squares; writes sins-cal/1.
add_executable(sins-calib sins_calib.cpp noise.cpp allan.cpp)
target_link_libraries(sins-calib PRIVATE sins_core sins_rec sins_caljson Eigen3::Eigen)
sins_cxx_warnings(sins-calib)

# The Allan deviation (allan.hpp) for the tests and benchmarks, and the plot
# of sins-calib --method noise --plot (python3 + matplotlib), beside the binary.
add_library(sins_allan STATIC allan.cpp)
target_include_directories(sins_allan PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(sins_allan PUBLIC Eigen3::Eigen)
sins_cxx_warnings(sins_allan)
configure_file(sins_allan_plot.py ${CMAKE_BINARY_DIR}/bin/sins-allan-plot COPYONLY)
