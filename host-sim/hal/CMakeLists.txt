# The simulation HAL (sins_sim): the one HAL implementation of the host
# tools; a recording v1 in (the shared recording source), output rows (the
# shared CSV sink) and CAN logs out, NVM in memory.
add_library(sins_sim STATIC hal_sim.c)
target_compile_definitions(sins_sim PUBLIC _POSIX_C_SOURCE=200809L)
target_include_directories(sins_sim PUBLIC include)
target_link_libraries(sins_sim PUBLIC sins_app sins_rec_source sins_csv_sink sins_fdout)
sins_c_warnings(sins_sim)
