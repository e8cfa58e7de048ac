# Scenario loader, shipped scenarios, the double model, output writers, the supervisor.
formation_add_test(NAME test_scenario
  SOURCES ../main.cpp test_scenario_load.cpp test_scenario_errors.cpp test_shipped.cpp test_outputs.cpp test_security.cpp
  LIBS formation_scenario formation_sim)
target_compile_definitions(test_scenario PRIVATE
  FORMATION_SCENARIO_DIR="${CMAKE_SOURCE_DIR}/host_sim/scenarios")

formation_add_test(NAME test_supervisor SOURCES ../main.cpp test_supervisor.cpp LIBS formation_sim)

formation_add_test(NAME test_demo_launcher SOURCES ../main.cpp test_demo_launcher.cpp LIBS formation_sim)
target_compile_definitions(test_demo_launcher PRIVATE FORMATION_DEMO_BIN="$<TARGET_FILE:formation-demo>")
add_dependencies(test_demo_launcher formation-demo)
