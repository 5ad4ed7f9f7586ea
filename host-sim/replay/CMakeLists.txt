# sins-replay: the unchanged firmware application over the simulation HAL.
add_executable(sins-replay sins_replay.c)
target_link_libraries(sins-replay PRIVATE sins_sim sins_caljson sins_outfile)
sins_c_warnings(sins-replay)
