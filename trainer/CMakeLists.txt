# mapless_trainer: the in-process team environment and episode runner (PPO joins here).
add_library(mapless_trainer STATIC
  src/team_env.cpp
)
target_include_directories(mapless_trainer PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(mapless_trainer
  PUBLIC mapless_simulator mapless_agent
  PRIVATE mapless_warnings)
