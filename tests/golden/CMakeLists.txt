# Golden replays (tests/golden/README.md): byte-for-byte checks of sins-sim
# and sins-replay against committed outputs; regenerate with scripts/regen-golden.sh.
add_test(NAME golden.replays COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/check_golden.sh ${CMAKE_BINARY_DIR}/bin
                                     ${CMAKE_CURRENT_SOURCE_DIR})
add_test(NAME golden.check_can_fail COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/selftest.sh ${CMAKE_BINARY_DIR}/bin
                                            ${CMAKE_CURRENT_SOURCE_DIR})
sins_check(golden.replays golden.check_can_fail)
