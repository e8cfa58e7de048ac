# Simulator code shared by the apps: the double-precision model, the run outputs
# (trace.csv, summary.json), the plot-tool runner, the process supervisor.
add_library(formation_sim STATIC double_model.cpp outputs.cpp plots.cpp supervisor.cpp)
target_include_directories(formation_sim PUBLIC ${CMAKE_SOURCE_DIR}/host_sim)
target_link_libraries(formation_sim PUBLIC formation_scenario formation_world formation_host_warnings)
target_compile_definitions(formation_sim PRIVATE FORMATION_TOOLS_DIR="${CMAKE_SOURCE_DIR}/host_sim/tools")
