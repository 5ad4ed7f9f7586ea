# CAN protocol, calibration mode and store (issue 4).
add_executable(test_can test_can.cpp)
target_link_libraries(test_can PRIVATE sins_sim sins_caljson GTest::gtest_main)
target_compile_definitions(test_can PRIVATE SINS_TEST_DATA="${PROJECT_SOURCE_DIR}/tests/data")
sins_cxx_warnings(test_can)
gtest_discover_tests(test_can DISCOVERY_TIMEOUT 60 PROPERTIES LABELS check)

# Issue 14: the navigation, time and temperature frames, CONFIG.
add_executable(test_can_nav test_can_nav.cpp)
target_link_libraries(test_can_nav PRIVATE sins_sim sins_caljson GTest::gtest_main)
target_compile_definitions(test_can_nav PRIVATE SINS_TEST_DATA="${PROJECT_SOURCE_DIR}/tests/data")
sins_cxx_warnings(test_can_nav)
gtest_discover_tests(test_can_nav DISCOVERY_TIMEOUT 60 PROPERTIES LABELS check)

# Issue 21 item 4: raw capture (CMD RAW, the raw frames, the refusals).
add_executable(test_can_raw test_can_raw.cpp)
target_link_libraries(test_can_raw PRIVATE sins_sim GTest::gtest_main)
sins_cxx_warnings(test_can_raw)
gtest_discover_tests(test_can_raw DISCOVERY_TIMEOUT 60)

# Issue 21 item 4: raw capture end to end (sins-sim, sins-replay with RAW 5,
# sins-can record --log, sins-calib lsq / thermal / noise) and bad logs.
add_test(NAME can.raw_capture_calibrates_as_full_rate
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/test_raw_capture.py ${CMAKE_BINARY_DIR}/bin
                 ${PROJECT_SOURCE_DIR})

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

# Issue 12 item 4: the board's own gyro calibration from the turns between
# poses (board_gyro.scenario.json through sins-replay over CAN): axes
# within 300 urad, scales within 0.1 %; six faces alone: INCOMPLETE.
add_test(NAME can.calmode_gyro_turns
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/test_calmode_gyro.py ${CMAKE_BINARY_DIR}/bin
                 ${PROJECT_SOURCE_DIR})
sins_check(can.end_to_end_replay can.dronecan_reference_decode)
