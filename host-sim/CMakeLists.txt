# host-sim/: the host side of the project.
#   formats/  the project's files (recording v1, sins-cal/1), read and
#             written in one place
#   ports/    the pieces the recording-backed HALs share (simulation, Linux,
#             QEMU test image): the recording source and the CSV sink
#   hal/      the simulation HAL (sins_sim): a recording in, rows out
#   replay/   sins-replay, the firmware over the simulation HAL
#   sim/      sins-sim, simulated recordings with ground truth
#   import/   sins-import, other recordings into recording v1
#   clients/  sins-can, the host client of a board over SocketCAN
# formats/ and ports/ also build for the QEMU test image (cross builds).
if(NOT CMAKE_CROSSCOMPILING)
  find_package(PkgConfig REQUIRED)
  pkg_check_modules(JANSSON REQUIRED IMPORTED_TARGET jansson)
endif()

add_subdirectory(formats)
add_subdirectory(ports)

if(NOT CMAKE_CROSSCOMPILING)
  add_subdirectory(hal)
  add_subdirectory(replay)
  add_subdirectory(sim)
  add_subdirectory(import)
  add_subdirectory(clients)
endif()
