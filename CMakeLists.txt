cmake_minimum_required(VERSION 3.25)
project(sins-imu VERSION 0.1.0 LANGUAGES C)

# Layers: sins_core (firmware/, portable, every target), the HAL ports
# (hal/), the file formats, the simulation HAL and tools (host-sim/), the
# Eigen tools (calib/) and the tests (tests/). The toolchain comes from the
# preset (CMakePresets.json), never from here.

set(CMAKE_C_STANDARD 11)
set(CMAKE_C_STANDARD_REQUIRED ON)
set(CMAKE_C_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

option(SINS_SANITIZE "Build host code with ASan and UBSan" OFF)
# OFF (the demo preset): the tools only, no test configured or built.
option(SINS_TESTS "Configure the tests (tests/)" ON)

# The one Python interpreter every helper a tool runs uses (the plots, the
# clients; the board emulator runs the venv made from it): the one
# scripts/install-deps.sh provisions with its packages, Debian's own, by its
# absolute path and isolated (-I: neither PATH, PYTHONPATH, PYTHONHOME nor a
# user site can put another interpreter's modules in its place).
set(SINS_PYTHON /usr/bin/python3 CACHE FILEPATH "the interpreter scripts/install-deps.sh provisioned")

include(cmake/warnings.cmake)

if(NOT CMAKE_CROSSCOMPILING)
  enable_language(CXX)
  set(CMAKE_CXX_STANDARD 17)
  set(CMAKE_CXX_STANDARD_REQUIRED ON)
  set(CMAKE_CXX_EXTENSIONS OFF)
  if(SINS_SANITIZE)
    add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=all
                        -fno-omit-frame-pointer)
    add_link_options(-fsanitize=address,undefined)
  endif()
endif()

# IEEE double without fused multiply-add everywhere, so that calibration
# loading gives bit-identical coefficients on the host and the Cortex-M.
add_compile_options(-ffp-contract=off)
if(CMAKE_CROSSCOMPILING)
  # No errno from the maths functions on the MCU (nothing reads it): sqrtf
  # is the FPU's VSQRT.F32 inline, correctly rounded as the host's (issue
  # 24: -176 B of flash). Values are unchanged; only errno is not set.
  add_compile_options(-fno-math-errno)
endif()

add_subdirectory(firmware)
add_subdirectory(host-sim) # cross builds: only what the QEMU test image takes

if(CMAKE_CROSSCOMPILING)
  add_subdirectory(hal) # the board image (hal/CMakeLists.txt)
  # The QEMU test image: the same core on an emulated Cortex-M4, a test
  # fixture rather than a board port (tests/qemu/image/CMakeLists.txt).
  add_subdirectory(tests/qemu/image)
endif()

if(NOT CMAKE_CROSSCOMPILING)
  add_subdirectory(hal/linux)
  add_subdirectory(calib)
  add_subdirectory(host-sim/board-emu)
  if(SINS_TESTS)
    enable_testing()
    add_subdirectory(tests)
  else()
    add_subdirectory(tests/incr) # sins-coning, a tool of the demo
  endif()
endif()
