# The firmware core: header-mostly, no heap, no exceptions, no floating point.
# Each module folder below adds its sources to formation_core.
add_library(formation_core STATIC)
target_include_directories(formation_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(formation_core PUBLIC formation_firmware_flags)
if(FORMATION_TARGET)
  target_compile_definitions(formation_core PUBLIC FORMATION_TARGET_BUILD=1)
endif()

foreach(dir fixed control protocol node)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
