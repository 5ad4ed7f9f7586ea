# The MCU images (cross builds only): the STM32F4 board image and the
# mps2-an386 QEMU test image. Both build sins_core and sins_app with the
# same cross flags (cmake/cpu/cortex-m4.cmake, the cross preset).
add_subdirectory(mcu/stm32f4)
add_subdirectory(mcu/qemu)
