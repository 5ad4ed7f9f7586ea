# ports/: the pieces of a HAL that the recording-backed HALs share (the
# simulation HAL, the Linux HAL, the QEMU test image); public headers in
# include/. Plain C11 + POSIX: every target builds them.
#   sins_rec_source  sensors and board information from a recording v1
#   sins_csv_sink    output rows (sins_fmt_row) to a file descriptor, the
#                    first write error kept
add_library(sins_rec_source STATIC rec_source.c)
target_include_directories(sins_rec_source PUBLIC include ${PROJECT_SOURCE_DIR}/hal)
target_link_libraries(sins_rec_source PUBLIC sins_rec sins_core)
sins_c_warnings(sins_rec_source)

add_library(sins_csv_sink STATIC csv_sink.c)
target_include_directories(sins_csv_sink PUBLIC include)
target_link_libraries(sins_csv_sink PUBLIC sins_fdout sins_core)
sins_c_warnings(sins_csv_sink)
