# The board image itself on the emulated STM32F405 (issue 13; docs/board.md,
# host-sim/board-emu). They use the cross build (build/cross, made by `make
# test` before ctest) and the emulator's venv (scripts/install-deps.sh).
set(SINS_BOARD_PY ${SINS_VENV}/bin/python3)
set(SINS_BOARD_ARGS ${CMAKE_BINARY_DIR}/bin ${SINS_CROSS_BIN} ${PROJECT_SOURCE_DIR})

# The emulator's core model on tiny images, before the board image.
add_test(NAME board.core_model
         COMMAND ${SINS_BOARD_PY} ${CMAKE_CURRENT_SOURCE_DIR}/test_core.py ${PROJECT_SOURCE_DIR})
# The chip and peripheral models against the silicon (issue 21): packet 4
# decoded by the test's own code, reserved bits, NVIC pending, SPI mode and
# clock, the FLASH_CR stall.
add_test(NAME board.emu_models
         COMMAND ${SINS_BOARD_PY} ${CMAKE_CURRENT_SOURCE_DIR}/test_models.py ${PROJECT_SOURCE_DIR})
# Every register and field of the HAL and the models against ST's SVD, and
# the check shown to find a wrong address.
add_test(NAME board.svd_registers
         COMMAND ${SINS_BOARD_PY} ${CMAKE_CURRENT_SOURCE_DIR}/check_svd.py ${PROJECT_SOURCE_DIR})
add_test(NAME board.svd_check_can_fail
         COMMAND bash -c "sed 's/#define FLASH_BASE_R 0x40023C00u/#define FLASH_BASE_R 0x40023C04u/' ${PROJECT_SOURCE_DIR}/hal/mcu/stm32f4/stm32f4_regs.h > svd_probe_regs.h && ! SINS_REGS_H=svd_probe_regs.h ${SINS_BOARD_PY} ${CMAKE_CURRENT_SOURCE_DIR}/check_svd.py ${PROJECT_SOURCE_DIR}")
foreach(case replay cal_over_can cal_gyro commit_resets bus_off output_1khz sensor_faults debug_freeze clkin dronecan
             deterministic refusals upload chip_facts raw_path)
  add_test(NAME board.${case}
           COMMAND ${SINS_BOARD_PY} ${CMAKE_CURRENT_SOURCE_DIR}/test_board.py ${case} ${SINS_BOARD_ARGS})
  set_tests_properties(board.${case} PROPERTIES TIMEOUT 1500)
endforeach()
# These run two emulators at once: they take both cores of the 2-core
# machines (ctest then runs nothing beside them, e.g. the VM suite).
set_tests_properties(board.replay board.cal_over_can board.cal_gyro board.commit_resets board.sensor_faults
                     PROPERTIES PROCESSORS 2)

# The portable ICM-42688-P driver against the same chip model (host, ASan+UBSan):
# configuration, FIFO decoding, health checks, re-initialisation.
add_executable(test_icm42688_drv test_icm42688_drv.c ${PROJECT_SOURCE_DIR}/hal/drivers/icm42688/icm42688.c)
target_include_directories(test_icm42688_drv PRIVATE ${PROJECT_SOURCE_DIR}/hal/drivers ${PROJECT_SOURCE_DIR}/firmware/include)
sins_c_warnings(test_icm42688_drv)
add_test(NAME board.icm42688_driver COMMAND test_icm42688_drv)
sins_check(board.icm42688_driver)
