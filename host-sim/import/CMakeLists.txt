# sins-import: other recordings into recording v1 (docs/import.md), through
# the one recording writer.
add_executable(sins-import sins_import.c)
target_compile_definitions(sins-import PRIVATE _POSIX_C_SOURCE=200809L)
target_include_directories(sins-import PRIVATE ${PROJECT_SOURCE_DIR}/firmware/include) # sins/cal.h: pi
target_link_libraries(sins-import PRIVATE sins_rec_write sins_outfile m)
sins_c_warnings(sins-import)
