# The paper's control laws (docs/control.md): part of formation_core.
target_sources(formation_core PRIVATE
  ${CMAKE_CURRENT_SOURCE_DIR}/reference.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/slot.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/flatness.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/vehicle_controller.cpp)
