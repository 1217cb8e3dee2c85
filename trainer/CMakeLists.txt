# mapless_trainer: the in-process team environment, the episode runner and the PPO learner.
add_library(mapless_trainer STATIC
  src/checkpoint.cpp
  src/evaluate.cpp
  src/frontier.cpp
  src/onnx_export.cpp
  src/opening_trainer.cpp
  src/openings_policy.cpp
  src/optimal.cpp
  src/ppo.cpp
  src/worker_pool.cpp
  src/render.cpp
  src/tensorboard.cpp
  src/team_env.cpp
  src/trainer.cpp
)
target_include_directories(mapless_trainer PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)
target_link_libraries(mapless_trainer
  PUBLIC mapless_simulator mapless_agent nlohmann_json::nlohmann_json
  PRIVATE mapless_warnings PNG::PNG mapless_onnx_proto)

# trainer/main.cpp (mapless-trainer) is built in dds/CMakeLists.txt, after the DDS shell.
