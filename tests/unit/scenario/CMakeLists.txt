# Scenario loader, shipped scenarios, the double model, output writers, the supervisor.
formation_add_test(NAME test_scenario
  SOURCES ../main.cpp test_scenario_load.cpp test_scenario_errors.cpp test_shipped.cpp test_outputs.cpp
  LIBS formation_scenario formation_sim)
target_compile_definitions(test_scenario PRIVATE
  FORMATION_SCENARIO_DIR="${CMAKE_SOURCE_DIR}/host_sim/scenarios")
