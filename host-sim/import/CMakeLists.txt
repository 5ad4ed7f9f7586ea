# sins-import: other recordings into recording v1 (docs/import.md).
add_executable(sins-import sins_import.c)
target_compile_definitions(sins-import PRIVATE _POSIX_C_SOURCE=200809L)
target_link_libraries(sins-import PRIVATE m)
sins_c_warnings(sins-import)
