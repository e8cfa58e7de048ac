# STM32G4 FDCAN register-level driver (CAN FD, hal::CanFdPort). Builds for the Cortex-M4F
# target and on the host (where the tests drive the same template against a model).
add_library(formation_hal_stm32g4 STATIC fdcan.cpp)
target_include_directories(formation_hal_stm32g4 PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(formation_hal_stm32g4 PUBLIC formation_hal_api PRIVATE formation_firmware_flags)
