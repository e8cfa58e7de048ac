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
# BUILD_INTERFACE: the project's -Werror set is for its own code, not for a consumer of
# the installed package (cmake/FormationPackage.cmake exports formation::firmware_flags).
target_link_libraries(formation_firmware_flags INTERFACE $<BUILD_INTERFACE:formation_warnings>)

# Host tools: modern C++ with Debian libraries; strict but without -Wconversion,
# which third-party headers (Eigen, toml++) do not satisfy.
add_library(formation_host_warnings INTERFACE)
target_compile_options(formation_host_warnings INTERFACE -Wall -Wextra -Wshadow -Werror)
