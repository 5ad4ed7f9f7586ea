# formats/: the project's files, read and written in one place; public
# headers in include/.
#   sins_rec        recording v1 reader (hand-written for speed; plain C11 +
#                   POSIX open/read/close, so it also builds for the QEMU
#                   test image against newlib)
#   sins_fdout      buffered writes to a file descriptor, the first write
#                   error kept (every target: the QEMU image's row sink)
#   sins_outfile    an output file written to a temporary and renamed on
#                   success, removed on a signal; a refused output that is
#                   an input; the tools' --help, --version, progress (host)
#   sins_rec_write  the recording v1 writer of sins-sim and sins-import (host)
#   sins_caljson    sins-cal/1 through jansson (host)
add_library(sins_rec STATIC rec.c)
target_include_directories(sins_rec PUBLIC include)
target_compile_definitions(sins_rec PUBLIC _POSIX_C_SOURCE=200809L)
target_link_libraries(sins_rec PUBLIC sins_core) # cal_g_ok: the one gravity range
sins_c_warnings(sins_rec)

add_library(sins_fdout STATIC fdout.c)
target_include_directories(sins_fdout PUBLIC include)
target_compile_definitions(sins_fdout PUBLIC _POSIX_C_SOURCE=200809L)
sins_c_warnings(sins_fdout)

if(NOT CMAKE_CROSSCOMPILING)
  # ... and what every tool does alike (sins_tool.h: --help, --version from
  # the project version, progress on a terminal)
  configure_file(sins_version.h.in ${CMAKE_CURRENT_BINARY_DIR}/gen/sins_version.h @ONLY)
  add_library(sins_outfile STATIC out_file.c sins_tool.c)
  target_include_directories(sins_outfile PUBLIC include PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/gen)
  target_compile_definitions(sins_outfile PUBLIC _POSIX_C_SOURCE=200809L)
  sins_c_warnings(sins_outfile)

  add_library(sins_rec_write STATIC rec_write.c)
  target_include_directories(sins_rec_write PUBLIC include)
  target_link_libraries(sins_rec_write PUBLIC sins_fdout sins_core) # sins_fmt_u64
  sins_c_warnings(sins_rec_write)

  add_library(sins_caljson STATIC cal_json.c)
  target_compile_definitions(sins_caljson PUBLIC _POSIX_C_SOURCE=200809L)
  target_include_directories(sins_caljson PUBLIC include)
  target_link_libraries(sins_caljson PUBLIC sins_core sins_app sins_outfile sins_fdout
                                            PkgConfig::JANSSON)
  sins_c_warnings(sins_caljson)
endif()
