# The vehicle node application (docs/node.md): part of formation_core. It sees only the
# HAL interfaces (hal/include, via formation_hal_api linked by protocol/).
target_sources(formation_core PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/vehicle_node.cpp)
target_link_libraries(formation_core PUBLIC formation_hal_api)
