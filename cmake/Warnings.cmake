# One strict warning set for firmware/, hal/ and tests/ (style.md rule 5).
add_library(formation_warnings INTERFACE)
target_compile_options(formation_warnings INTERFACE
  -Wall -Wextra -Wpedantic -Wconversion -Wsign-conversion -Wshadow
  -Wdouble-promotion -Wcast-align -Wcast-qual -Wnull-dereference
  -Wold-style-cast -Wnon-virtual-dtor -Woverloaded-virtual -Wimplicit-fallthrough
  -Wmissing-declarations -Wundef -Werror)

# Firmware code generation rules: no exceptions, no RTTI, on host and target alike,
# so the host-tested object code follows the same language subset as the MCU build.
add_library(formation_firmware_flags INTERFACE)
target_compile_options(formation_firmware_flags INTERFACE
  $<$<COMPILE_LANGUAGE:CXX>:-fno-exceptions -fno-rtti -fno-threadsafe-statics>)
# The project's -Werror set is for its own code: not exported with the installed package
# (BUILD_INTERFACE; cmake/FormationPackage.cmake exports formation::firmware_flags), and
# not applied when the tree is another project's subdirectory (a consumer's compiler or
# warning policy must not break the build of the core).
if(PROJECT_IS_TOP_LEVEL)
  target_link_libraries(formation_firmware_flags INTERFACE $<BUILD_INTERFACE:formation_warnings>)
endif()

# Host tools: modern C++ with Debian libraries; strict but without -Wconversion,
# which third-party headers (Eigen, toml++) do not satisfy.
add_library(formation_host_warnings INTERFACE)
target_compile_options(formation_host_warnings INTERFACE -Wall -Wextra -Wshadow -Werror)
