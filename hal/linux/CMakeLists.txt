# The Linux HAL (SocketCAN, libgpiod 1.6, a store file) and sins-linux.
find_package(PkgConfig REQUIRED)
pkg_check_modules(GPIOD REQUIRED IMPORTED_TARGET libgpiod)

add_library(sins_hal_linux STATIC hal_linux.c)
target_include_directories(sins_hal_linux PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(sins_hal_linux PUBLIC _GNU_SOURCE)
target_link_libraries(sins_hal_linux PUBLIC sins_app sins_rec_source sins_csv_sink PkgConfig::GPIOD)
sins_c_warnings(sins_hal_linux)

add_executable(sins-linux sins_linux.c sins_linux_proto.c)
target_link_libraries(sins-linux PRIVATE sins_hal_linux sins_outfile sins_fdout)
sins_c_warnings(sins-linux)

