# STM32F405/407 bxCAN register-level driver. Builds for the Cortex-M4F target and on the
# host (where the tests drive the same template against a register model).
add_library(formation_hal_stm32f4 STATIC bxcan.cpp)
target_include_directories(formation_hal_stm32f4 PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(formation_hal_stm32f4 PUBLIC formation_hal_api PRIVATE formation_firmware_flags)
