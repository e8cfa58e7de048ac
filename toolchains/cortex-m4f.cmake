# Cortex-M4F: Thumb-2, DSP, single-precision FPU, hard-float ABI.
set(FORMATION_CPU cortex-m4f CACHE STRING "")
set(FORMATION_ARCH_FLAGS "-mcpu=cortex-m4 -mthumb -mfloat-abi=hard -mfpu=fpv4-sp-d16")
include(${CMAKE_CURRENT_LIST_DIR}/arm-none-eabi-common.cmake)
