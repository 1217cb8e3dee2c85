# A project of a researcher's own that builds on the installed mapless: finds the package and links
# the world library. tests/package/package_test.sh configures and runs it against an install.
cmake_minimum_required(VERSION 3.22)
project(mapless_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
find_package(mapless 0.1 REQUIRED)
add_executable(walk walk.cpp)
target_link_libraries(walk PRIVATE mapless::mapless_simulator)
