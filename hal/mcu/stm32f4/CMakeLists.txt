# sins-fw.elf / sins-fw.bin: the SINS board image (STM32F405/407). No libc
# start-up files and no heap: newlib is linked for memcpy/memset and the
# double maths of calibration loading only; tests/qemu checks that no
# allocator is linked. The ICM-42688-P driver is the portable one
# (hal/drivers/icm42688), which the Linux HAL can share.
add_executable(sins-fw.elf
    startup_stm32f4.c
    hal_stm32f4.c
    main_stm32f4.c
    ${PROJECT_SOURCE_DIR}/hal/drivers/icm42688/icm42688.c)
target_include_directories(sins-fw.elf PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/hal/drivers)
target_compile_definitions(sins-fw.elf PRIVATE
    SINS_FW_VERSION_MAJOR=${PROJECT_VERSION_MAJOR}
    SINS_FW_VERSION_MINOR=${PROJECT_VERSION_MINOR}
    SINS_FW_VERSION_PATCH=${PROJECT_VERSION_PATCH})
target_link_libraries(sins-fw.elf PRIVATE sins_app sins_core m)
# sqrt is newlib's correctly rounded kernel without its errno wrapper
# (nothing reads errno; the image is built with -fno-math-errno): the
# wrapper (116 B) set errno and read a library-version word, and errno
# brings newlib's 96-byte reentrancy structure into .data (issue 24). Same
# values for x >= 0; a NaN either way for x < 0.
target_link_options(sins-fw.elf PRIVATE
    -nostartfiles --specs=nano.specs
    -Wl,--defsym=sqrt=__ieee754_sqrt
    -T${CMAKE_CURRENT_SOURCE_DIR}/stm32f405.ld
    -Wl,-Map=${CMAKE_BINARY_DIR}/bin/sins-fw.map -Wl,--print-memory-usage)
set_target_properties(sins-fw.elf PROPERTIES LINK_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/stm32f405.ld)
sins_c_warnings(sins-fw.elf)
add_custom_command(TARGET sins-fw.elf POST_BUILD
    COMMAND ${CMAKE_OBJCOPY} -O binary $<TARGET_FILE:sins-fw.elf> ${CMAKE_BINARY_DIR}/bin/sins-fw.bin
    COMMENT "sins-fw.bin")
