# sins_core: the portable, allocation-free core. No HAL dependency except
# the application (app.c, app_cal.c), which is written against
# hal/sins_hal.h and linked with exactly one HAL implementation.

# The per-sample path: integer only, checked by scripts/check-per-sample.sh.
set(SINS_PER_SAMPLE_SOURCES
    ${CMAKE_CURRENT_SOURCE_DIR}/src/quad.c
    ${CMAKE_CURRENT_SOURCE_DIR}/src/app.c
    ${CMAKE_CURRENT_SOURCE_DIR}/src/fmt.c
    ${CMAKE_CURRENT_SOURCE_DIR}/src/fdi.c
    ${CMAKE_CURRENT_SOURCE_DIR}/include/sins/fdi.h
    ${CMAKE_CURRENT_SOURCE_DIR}/include/sins/quad.h
    ${CMAKE_CURRENT_SOURCE_DIR}/include/sins/fmt.h
    ${CMAKE_CURRENT_SOURCE_DIR}/include/sins/flags.h
    ${CMAKE_CURRENT_SOURCE_DIR}/src/canp.c
    ${CMAKE_CURRENT_SOURCE_DIR}/include/sins/canp.h
    ${CMAKE_CURRENT_SOURCE_DIR}/src/calmode.c
    ${CMAKE_CURRENT_SOURCE_DIR}/src/app_can.c
    CACHE INTERNAL "per-sample sources")

add_library(sins_core STATIC
    src/quad.c
    src/fmt.c
    src/cal.c
    src/errors.c
    src/cal_six.c
    src/fdi.c
    src/fdi_cal.c
    src/scratch.c)
# app.h (used by fmt.c) includes canp.h, which needs sins_can_frame_t.
target_include_directories(sins_core PUBLIC include ${PROJECT_SOURCE_DIR}/hal)
sins_c_warnings(sins_core)
if(NOT CMAKE_CROSSCOMPILING)
  target_link_libraries(sins_core PUBLIC m)
endif()

# The application: core + HAL header; the HAL implementation is linked by
# the executable.
add_library(sins_app STATIC src/app.c src/app_cal.c
    src/canp.c src/calmode.c src/calmode_cal.c src/app_can.c src/app_can_boot.c src/store.c
)
target_include_directories(sins_app PUBLIC include ${PROJECT_SOURCE_DIR}/hal)
target_link_libraries(sins_app PUBLIC sins_core)
sins_c_warnings(sins_app)

# The banned-token scan fails the build when the per-sample path uses
# float, double, the heap, alloca or math.h.
add_custom_command(
    OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/per-sample.ok
    COMMAND ${PROJECT_SOURCE_DIR}/scripts/check-per-sample.sh ${SINS_PER_SAMPLE_SOURCES}
    COMMAND ${CMAKE_COMMAND} -E touch ${CMAKE_CURRENT_BINARY_DIR}/per-sample.ok
    DEPENDS ${SINS_PER_SAMPLE_SOURCES} ${PROJECT_SOURCE_DIR}/scripts/check-per-sample.sh
    COMMENT "Checking the per-sample path for banned tokens")
add_custom_target(sins_per_sample_check ALL DEPENDS ${CMAKE_CURRENT_BINARY_DIR}/per-sample.ok)
add_dependencies(sins_core sins_per_sample_check)
