# Simulation HAL, recording reader and the host tools around them.
find_package(PkgConfig REQUIRED)
pkg_check_modules(JANSSON REQUIRED IMPORTED_TARGET jansson)

# Recording v1 reader (hand-written: it must be fast), also used by the Linux HAL.
add_library(sins_rec STATIC rec.c)
target_include_directories(sins_rec PUBLIC include)
sins_c_warnings(sins_rec)
target_compile_definitions(sins_rec PUBLIC _POSIX_C_SOURCE=200809L)

# sins-cal/1 through jansson.
add_library(sins_caljson STATIC cal_json.c)
target_compile_definitions(sins_caljson PUBLIC _POSIX_C_SOURCE=200809L)
target_include_directories(sins_caljson PUBLIC include)
target_link_libraries(sins_caljson PUBLIC sins_core sins_app PkgConfig::JANSSON)
sins_c_warnings(sins_caljson)

# The simulation HAL: the one HAL implementation of the host tools.
add_library(sins_sim STATIC hal_sim.c)
target_compile_definitions(sins_sim PUBLIC _POSIX_C_SOURCE=200809L)
target_include_directories(sins_sim PUBLIC include)
target_link_libraries(sins_sim PUBLIC sins_app sins_rec)
sins_c_warnings(sins_sim)

add_executable(sins-replay sins_replay.c)
target_link_libraries(sins-replay PRIVATE sins_sim sins_caljson)
sins_c_warnings(sins-replay)
add_subdirectory(sim)
add_subdirectory(import)
