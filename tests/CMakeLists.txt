# Host test suite: CppUTest (Debian's cpputest), run by ctest.
find_package(PkgConfig REQUIRED)
pkg_check_modules(CPPUTEST REQUIRED IMPORTED_TARGET cpputest)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)

# CppUTest's headers are not -Wconversion clean: include them as system headers.
add_library(formation_cpputest INTERFACE)
target_include_directories(formation_cpputest SYSTEM INTERFACE ${CPPUTEST_INCLUDE_DIRS})
target_link_libraries(formation_cpputest INTERFACE ${CPPUTEST_LINK_LIBRARIES})

# formation_add_test(NAME name SOURCES ... LIBS ... [LABELS ...])
# One executable per module; its main is tests/unit/main.cpp unless it brings its own.
function(formation_add_test)
  cmake_parse_arguments(T "" "NAME" "SOURCES;LIBS;LABELS" ${ARGN})
  add_executable(${T_NAME} ${T_SOURCES})
  target_link_libraries(${T_NAME} PRIVATE ${T_LIBS} formation_cpputest formation_warnings Eigen3::Eigen)
  target_include_directories(${T_NAME} PRIVATE ${CMAKE_SOURCE_DIR}/tests)
  add_test(NAME ${T_NAME} COMMAND ${T_NAME} -v)
  set_tests_properties(${T_NAME} PROPERTIES LABELS "unit;${T_LABELS}")
endfunction()

foreach(dir unit integration fuzz)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()

# Golden-vector generator and its host checks (the target images consume its output;
# see docs/target.md).
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/target/gen/CMakeLists.txt)
  add_subdirectory(target/gen)
endif()
