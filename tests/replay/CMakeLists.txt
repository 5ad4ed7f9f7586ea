# The contracts every host tool shares (INTERFACES.md sections 4 and 7):
# the shape of its error lines, and a write error (a full disk) that gives
# exit 2, the reason and no output file.
add_test(NAME tools.error_lines
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/test_error_lines.sh ${CMAKE_BINARY_DIR}/bin ${PROJECT_SOURCE_DIR})
add_test(NAME tools.write_errors
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/test_write_errors.sh ${CMAKE_BINARY_DIR}/bin ${PROJECT_SOURCE_DIR})
# -o /dev/null, a FIFO, a directory: written in place or refused, never
# renamed over (a temporary renamed over /dev/null replaces the node).
add_test(NAME tools.device_outputs
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/test_device_outputs.sh ${CMAKE_BINARY_DIR}/bin ${PROJECT_SOURCE_DIR})
sins_check(tools.error_lines tools.write_errors)
