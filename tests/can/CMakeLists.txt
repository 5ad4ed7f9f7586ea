# CAN protocol, calibration mode and store (issue 4).
add_executable(test_can test_can.cpp)
target_link_libraries(test_can PRIVATE sins_sim sins_caljson GTest::gtest_main)
target_compile_definitions(test_can PRIVATE SINS_TEST_DATA="${PROJECT_SOURCE_DIR}/tests/data")
sins_cxx_warnings(test_can)
gtest_discover_tests(test_can DISCOVERY_TIMEOUT 60)

add_test(NAME can.end_to_end_replay
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/test_can_e2e.py ${CMAKE_BINARY_DIR}/bin
                 ${PROJECT_SOURCE_DIR}/tests/data ${PROJECT_SOURCE_DIR}/docs/can/sins.dbc)

# DroneCAN mode (issue 14): sins-replay --can-proto dronecan decoded by the
# reference implementation (PyPI dronecan, pinned: scripts/dronecan-venv.sh,
# run by make test through install-deps.sh).
set(SINS_DRONECAN_PY ${PROJECT_SOURCE_DIR}/build/dronecan-venv/bin/python CACHE FILEPATH
    "python of the venv with the pinned dronecan")
add_test(NAME can.dronecan_reference_decode
         COMMAND ${SINS_DRONECAN_PY} ${CMAKE_CURRENT_SOURCE_DIR}/test_dronecan.py ${CMAKE_BINARY_DIR}/bin
                 ${PROJECT_SOURCE_DIR}/docs/can/dsdl/sins)
