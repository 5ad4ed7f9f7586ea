# Host calibration tools and the double-precision reference (C++17, Eigen).
find_package(Eigen3 3.3 REQUIRED NO_MODULE)

# Double-precision reference of the per-sample math (tests and benchmarks).
add_library(sins_ref INTERFACE)
target_include_directories(sins_ref INTERFACE include)
target_link_libraries(sins_ref INTERFACE Eigen3::Eigen)
