# The UAV case (issue 11, docs/uav.md): the aircraft model, trim and linearisation.
formation_add_test(NAME test_aircraft SOURCES ../main.cpp test_aircraft.cpp LIBS formation_world)
target_compile_definitions(test_aircraft PRIVATE
  FORMATION_AIRCRAFT_TOML="${CMAKE_SOURCE_DIR}/host_sim/scenarios/aircraft/aerosonde.toml")
find_package(tomlplusplus REQUIRED)
target_link_libraries(test_aircraft PRIVATE tomlplusplus::tomlplusplus)

# The NZSP-LQR autopilot design and its double-precision law on both plants.
formation_add_test(NAME test_autopilot_design SOURCES ../main.cpp test_autopilot_design.cpp LIBS formation_design)

# The fixed-point autopilot against the double-precision oracle.
formation_add_test(NAME test_autopilot_fixed SOURCES ../main.cpp test_autopilot_fixed.cpp LIBS formation_design formation_core)

# The five-aircraft closed loop and the UAV scenario loader.
formation_add_test(NAME test_uav_formation SOURCES ../main.cpp test_uav_formation.cpp LIBS formation_design formation_scenario)
target_compile_definitions(test_uav_formation PRIVATE FORMATION_SCENARIO_DIR="${CMAKE_SOURCE_DIR}/host_sim/scenarios")

# The aircraft io-bus frames (firmware/protocol/aircraft_io.hpp).
formation_add_test(NAME test_aircraft_io SOURCES ../main.cpp test_aircraft_io.cpp LIBS formation_core)

# The UAV case over CAN: nodes + autopilot actuators on in-memory buses vs formation-uav.
formation_add_test(NAME test_uav_link SOURCES ../main.cpp test_uav_link.cpp LIBS formation_uav)

# The batch runner's aircraft path against formation-uav (--over-can and single process).
formation_add_test(NAME test_uav_batch SOURCES ../main.cpp test_uav_batch.cpp LIBS formation_uav_batch)
target_compile_definitions(test_uav_batch PRIVATE FORMATION_SCENARIO_DIR="${CMAKE_SOURCE_DIR}/host_sim/scenarios")
