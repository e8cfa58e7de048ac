# The aircraft inner loop (docs/uav.md, "Autopilot"): part of formation_core.
target_sources(formation_core PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/autopilot.cpp)
