# The vehicle process's host-side parts (docs/node.md): node configuration from a
# scenario, and the CAN-backed sensor / actuator / SYNC tick adapters of the simulator.
add_library(formation_vehicle STATIC node_config_builder.cpp can_io.cpp)
target_include_directories(formation_vehicle PUBLIC ${CMAKE_SOURCE_DIR}/host_sim)
target_link_libraries(formation_vehicle PUBLIC formation_design formation_scenario formation_core
  formation_hal_linux formation_host_warnings)
