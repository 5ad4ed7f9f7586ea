# firmware/: the portable, allocation-free code, built unchanged for the
# host and for every MCU.
#   sins_core  the fixed-point pipeline (quad, lever arm, FDI), calibration
#              (checks, admission, six-position method), output formatting;
#              no HAL: its include path is firmware/include only.
#   sins_app   the application (per-sample step, cold path), the CAN codec,
#              calibration mode and the two-slot store, written against
#              hal/sins_hal.h; the HAL implementation is linked by the
#              executable.

# The per-sample path: integer only, checked by scripts/check-per-sample.sh.
set(SINS_PER_SAMPLE_SOURCES
    ${CMAKE_CURRENT_SOURCE_DIR}/src/quad.c
    ${CMAKE_CURRENT_SOURCE_DIR}/src/lever.c
    ${CMAKE_CURRENT_SOURCE_DIR}/src/fdi.c
    ${CMAKE_CURRENT_SOURCE_DIR}/src/therm.c
    ${CMAKE_CURRENT_SOURCE_DIR}/src/gsens.c
    ${CMAKE_CURRENT_SOURCE_DIR}/src/skew.c
    ${CMAKE_CURRENT_SOURCE_DIR}/src/fmt.c
    ${CMAKE_CURRENT_SOURCE_DIR}/src/canp.c
    ${CMAKE_CURRENT_SOURCE_DIR}/src/calmode.c
    ${CMAKE_CURRENT_SOURCE_DIR}/src/app_step.c
    ${CMAKE_CURRENT_SOURCE_DIR}/src/app_can.c
    ${CMAKE_CURRENT_SOURCE_DIR}/src/incr.c
    ${CMAKE_CURRENT_SOURCE_DIR}/src/dcan.c
    ${CMAKE_CURRENT_SOURCE_DIR}/src/app_dcan.c
    ${CMAKE_CURRENT_SOURCE_DIR}/src/upload.c
    ${CMAKE_CURRENT_SOURCE_DIR}/src/fx.h
    ${CMAKE_CURRENT_SOURCE_DIR}/include/sins/quad.h
    ${CMAKE_CURRENT_SOURCE_DIR}/include/sins/lever.h
    ${CMAKE_CURRENT_SOURCE_DIR}/include/sins/fdi.h
    ${CMAKE_CURRENT_SOURCE_DIR}/include/sins/therm.h
    ${CMAKE_CURRENT_SOURCE_DIR}/include/sins/gsens.h
    ${CMAKE_CURRENT_SOURCE_DIR}/include/sins/skew.h
    ${CMAKE_CURRENT_SOURCE_DIR}/include/sins/pipeline.h
    ${CMAKE_CURRENT_SOURCE_DIR}/include/sins/output.h
    ${CMAKE_CURRENT_SOURCE_DIR}/include/sins/fmt.h
    ${CMAKE_CURRENT_SOURCE_DIR}/include/sins/flags.h
    ${CMAKE_CURRENT_SOURCE_DIR}/include/sins/canp.h
    ${CMAKE_CURRENT_SOURCE_DIR}/include/sins/incr.h
    ${CMAKE_CURRENT_SOURCE_DIR}/include/sins/dcan.h
    ${CMAKE_CURRENT_SOURCE_DIR}/include/sins/upload.h
    CACHE INTERNAL "per-sample sources")

add_library(sins_core STATIC
    src/quad.c
    src/lever.c
    src/fdi.c
    src/fmt.c
    src/incr.c
    src/cal.c
    src/cal_six.c
    src/fdi_cal.c
    src/admit.c
    src/therm.c
    src/therm_cal.c
    src/gsens.c
    src/skew.c
    src/skew_cal.c
    src/errors.c
    src/dmath.c
    src/scratch.c)
target_include_directories(sins_core PUBLIC include)
sins_c_warnings(sins_core)
if(NOT CMAKE_CROSSCOMPILING)
  target_link_libraries(sins_core PUBLIC m)
endif()

add_library(sins_app STATIC
    src/app_step.c
    src/app_can.c
    src/app_dcan.c
    src/app_cold.c
    src/canp.c
    src/dcan.c
    src/calmode.c
    src/calmode_cal.c
    src/calmode_gyro.c
    src/store.c
    src/upload.c)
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
