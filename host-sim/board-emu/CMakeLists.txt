# sins-board-emu (shared INTERFACES.md section 7): the board image on emulated
# STM32F405 peripherals. The emulator is Python (sins_board_emu/, Unicorn from
# PyPI in the venv build/venv that scripts/install-deps.sh makes); this
# directory builds its C helper and puts the launcher beside the other host
# tools in build/host/bin.
add_executable(sins-cal2store cal2store.c)
target_link_libraries(sins-cal2store PRIVATE sins_caljson sins_sim sins_outfile sins_fdout)
sins_c_warnings(sins-cal2store)

set(SINS_VENV ${PROJECT_SOURCE_DIR}/build/venv CACHE PATH "Python venv of the board emulator")
configure_file(sins-board-emu.in ${CMAKE_BINARY_DIR}/bin/sins-board-emu @ONLY
               FILE_PERMISSIONS OWNER_READ OWNER_WRITE OWNER_EXECUTE GROUP_READ GROUP_EXECUTE
                                WORLD_READ WORLD_EXECUTE)
