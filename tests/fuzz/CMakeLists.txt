# libFuzzer targets of the readers: a separate configure with clang (the
# main build uses gcc), driven by run.sh. Not part of the main tree.
cmake_minimum_required(VERSION 3.25)
project(sins_fuzz C)
set(CMAKE_C_STANDARD 11)
set(CMAKE_C_STANDARD_REQUIRED ON)
find_package(PkgConfig REQUIRED)
pkg_check_modules(JANSSON REQUIRED IMPORTED_TARGET jansson)

set(ROOT ${CMAKE_CURRENT_SOURCE_DIR}/../..)
set(FUZZ_FLAGS -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer
    -g -O1 -ffp-contract=off)
add_compile_options(${FUZZ_FLAGS} -Wall -Wextra -Werror)
add_compile_definitions(_GNU_SOURCE)
include_directories(${ROOT}/host-sim/formats/include ${ROOT}/firmware/include ${ROOT}/hal)

# the whole core: the admission and the per-sample pipeline it builds
file(GLOB SINS_CORE_SRC ${ROOT}/firmware/src/quad.c ${ROOT}/firmware/src/lever.c ${ROOT}/firmware/src/fdi.c
     ${ROOT}/firmware/src/cal.c ${ROOT}/firmware/src/cal_six.c
     ${ROOT}/firmware/src/fdi_cal.c ${ROOT}/firmware/src/admit.c ${ROOT}/firmware/src/errors.c
     ${ROOT}/firmware/src/scratch.c ${ROOT}/firmware/src/dmath.c ${ROOT}/firmware/src/therm.c ${ROOT}/firmware/src/therm_cal.c
     ${ROOT}/firmware/src/gsens.c ${ROOT}/firmware/src/skew.c ${ROOT}/firmware/src/skew_cal.c)
# the recording reader takes the gravity range from the core (cal_g_ok)
add_executable(fuzz_rec fuzz_rec.c ${ROOT}/host-sim/formats/rec.c ${SINS_CORE_SRC})
target_link_libraries(fuzz_rec PRIVATE m)
target_link_options(fuzz_rec PRIVATE -fsanitize=fuzzer,address,undefined)

# sins_tool.c (--help, --version) wants the generated sins_version.h
set(PROJECT_VERSION fuzz)
configure_file(${ROOT}/host-sim/formats/sins_version.h.in ${CMAKE_CURRENT_BINARY_DIR}/gen/sins_version.h @ONLY)
include_directories(${CMAKE_CURRENT_BINARY_DIR}/gen)
set(SINS_OUT_SRC ${ROOT}/host-sim/formats/fdout.c ${ROOT}/host-sim/formats/out_file.c
    ${ROOT}/host-sim/formats/sins_tool.c)
add_executable(fuzz_cal fuzz_cal.c ${ROOT}/host-sim/formats/cal_json.c ${SINS_OUT_SRC} ${SINS_CORE_SRC})
target_link_libraries(fuzz_cal PRIVATE PkgConfig::JANSSON m)
target_link_options(fuzz_cal PRIVATE -fsanitize=fuzzer,address,undefined)

add_executable(fuzz_import fuzz_import.c ${ROOT}/host-sim/formats/rec_write.c ${ROOT}/firmware/src/fmt.c ${SINS_OUT_SRC})
target_link_libraries(fuzz_import PRIVATE m)
target_link_options(fuzz_import PRIVATE -fsanitize=fuzzer,address,undefined)
