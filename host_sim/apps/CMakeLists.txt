# Simulator applications (docs/simulator.md).
add_executable(formation-model formation_model.cpp)
target_link_libraries(formation-model PRIVATE formation_sim CLI11::CLI11)
