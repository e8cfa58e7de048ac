# A host program outside the formation tree: one node on SocketCAN.
#
#   cmake --install <formation>/build/host --prefix /opt/formation-host
#   cmake -S . -B build -G Ninja -DCMAKE_PREFIX_PATH=/opt/formation-host
#   cmake --build build && build/formation-example-host vcan0 --periods 300
cmake_minimum_required(VERSION 3.25)
project(formation_example_host LANGUAGES CXX)

find_package(formation 0.1 REQUIRED COMPONENTS core hal_socketcan)
find_package(CLI11 REQUIRED)  # Debian: libcli11-dev

add_executable(formation-example-host main.cpp)
target_include_directories(formation-example-host PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_options(formation-example-host PRIVATE -Wall -Wextra -Werror)
target_link_libraries(formation-example-host PRIVATE formation::core formation::hal_socketcan CLI11::CLI11)
