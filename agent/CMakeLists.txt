# mapless_agent: the exploration module (zones, trajectories, state) and the policies that act on it.
add_library(mapless_agent STATIC
  src/comm_module.cpp
  src/exploration_module.cpp
  src/opening_action.cpp
  src/opening_scorer.cpp
  src/openings_explorer.cpp
  src/policy_file.cpp
  src/ros2_bridge.cpp
  src/seen_memory.cpp
  src/trajectory.cpp
  src/zones.cpp
)
target_include_directories(mapless_agent PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)
find_package(Eigen3 REQUIRED NO_MODULE)
target_link_libraries(mapless_agent PUBLIC mapless_common Eigen3::Eigen PRIVATE mapless_warnings)

# agent/main.cpp (mapless-agent) is built in dds/CMakeLists.txt, after the DDS shell.
