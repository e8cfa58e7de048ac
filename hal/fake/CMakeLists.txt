# In-memory multi-port CAN bus with seeded fault injection (header-only, no heap).
add_library(formation_hal_fake INTERFACE)
target_include_directories(formation_hal_fake INTERFACE $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(formation_hal_fake INTERFACE formation_hal_api)
