# Simulator code shared by the apps: the double-precision model, the run outputs
# (trace.csv, summary.json), the plot-tool runner, the process supervisor.
add_library(formation_sim STATIC double_model.cpp outputs.cpp plots.cpp supervisor.cpp)
target_include_directories(formation_sim PUBLIC ${CMAKE_SOURCE_DIR}/host_sim)
target_link_libraries(formation_sim PUBLIC formation_scenario formation_world formation_host_warnings)
target_compile_definitions(formation_sim PRIVATE FORMATION_TOOLS_DIR="${CMAKE_SOURCE_DIR}/host_sim/tools")

# The accuracy benchmark (formation-accuracy): the node's discrete laws and timing in
# double precision (sim::DiscreteModel), compared with a fixed-point batch run. Separate
# libraries so that formation_sim keeps its dependencies (the model needs the design and
# the node configuration builder, the comparison the batch runner).
add_library(formation_discrete_model STATIC discrete_model.cpp)
target_include_directories(formation_discrete_model PUBLIC ${CMAKE_SOURCE_DIR}/host_sim)
target_link_libraries(formation_discrete_model PUBLIC formation_vehicle formation_design formation_scenario formation_world
  formation_host_warnings)
add_library(formation_accuracy STATIC accuracy.cpp)
target_include_directories(formation_accuracy PUBLIC ${CMAKE_SOURCE_DIR}/host_sim)
target_link_libraries(formation_accuracy PUBLIC formation_discrete_model formation_batch formation_sim formation_host_warnings)
