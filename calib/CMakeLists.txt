# Host calibration tools and the double-precision reference (C++17, Eigen).
find_package(Eigen3 3.3 REQUIRED NO_MODULE)

# Double-precision reference of the per-sample math (tests and benchmarks).
add_library(sins_ref INTERFACE)
target_include_directories(sins_ref INTERFACE include)
target_link_libraries(sins_ref INTERFACE Eigen3::Eigen)

# sins-calib: poses from a recording, six-position (cal_six_compute, the
# board's function) or least squares; writes sins-cal/1.
add_executable(sins-calib sins_calib.cpp thermal.cpp)
target_link_libraries(sins-calib PRIVATE sins_core sins_rec sins_caljson Eigen3::Eigen)
sins_cxx_warnings(sins-calib)
