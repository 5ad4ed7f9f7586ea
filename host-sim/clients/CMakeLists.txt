# sins-can: the host client of a board over SocketCAN (Debian's python3-can),
# installed as bin/sins-can with the DBC path baked in.
set(SINS_DBC ${PROJECT_SOURCE_DIR}/docs/can/sins.dbc)
set(SINS_CAL2STORE ${CMAKE_BINARY_DIR}/bin/sins-cal2store) # the upload image (host-sim/board-emu)
configure_file(sins_can.py ${CMAKE_BINARY_DIR}/bin/sins-can @ONLY
               FILE_PERMISSIONS OWNER_READ OWNER_WRITE OWNER_EXECUTE GROUP_READ GROUP_EXECUTE
                                WORLD_READ WORLD_EXECUTE)
