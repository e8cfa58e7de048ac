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
target_link_libraries(formation_firmware_flags INTERFACE formation_warnings)

# Host tools: modern C++ with Debian libraries; strict but without -Wconversion,
# which third-party headers (Eigen, toml++) do not satisfy.
add_library(formation_host_warnings INTERFACE)
target_compile_options(formation_host_warnings INTERFACE -Wall -Wextra -Wshadow -Werror)
