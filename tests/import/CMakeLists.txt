# sins-import tests: every shared data set imports and reads back through rec.h.

add_executable(rec_probe rec_probe.c)
target_link_libraries(rec_probe PRIVATE sins_rec)
sins_c_warnings(rec_probe)

add_test(NAME import.shared_data_and_errors
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/test_import.sh ${CMAKE_BINARY_DIR}/bin ${SINS_REAL_DATA})
# exit 77: the shared data directory is not on this machine
sins_check(import.shared_data_and_errors)
