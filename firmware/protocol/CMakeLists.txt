# The CAN protocol: frame layouts and pure encode/decode functions (docs/protocol.md).
# Needs hal/include for hal::CanFrame; formation_hal_api is defined in hal/, which the
# top level configures after firmware/: target names resolve at generate time.
target_sources(formation_core PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/codec.cpp ${CMAKE_CURRENT_SOURCE_DIR}/secoc.cpp)
target_link_libraries(formation_core PUBLIC formation_hal_api)
# The UAV case's io-bus frames (aircraft sensors, control surfaces): aircraft_io.hpp.
target_sources(formation_core PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/aircraft_io.cpp)
