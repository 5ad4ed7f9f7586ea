# The Linux HAL (SocketCAN, libgpiod 1.6, a store file) and sins-linux.
find_package(PkgConfig REQUIRED)
pkg_check_modules(GPIOD REQUIRED IMPORTED_TARGET libgpiod)

add_library(sins_hal_linux STATIC hal_linux.c)
target_include_directories(sins_hal_linux PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(sins_hal_linux PUBLIC _GNU_SOURCE)
target_link_libraries(sins_hal_linux PUBLIC sins_app sins_rec PkgConfig::GPIOD)
sins_c_warnings(sins_hal_linux)

add_executable(sins-linux sins_linux.c sins_linux_proto.c)
target_link_libraries(sins-linux PRIVATE sins_hal_linux)
sins_c_warnings(sins-linux)

# sins-can: the host client (Debian's python3-can), with the DBC path baked in.
set(SINS_DBC ${PROJECT_SOURCE_DIR}/docs/can/sins.dbc)
configure_file(sins_can.py ${CMAKE_BINARY_DIR}/bin/sins-can @ONLY
               FILE_PERMISSIONS OWNER_READ OWNER_WRITE OWNER_EXECUTE GROUP_READ GROUP_EXECUTE
                                WORLD_READ WORLD_EXECUTE)
