# sins-qemu.elf: the core and application on QEMU's mps2-an386 (Cortex-M4)
# with the semihosting HAL, built by the cross preset (the top-level
# CMakeLists.txt adds this directory in cross builds only). A test fixture,
# not a board port: newlib + rdimon (stdio, heap) are allowed here, never
# in sins-fw.elf. The recording source and the CSV sink are the shared ones
# (host-sim/ports/, over host-sim/formats/), built for the target.
add_executable(sins-qemu.elf
    startup_qemu.c
    main_qemu.c
    hal_qemu.c
    ${PROJECT_SOURCE_DIR}/tests/qemu/step_f32.c)
target_include_directories(sins-qemu.elf PRIVATE
    ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/hal/mcu/common ${PROJECT_SOURCE_DIR}/tests/qemu)
target_compile_definitions(sins-qemu.elf PRIVATE _POSIX_C_SOURCE=200809L)
target_link_libraries(sins-qemu.elf PRIVATE sins_app sins_core sins_rec_source sins_csv_sink m)
target_link_options(sins-qemu.elf PRIVATE
    -nostartfiles --specs=rdimon.specs
    -T${CMAKE_CURRENT_SOURCE_DIR}/mps2_an386.ld
    -Wl,-Map=${CMAKE_BINARY_DIR}/bin/sins-qemu.map)
set_target_properties(sins-qemu.elf PROPERTIES LINK_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/mps2_an386.ld)
sins_c_warnings(sins-qemu.elf)
# The float32 comparison path gets the per-sample path's flags (hal/CMakeLists.txt).
set_source_files_properties(${PROJECT_SOURCE_DIR}/tests/qemu/step_f32.c PROPERTIES COMPILE_OPTIONS "-O2")
