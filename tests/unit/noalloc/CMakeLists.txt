# No-allocation proof for the firmware core (see noalloc_test.cpp). Not a CppUTest
# binary: CppUTest's leak detector replaces operator new and malloc itself.
add_library(formation_noalloc_probe STATIC noalloc_probe.cpp)
target_link_libraries(formation_noalloc_probe PRIVATE formation_host_warnings)

add_executable(test_noalloc noalloc_test.cpp)
target_include_directories(test_noalloc PRIVATE
  ${CMAKE_SOURCE_DIR}/tests/target ${CMAKE_SOURCE_DIR}/tests/target/gen)
target_link_libraries(test_noalloc PRIVATE formation_core formation_hal_fake formation_noalloc_probe formation_host_warnings)
target_link_options(test_noalloc PRIVATE
  -Wl,--wrap=malloc,--wrap=calloc,--wrap=realloc,--wrap=free,--wrap=aligned_alloc,--wrap=posix_memalign)
# The vehicle node over the fake bus, when the simulator's node-config builder exists.
if(TARGET formation_vehicle AND TARGET formation_hal_fake AND EXISTS ${CMAKE_SOURCE_DIR}/tests/unit/node/node_harness.hpp)
  target_compile_definitions(test_noalloc PRIVATE NOALLOC_WITH_NODE=1)
  target_include_directories(test_noalloc PRIVATE ${CMAKE_SOURCE_DIR}/tests/unit)
  target_link_libraries(test_noalloc PRIVATE formation_vehicle formation_hal_fake formation_world)
endif()
add_test(NAME test_noalloc COMMAND test_noalloc)
set_tests_properties(test_noalloc PROPERTIES LABELS "unit;noalloc"
  FAIL_REGULAR_EXPRESSION "FAIL ")
