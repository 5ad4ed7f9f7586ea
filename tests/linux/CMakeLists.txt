# Linux HAL: host unit tests, and the VM suite against a real kernel
# (tests/vm/setup once, then one boot running vm_suite.sh).
add_executable(test_hal_linux test_hal_linux.cpp)
target_link_libraries(test_hal_linux PRIVATE sins_hal_linux GTest::gtest_main)
sins_cxx_warnings(test_hal_linux)
gtest_discover_tests(test_hal_linux DISCOVERY_TIMEOUT 60)

# The SPI sensor path on the host: imu_spi and the portable driver on a fake
# chip, spidev_bus on a fake spidev and lnx_watchdog on a fake watchdog
# (ioctl and write wrapped at link time).
add_executable(test_imu_spi test_imu_spi.cpp)
target_link_libraries(test_imu_spi PRIVATE sins_hal_linux GTest::gtest_main)
target_link_options(test_imu_spi PRIVATE -Wl,--wrap=ioctl -Wl,--wrap=write)
sins_cxx_warnings(test_imu_spi)
gtest_discover_tests(test_imu_spi DISCOVERY_TIMEOUT 60)

# (570 s for the guest: case 10's dronecan import takes tens of seconds
# under TCG on a loaded machine; ctest's own timeout is 600 s.)
add_test(NAME linux.vm_suite
         COMMAND bash -c "tests/vm/setup >/dev/null && SINS_VM_TIMEOUT=570 tests/vm/run tests/linux/vm_suite.sh \"$0\"" ${CMAKE_BINARY_DIR}/bin
         WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
set_tests_properties(linux.vm_suite PROPERTIES TIMEOUT 600 RUN_SERIAL TRUE)
# The SPI path (issue 15) in a boot of its own: sins-linux --spi on the
# kernel's spidev, the board emulator's chip model behind spi-sim.ko.
add_test(NAME linux.vm_spi
         COMMAND bash -c "tests/vm/setup >/dev/null && tests/vm/run tests/linux/vm_spi.sh \"$0\"" ${CMAKE_BINARY_DIR}/bin
         WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
set_tests_properties(linux.vm_spi PROPERTIES TIMEOUT 600 RUN_SERIAL TRUE)

if(EXISTS ${PROJECT_SOURCE_DIR}/docs/can/sins.dbc)
  add_test(NAME linux.sins_can_dbc
           COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/test_sins_can.py
                   ${CMAKE_BINARY_DIR}/bin/sins-can ${PROJECT_SOURCE_DIR}/docs/can/sins.dbc
                   ${PROJECT_SOURCE_DIR}/tests/data)
endif()

# Steady DRDY pulses for the VM suite and the latency bench.
add_executable(drdy_pulse drdy_pulse.c)
target_compile_definitions(drdy_pulse PRIVATE _POSIX_C_SOURCE=200809L)
sins_c_warnings(drdy_pulse)
