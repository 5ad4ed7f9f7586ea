# Cortex-M4F (STM32F4): the CPU flags of every board and emulator image.
set(SINS_CPU_FLAGS -mcpu=cortex-m4 -mthumb -mfloat-abi=hard -mfpu=fpv4-sp-d16)
string(REPLACE ";" " " _sins_cpu "${SINS_CPU_FLAGS}")
set(CMAKE_C_FLAGS_INIT "${_sins_cpu} -ffunction-sections -fdata-sections -fstack-usage -fcallgraph-info=su")
set(CMAKE_ASM_FLAGS_INIT "${_sins_cpu}")
set(CMAKE_EXE_LINKER_FLAGS_INIT "${_sins_cpu} -Wl,--gc-sections")
