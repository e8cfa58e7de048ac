# The live bus view of formation-monitor (fleet_view.hpp): the project's protocol
# decoders folded into one row per vehicle; a candump log reader.
add_library(formation_monitor STATIC fleet_view.cpp)
target_include_directories(formation_monitor PUBLIC ${CMAKE_SOURCE_DIR}/host_sim)
target_link_libraries(formation_monitor PUBLIC formation_core formation_host_warnings)
