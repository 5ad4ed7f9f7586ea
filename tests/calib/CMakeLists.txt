# Calibration: cal_six_compute unit tests, sins-calib accuracy on simulated
# truth (generator in truth.hpp), on the real Xsens data, and bad input.
find_package(Eigen3 3.3 REQUIRED NO_MODULE)

add_executable(test_cal_six test_cal_six.cpp)
target_link_libraries(test_cal_six PRIVATE sins_core Eigen3::Eigen GTest::gtest_main)
sins_cxx_warnings(test_cal_six)
gtest_discover_tests(test_cal_six DISCOVERY_TIMEOUT 60)
