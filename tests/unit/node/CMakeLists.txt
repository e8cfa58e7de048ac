# Vehicle node tests: configuration, rejection of bad frames, and closed-loop formations
# of nodes on the fake bus with unicycle plants.
formation_add_test(NAME test_node
  SOURCES ../main.cpp test_node_formation.cpp test_node_rejects.cpp test_node_config.cpp test_node_errors.cpp test_node_auth.cpp
  LIBS formation_vehicle formation_hal_fake formation_world
  LABELS node)
