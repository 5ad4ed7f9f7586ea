# Warning flags: errors on every build. sins_c_warnings() applies them to a
# C target; C++ targets get the subset that C++ understands.
set(SINS_C_WARNINGS -Wall -Wextra -Werror -Wconversion -Wsign-conversion -Wdouble-promotion
    -Wshadow -Wvla -Wpedantic -Wstrict-prototypes -Wmissing-prototypes -Wundef)
set(SINS_CXX_WARNINGS -Wall -Wextra -Werror -Wshadow -Wdouble-promotion)

function(sins_c_warnings target)
  target_compile_options(${target} PRIVATE $<$<COMPILE_LANGUAGE:C>:${SINS_C_WARNINGS}>)
endfunction()

function(sins_cxx_warnings target)
  target_compile_options(${target} PRIVATE $<$<COMPILE_LANGUAGE:CXX>:${SINS_CXX_WARNINGS}>)
endfunction()
