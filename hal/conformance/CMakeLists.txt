# HAL conformance checks (header-only, target-safe): the CanPort and PeriodTick contracts
# as functions a port runs on its hardware, in QEMU or on the host (docs/porting.md).
add_library(formation_hal_conformance INTERFACE)
target_include_directories(formation_hal_conformance INTERFACE $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(formation_hal_conformance INTERFACE formation_hal_api)
