# Host calibration tools and the double-precision reference (C++17, Eigen).
find_package(Eigen3 3.3 REQUIRED NO_MODULE)

# Double-precision reference of the per-sample math (tests and benchmarks).
add_library(sins_ref INTERFACE)
target_include_directories(sins_ref INTERFACE include)
target_link_libraries(sins_ref INTERFACE Eigen3::Eigen)

# sins-calib: poses from a recording, six-position (cal_six_compute, the
# board's function) or least squares (lsq*.cpp), or the Allan deviation
# (--method noise: noise.cpp, allan.cpp), or the thermal model (--method
# thermal: thermal.cpp); writes sins-cal/1.
add_executable(sins-calib sins_calib.cpp segment.cpp gravity.cpp lsq.cpp lsq_accel.cpp lsq_gyro.cpp
                          lsq_pos.cpp noise.cpp allan.cpp thermal.cpp plot_run.cpp)
target_link_libraries(sins-calib PRIVATE sins_core sins_rec sins_caljson Eigen3::Eigen)
sins_cxx_warnings(sins-calib)
# The fits integrate every turn many times: optimised even in the Debug
# (sanitizer) build, so the tests on long recordings stay quick.
target_compile_options(sins-calib PRIVATE -O2)
target_compile_definitions(sins-calib PRIVATE SINS_PYTHON="${SINS_PYTHON}")

# The Allan deviation (allan.hpp) for the tests and benchmarks, and the plot
# of sins-calib --method noise --plot (python3 + matplotlib).
add_library(sins_allan STATIC allan.cpp)
target_include_directories(sins_allan PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(sins_allan PUBLIC Eigen3::Eigen)
sins_cxx_warnings(sins_allan)
# Helpers, not tools: in libexec/ beside bin/ (plot_run.cpp finds them there).
configure_file(sins_allan_plot.py ${CMAKE_BINARY_DIR}/libexec/sins-allan-plot COPYONLY)
# ... and of sins-calib --method thermal --plot.
configure_file(sins_thermal_plot.py ${CMAKE_BINARY_DIR}/libexec/sins-thermal-plot COPYONLY)
