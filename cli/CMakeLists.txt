# The `mapless` command-line tool: subcommands in a library, a thin main.
add_library(mapless_cli STATIC
  eval_command.cpp
  launch_command.cpp
  bench_command.cpp
  bench_targets_command.cpp
  bench_world_command.cpp
  json_file.cpp
  map_info_command.cpp
  export_command.cpp
  export_scans_command.cpp
  generate_maps_command.cpp
  replay_command.cpp
  optimum_command.cpp
  process_util.cpp
  render_command.cpp
  train_command.cpp
  train_openings_command.cpp
)
target_include_directories(mapless_cli PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(mapless_cli PUBLIC mapless_trainer mapless_view nlohmann_json::nlohmann_json PRIVATE mapless_warnings)

add_executable(mapless main.cpp)
target_link_libraries(mapless PRIVATE mapless_cli mapless_warnings)
