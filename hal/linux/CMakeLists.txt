# Linux adapters (host only): SocketCAN CanPort, monotonic clock, timerfd period tick.
add_library(formation_hal_linux STATIC socketcan_port.cpp linux_clock.cpp)
target_include_directories(formation_hal_linux PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(formation_hal_linux PUBLIC formation_hal_api PRIVATE formation_firmware_flags)
