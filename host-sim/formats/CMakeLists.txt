# formats/: the project's files, read and written in one place; public
# headers in include/.
#   sins_rec      recording v1 reader (hand-written for speed; plain C11 +
#                 POSIX open/read/close, so it also builds for the QEMU
#                 test image against newlib)
#   sins_caljson  sins-cal/1 through jansson (host only)
add_library(sins_rec STATIC rec.c)
target_include_directories(sins_rec PUBLIC include)
target_compile_definitions(sins_rec PUBLIC _POSIX_C_SOURCE=200809L)
sins_c_warnings(sins_rec)

if(NOT CMAKE_CROSSCOMPILING)
  add_library(sins_caljson STATIC cal_json.c)
  target_compile_definitions(sins_caljson PUBLIC _POSIX_C_SOURCE=200809L)
  target_include_directories(sins_caljson PUBLIC include)
  target_link_libraries(sins_caljson PUBLIC sins_core sins_app PkgConfig::JANSSON)
  sins_c_warnings(sins_caljson)
endif()
