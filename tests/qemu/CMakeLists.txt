# The MCU image checks (issue 6): the core on an emulated Cortex-M4 against
# the host, and the budgets of the board image. They use the cross build
# (build/cross, made by `make test` before ctest).
set(SINS_CROSS_BIN ${PROJECT_SOURCE_DIR}/build/cross/bin CACHE PATH "bin dir of the cross build")

add_executable(sins-cal2txt cal2txt.c)
target_link_libraries(sins-cal2txt PRIVATE sins_caljson)
sins_c_warnings(sins-cal2txt)

add_test(NAME qemu.replay_matches_host
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/test_qemu.sh ${CMAKE_BINARY_DIR}/bin ${SINS_CROSS_BIN}
                 ${PROJECT_SOURCE_DIR})

# Budgets of the board image and the per-sample cost (scripts/mcu_budgets.sh:
# each budget is the target, with what it is made of). One test per budget,
# so that a met one stays a plain pass; a target missed this round is an
# expected failure (its XFAIL line names the figure), never a raised budget.
# like-for-like (489.1 against the float32 build's 438.0) was met before
# the merges of issue 21's inter-chip skew (its inline per-sample phase
# test), issue 23's g-sensitivity and the raw capture: missed this round
# (docs/performance.md). ram, missed after those merges (17088 B), is met
# again (16328 B: the scratch shared by the admission's steps, no third
# sins_cal_t, no newlib errno).
set(_mcu_budgets_missed flash icount-demo icount-mix like-for-like)
foreach(check heap heap-detects stack flash ram icount-demo icount-mix like-for-like)
  if(check IN_LIST _mcu_budgets_missed)
    set(_mode xfail)
  else()
    set(_mode "")
  endif()
  add_test(NAME mcu.budget_${check}
           COMMAND ${PROJECT_SOURCE_DIR}/scripts/mcu_budgets.sh ${check}
                   ${SINS_CROSS_BIN}/.. ${CMAKE_BINARY_DIR}/bin ${_mode})
  if(_mode)
    sins_expected_failure(mcu.budget_${check})
  endif()
endforeach()

# The tuned quad_run against an exact 128-bit model (host, ASan+UBSan).
# quad.c built twice into the test: as the host uses it (native 64-bit rows)
# and as a 32-bit core does (word-wise rows), both against the 128-bit model.
add_library(quad_wordwise OBJECT ${PROJECT_SOURCE_DIR}/firmware/src/quad.c)
target_include_directories(quad_wordwise PRIVATE ${PROJECT_SOURCE_DIR}/firmware/include)
target_compile_definitions(quad_wordwise PRIVATE QUAD_NATIVE_64=0 quad_run=quad_run_wordwise)
sins_c_warnings(quad_wordwise)
add_executable(test_quad_exact test_quad_exact.cpp $<TARGET_OBJECTS:quad_wordwise>)
target_link_libraries(test_quad_exact PRIVATE sins_core GTest::gtest_main)
sins_cxx_warnings(test_quad_exact)
gtest_discover_tests(test_quad_exact DISCOVERY_TIMEOUT 60)

# Issue 23: the per-sample cost of the gyro g-sensitivity compensation
# (target 40 instructions; missed this round: docs/performance.md).
add_test(NAME mcu.gsens_icount
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/gsens_icount.sh ${SINS_TESTS_BIN} ${SINS_CROSS_BIN}
                 ${PROJECT_SOURCE_DIR})
sins_expected_failure(mcu.gsens_icount)
