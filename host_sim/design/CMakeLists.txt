# Host-side gain design: physical (double) parameters -> fixed-point configuration,
# and the single-process closed-loop check of a design (formation-single, unit tests).
add_library(formation_design STATIC design.cpp single_process.cpp autopilot_design.cpp uav_formation.cpp)
target_include_directories(formation_design PUBLIC ${CMAKE_SOURCE_DIR}/host_sim)
target_link_libraries(formation_design PUBLIC formation_core formation_world formation_scenario formation_host_warnings Eigen3::Eigen)
