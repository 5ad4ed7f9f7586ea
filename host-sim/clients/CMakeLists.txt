# sins-can: the host client of a board over SocketCAN (Debian's python3-can),
# installed as bin/sins-can with the DBC path baked in.
set(SINS_DBC ${PROJECT_SOURCE_DIR}/docs/can/sins.dbc)
set(SINS_CAL2STORE ${CMAKE_BINARY_DIR}/bin/sins-cal2store) # the upload image (host-sim/board-emu)
# sins-can record's native units: the firmware's own, from the driver header
# (shared/INTERFACES.md section 8); ICM_FS_COUNTS for both where the header
# has one full scale.
file(READ ${PROJECT_SOURCE_DIR}/hal/drivers/icm42688/icm42688.h SINS_ICM_H)
foreach(k ACCEL_LSB_PER_G GYRO_LSB_PER_DPS ACCEL_FS_COUNTS GYRO_FS_COUNTS FS_COUNTS)
    if(SINS_ICM_H MATCHES "#define ICM_${k} ([0-9.]+)")
        set(SINS_ICM_${k} ${CMAKE_MATCH_1})
    endif()
endforeach()
foreach(k ACCEL_FS_COUNTS GYRO_FS_COUNTS)
    if(NOT DEFINED SINS_ICM_${k})
        set(SINS_ICM_${k} ${SINS_ICM_FS_COUNTS})
    endif()
endforeach()
if(NOT SINS_ICM_ACCEL_LSB_PER_G OR NOT SINS_ICM_GYRO_LSB_PER_DPS OR NOT SINS_ICM_ACCEL_FS_COUNTS OR NOT SINS_ICM_GYRO_FS_COUNTS)
    message(FATAL_ERROR "icm42688.h: the native units (ICM_ACCEL_LSB_PER_G, ...) not found")
endif()
configure_file(sins_can.py ${CMAKE_BINARY_DIR}/bin/sins-can @ONLY
               FILE_PERMISSIONS OWNER_READ OWNER_WRITE OWNER_EXECUTE GROUP_READ GROUP_EXECUTE
                                WORLD_READ WORLD_EXECUTE)
