# The board image (cross builds only): the STM32F4 port. It and the
# mps2-an386 QEMU test image (tests/qemu/image/) build sins_core and
# sins_app with the same cross flags (cmake/cpu/cortex-m4.cmake, the cross
# preset).
add_subdirectory(mcu/stm32f4)

# The per-sample path is optimised for speed on the MCU (-O2 after the
# preset's -Os; docs/performance.md); everything else stays -Os. Both
# images link the same sins_core / sins_app objects, so they share flags.
set_source_files_properties(
    ${PROJECT_SOURCE_DIR}/firmware/src/quad.c ${PROJECT_SOURCE_DIR}/firmware/src/app_step.c
    DIRECTORY ${PROJECT_SOURCE_DIR}/firmware
    PROPERTIES COMPILE_OPTIONS "-O2")
