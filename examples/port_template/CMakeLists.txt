# PORT TEMPLATE (docs/porting.md): the four HAL classes a new board implements and the
# composition root, as a library against the installed package. Copy the folder, fill
# the TODOs, add the board's start-up, linker script and main (examples/firmware shows
# one), then run the conformance checks on the hardware.
cmake_minimum_required(VERSION 3.25)
project(formation_port_template LANGUAGES CXX)

find_package(formation 0.1 REQUIRED COMPONENTS core hal_conformance)

add_library(myboard_port STATIC port.cpp app.cpp)
target_include_directories(myboard_port PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_options(myboard_port PRIVATE -Wall -Wextra -Wconversion -Werror)
target_link_libraries(myboard_port PUBLIC formation::core formation::hal_conformance)
