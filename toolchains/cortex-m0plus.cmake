# Cortex-M0+: ARMv6-M, no FPU, no hardware divide; floating point would be soft-float calls.
set(FORMATION_CPU cortex-m0plus CACHE STRING "")
set(FORMATION_ARCH_FLAGS "-mcpu=cortex-m0plus -mthumb -mfloat-abi=soft")
include(${CMAKE_CURRENT_LIST_DIR}/arm-none-eabi-common.cmake)
