# package.absent_component: a cross package has no SocketCAN port; asking for it must
# fail at find_package with the reason (the test matches the message).
cmake_minimum_required(VERSION 3.25)
project(formation_absent_component LANGUAGES CXX)
find_package(formation 0.1 REQUIRED COMPONENTS core hal_socketcan)
