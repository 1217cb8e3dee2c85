# mapless_simulator: maps, the grid world, the laser and the rewards. No middleware here.
add_library(mapless_simulator STATIC
  src/building.cpp
  src/grid_map.cpp
  src/map_model.cpp
  src/reward.cpp
  src/world.cpp
)
target_include_directories(mapless_simulator PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)
target_link_libraries(mapless_simulator
  PUBLIC mapless_common
  PRIVATE mapless_warnings PkgConfig::YAMLCPP PNG::PNG)

# simulator/main.cpp (mapless-sim) is built in dds/CMakeLists.txt, after the DDS shell.
