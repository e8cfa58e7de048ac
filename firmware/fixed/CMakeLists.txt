target_sources(formation_core PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/fixed_math.cpp)
