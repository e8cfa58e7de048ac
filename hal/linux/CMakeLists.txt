# Linux adapters (host only): SocketCAN CanPort, monotonic clock, timerfd period tick.
# Host code: the strict warning set, but built with RTTI like its host consumers, so that
# UBSan's vptr check in host-sanitize finds the classes' typeinfo.
add_library(formation_hal_linux STATIC socketcan_port.cpp linux_clock.cpp)
target_include_directories(formation_hal_linux PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(formation_hal_linux PUBLIC formation_hal_api PRIVATE $<BUILD_INTERFACE:formation_warnings>)
