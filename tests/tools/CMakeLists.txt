# What every tool does alike (issue 22, shared INTERFACES.md section 8):
# --help, --version and the README's tool table for each file of bin/; and
# no user file ever lost (a read-only folder, a directory, a full disk, the
# output naming an input, a signal mid-run).
add_test(NAME tools.every_tool
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/test_every_tool.sh ${CMAKE_BINARY_DIR}/bin ${PROJECT_SOURCE_DIR}
                 ${PROJECT_VERSION})
add_test(NAME tools.bad_outputs
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/test_bad_outputs.sh ${CMAKE_BINARY_DIR}/bin ${PROJECT_SOURCE_DIR})
set_tests_properties(tools.bad_outputs PROPERTIES TIMEOUT 900)
# The sweep (22 s) runs in make test only; make check keeps every_tool.
sins_check(tools.every_tool)
