# mapless_common: status and error policy, random numbers, shared sizes, experiment config, command lines.
add_library(mapless_common STATIC
  src/command_line.cpp
  src/config.cpp
  src/file.cpp
  src/stop_signal.cpp
)
target_include_directories(mapless_common PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)
target_link_libraries(mapless_common PUBLIC mapless_proto mapless_cli11 PRIVATE mapless_warnings)
