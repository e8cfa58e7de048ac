add_library(formation_world STATIC metrics.cpp aircraft.cpp trim.cpp)
target_include_directories(formation_world PUBLIC ${CMAKE_SOURCE_DIR}/host_sim)
target_link_libraries(formation_world PUBLIC formation_host_warnings Eigen3::Eigen)
