# The Linux HAL (SocketCAN, libgpiod 1.6, a store file; sensors from a
# recording or from the ICM-42688-P chips on spidev through the portable
# driver hal/drivers/icm42688, shared with the board) and sins-linux.
find_package(PkgConfig REQUIRED)
pkg_check_modules(GPIOD REQUIRED IMPORTED_TARGET libgpiod)

add_library(sins_hal_linux STATIC hal_linux.c imu_spi.c spidev_bus.c lnx_watchdog.c
            ${PROJECT_SOURCE_DIR}/hal/drivers/icm42688/icm42688.c)
target_include_directories(sins_hal_linux PUBLIC ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/hal/drivers)
target_compile_definitions(sins_hal_linux PUBLIC _GNU_SOURCE)
target_link_libraries(sins_hal_linux PUBLIC sins_app sins_rec_source sins_csv_sink PkgConfig::GPIOD)
sins_c_warnings(sins_hal_linux)

add_executable(sins-linux sins_linux.c sins_linux_proto.c lnx_rt.c)
target_link_libraries(sins-linux PRIVATE sins_hal_linux sins_outfile sins_fdout sins_rec_write)
sins_c_warnings(sins-linux)
