# sins-fw.elf / sins-fw.bin: the SINS board image (STM32F405/407). No libc
# start-up files and no heap: newlib is linked for memcpy/memset and the
# double maths of calibration loading only; tests/qemu checks that no
# allocator is linked.
add_executable(sins-fw.elf
    startup_stm32f4.c
    hal_stm32f4.c
    main_stm32f4.c)
target_include_directories(sins-fw.elf PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(sins-fw.elf PRIVATE sins_app sins_core m)
target_link_options(sins-fw.elf PRIVATE
    -nostartfiles --specs=nano.specs
    -T${CMAKE_CURRENT_SOURCE_DIR}/stm32f405.ld
    -Wl,-Map=${CMAKE_BINARY_DIR}/bin/sins-fw.map -Wl,--print-memory-usage
    # Keep the HAL's store and CAN operations in the image (and in its flash
    # figure) until the CAN protocol and persistence modules call them.
    -Wl,--undefined=hal_nvm_erase -Wl,--undefined=hal_nvm_write
    -Wl,--undefined=hal_can_send -Wl,--undefined=hal_can_recv
    -Wl,--undefined=hal_gpio_write)
set_target_properties(sins-fw.elf PROPERTIES LINK_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/stm32f405.ld)
sins_c_warnings(sins-fw.elf)
add_custom_command(TARGET sins-fw.elf POST_BUILD
    COMMAND ${CMAKE_OBJCOPY} -O binary -R .text_cold $<TARGET_FILE:sins-fw.elf> ${CMAKE_BINARY_DIR}/bin/sins-fw.bin
    COMMAND ${CMAKE_OBJCOPY} -O binary -j .text_cold $<TARGET_FILE:sins-fw.elf> ${CMAKE_BINARY_DIR}/bin/sins-fw-s4.bin
    COMMENT "sins-fw.bin")
