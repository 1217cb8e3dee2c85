find_package(GTest REQUIRED)
include(GoogleTest)

# A multi-process test script run as SCRIPT BIN SRC [ARGS...] in a DDS domain of its own
# (MAPLESS_TEST_DOMAIN), label dds, passing when its output matches PASS within TIMEOUT seconds.
function(mapless_script_test name script domain timeout pass)
  add_test(NAME ${name} COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/${script} ${CMAKE_BINARY_DIR}/bin ${PROJECT_SOURCE_DIR} ${ARGN})
  set_tests_properties(${name} PROPERTIES LABELS dds ENVIRONMENT MAPLESS_TEST_DOMAIN=${domain} TIMEOUT ${timeout}
    PASS_REGULAR_EXPRESSION "${pass}")
endfunction()

# The agent's own unit tests: all that an inference-only build (MAPLESS_AGENT_ONLY) has, and what
# the aarch64 cross build runs under qemu-aarch64-static (CMAKE_CROSSCOMPILING_EMULATOR).
add_executable(mapless_agent_tests
  unit/command_line_test.cpp
  unit/exploration_module_test.cpp
  unit/gru_test.cpp
  unit/latency_test.cpp
  unit/policy_file_test.cpp
  unit/rng_test.cpp
  unit/ros2_bridge_test.cpp
  unit/seen_memory_test.cpp
  unit/trajectory_test.cpp
  unit/zones_test.cpp
)
target_link_libraries(mapless_agent_tests PRIVATE mapless_agent GTest::gtest_main mapless_warnings)
target_compile_definitions(mapless_agent_tests PRIVATE MAPLESS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(mapless_agent_tests DISCOVERY_TIMEOUT 120 PROPERTIES LABELS unit)

# The decision loop allocates nothing after start-up: malloc counted per thread. Not in sanitizer
# builds, whose runtimes own malloc.
if(NOT MAPLESS_SANITIZE)
  add_library(mapless_alloc_counter STATIC support/counting_allocator.cpp)
  target_include_directories(mapless_alloc_counter PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/support)
  add_executable(mapless_alloc_tests alloc/decision_alloc_test.cpp)
  target_link_libraries(mapless_alloc_tests PRIVATE mapless_alloc_counter mapless_agent GTest::gtest_main mapless_warnings)
  target_link_libraries(mapless_alloc_counter PRIVATE dl)
  target_compile_definitions(mapless_alloc_tests PRIVATE MAPLESS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  gtest_discover_tests(mapless_alloc_tests DISCOVERY_TIMEOUT 120 PROPERTIES LABELS unit)
  # The whole agent process with all its threads counted (tests/alloc/agent_alloc_test.sh).
  add_executable(mapless_agent_counted alloc/counted_agent_main.cpp)
  target_link_libraries(mapless_agent_counted PRIVATE mapless_alloc_counter mapless_dds_agent mapless_warnings)
  if(NOT MAPLESS_AGENT_ONLY)
    add_test(NAME dds.agent_decision_loop_allocates_nothing
      COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/alloc/agent_alloc_test.sh ${CMAKE_BINARY_DIR}/bin ${PROJECT_SOURCE_DIR})
    set_tests_properties(dds.agent_decision_loop_allocates_nothing PROPERTIES LABELS dds ENVIRONMENT MAPLESS_TEST_DOMAIN=43
      TIMEOUT 300 PASS_REGULAR_EXPRESSION "allocations: the decision loop of mapless-agent allocates nothing of its own")
  endif()
endif()

# Cross builds: an x86 simulator and agent (the build machine's, MAPLESS_HOST_BIN) and this
# build's aarch64 agent under qemu-user play the same episodes as one process.
if(CMAKE_CROSSCOMPILING AND CMAKE_CROSSCOMPILING_EMULATOR)
  add_library(mapless_qemu_shim SHARED support/qemu_sockopt_shim.cpp)
  target_link_libraries(mapless_qemu_shim PRIVATE dl)
  set(MAPLESS_HOST_BIN "" CACHE PATH "bin folder of a native build, for the cross DDS test")
  if(MAPLESS_HOST_BIN)
    add_test(NAME dds.aarch64_agent_under_qemu
      COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/dds/qemu_agent_test.sh ${MAPLESS_HOST_BIN} ${PROJECT_SOURCE_DIR}
              ${CMAKE_BINARY_DIR}/bin/mapless-agent $<TARGET_FILE:mapless_qemu_shim> "${CMAKE_CROSSCOMPILING_EMULATOR}")
    set_tests_properties(dds.aarch64_agent_under_qemu PROPERTIES LABELS dds ENVIRONMENT MAPLESS_TEST_DOMAIN=41
      TIMEOUT 300 PASS_REGULAR_EXPRESSION "qemu: [0-9]+ episodes identical")
  endif()
endif()

if(MAPLESS_AGENT_ONLY)
  return()
endif()

# Test-only helpers.
add_library(mapless_test_support STATIC support/test_maps.cpp)
target_include_directories(mapless_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/support)
target_link_libraries(mapless_test_support PUBLIC mapless_trainer GTest::gtest)
target_compile_definitions(mapless_test_support PUBLIC
  MAPLESS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

add_executable(mapless_unit_tests
  unit/comm_module_test.cpp
  unit/config_test.cpp
  unit/evaluate_test.cpp
  unit/frontier_test.cpp
  unit/grid_map_test.cpp
  unit/map_model_test.cpp
  unit/map_cache_test.cpp
  unit/building_test.cpp
  unit/onnx_export_test.cpp
  unit/opening_scorer_test.cpp
  unit/openings_test.cpp
  unit/optimal_test.cpp
  unit/point_encoder_test.cpp
  unit/ppo_test.cpp
  unit/process_util_test.cpp
  unit/trainer_test.cpp
  unit/render_test.cpp
  unit/reward_test.cpp
  unit/team_env_test.cpp
  unit/tensorboard_test.cpp
  unit/world_test.cpp
  unit/mcap_writer_test.cpp
  unit/scene_test.cpp
)
target_link_libraries(mapless_unit_tests PRIVATE mapless_test_support mapless_cli GTest::gtest_main mapless_warnings PNG::PNG mapless_onnx_proto)
gtest_discover_tests(mapless_unit_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS unit)
# The map cache's tests alone, which share one map between threads: deploy/sanitize.sh runs this
# binary under ThreadSanitizer (in CTest they run as part of mapless_unit_tests).
add_executable(mapless_map_cache_tests unit/map_cache_test.cpp)
target_link_libraries(mapless_map_cache_tests PRIVATE mapless_test_support GTest::gtest_main mapless_warnings)

# The command-line tool as a user runs it.
add_test(NAME cli.random_walk_reference
  COMMAND mapless random-walk --config ${PROJECT_SOURCE_DIR}/deploy/experiments/reference.pbtxt --episodes 3)
set_tests_properties(cli.random_walk_reference PROPERTIES LABELS cli
  PASS_REGULAR_EXPRESSION "random walk over 3 episode\\(s\\): exploration rate 0\\.[0-9]+")
add_test(NAME cli.rejects_bad_option COMMAND mapless random-walk --config)
set_tests_properties(cli.rejects_bad_option PROPERTIES LABELS cli WILL_FAIL TRUE)
add_test(NAME cli.train_writes_checkpoints
  COMMAND mapless train --config ${PROJECT_SOURCE_DIR}/deploy/experiments/simple_maze.pbtxt --steps 1024
          --out ${CMAKE_CURRENT_BINARY_DIR}/cli_train)
set_tests_properties(cli.train_writes_checkpoints PROPERTIES LABELS cli
  PASS_REGULAR_EXPRESSION "trained 1024 env steps.*checkpoints in")
add_test(NAME cli.train_fine_tunes_from_checkpoint
  COMMAND mapless train --config ${PROJECT_SOURCE_DIR}/deploy/experiments/simple_maze.pbtxt --steps 512
          --init 0=${CMAKE_CURRENT_BINARY_DIR}/cli_train/robot0.ckpt --out ${CMAKE_CURRENT_BINARY_DIR}/cli_train_tuned)
set_tests_properties(cli.train_fine_tunes_from_checkpoint PROPERTIES LABELS cli DEPENDS cli.train_writes_checkpoints
  PASS_REGULAR_EXPRESSION "trained 512 env steps")
add_test(NAME cli.train_rejects_bad_init
  COMMAND mapless train --config ${PROJECT_SOURCE_DIR}/deploy/experiments/simple_maze.pbtxt --init x=robot0.ckpt)
set_tests_properties(cli.train_rejects_bad_init PROPERTIES LABELS cli
  PASS_REGULAR_EXPRESSION "expected ROBOT=CHECKPOINT")
add_test(NAME cli.train_rejects_missing_checkpoint
  COMMAND mapless train --config ${PROJECT_SOURCE_DIR}/deploy/experiments/simple_maze.pbtxt --init 0=/nonexistent.ckpt)
set_tests_properties(cli.train_rejects_missing_checkpoint PROPERTIES LABELS cli
  PASS_REGULAR_EXPRESSION "robot 0: /nonexistent.ckpt: cannot open checkpoint")
add_test(NAME cli.eval_trained_policy
  COMMAND mapless eval --config ${PROJECT_SOURCE_DIR}/deploy/experiments/simple_maze.pbtxt --episodes 3
          --policy 0=${CMAKE_CURRENT_BINARY_DIR}/cli_train/robot0.ckpt --json ${CMAKE_CURRENT_BINARY_DIR}/cli_eval.json)
set_tests_properties(cli.eval_trained_policy PROPERTIES LABELS cli DEPENDS cli.train_writes_checkpoints
  PASS_REGULAR_EXPRESSION "simple_maze: 1 robot\\(s\\), 3 episodes, policy, sampling.*\\| [01]\\.[0-9]+ \\|")
add_test(NAME cli.eval_openings_baseline
  COMMAND mapless eval --config ${PROJECT_SOURCE_DIR}/deploy/experiments/reference.pbtxt --episodes 3 --robots 2 --baseline openings)
set_tests_properties(cli.eval_openings_baseline PROPERTIES LABELS cli
  PASS_REGULAR_EXPRESSION "2 robot\\(s\\), 3 episodes, openings explorer \\(map-free, hand-made\\).*\\| 0\\.[0-9]+ \\|")
add_test(NAME cli.eval_openings_with_the_experiments_memory
  COMMAND mapless eval --config ${PROJECT_SOURCE_DIR}/tests/data/seen_memory.pbtxt --episodes 2 --baseline openings
          --json ${CMAKE_CURRENT_BINARY_DIR}/cli_openings.json)
set_tests_properties(cli.eval_openings_with_the_experiments_memory PROPERTIES LABELS cli
  PASS_REGULAR_EXPRESSION "seen_memory: 2 robot\\(s\\), 2 episodes, openings explorer")
# The learned choice of opening: trained briefly from the hand rule, then evaluated from its file.
add_test(NAME cli.train_openings_writes_a_policy
  COMMAND mapless train-openings --config ${PROJECT_SOURCE_DIR}/tests/data/seen_memory.pbtxt --steps 400 --envs 2
          --out ${CMAKE_CURRENT_BINARY_DIR}/cli_opening_policy.pbtxt)
set_tests_properties(cli.train_openings_writes_a_policy PROPERTIES LABELS cli FIXTURES_SETUP mapless_opening_policy
  PASS_REGULAR_EXPRESSION "trained 512 team steps in .*policy in .*cli_opening_policy.pbtxt")
add_test(NAME cli.eval_openings_with_a_learned_choice
  COMMAND mapless eval --config ${PROJECT_SOURCE_DIR}/tests/data/seen_memory.pbtxt --episodes 2 --baseline openings --greedy
          --openings-policy ${CMAKE_CURRENT_BINARY_DIR}/cli_opening_policy.pbtxt)
set_tests_properties(cli.eval_openings_with_a_learned_choice PROPERTIES LABELS cli FIXTURES_REQUIRED mapless_opening_policy
  PASS_REGULAR_EXPRESSION "seen_memory: 2 robot\\(s\\), 2 episodes, openings explorer \\(map-free, learned choice of opening, greedy\\).*\\| 0\\.[0-9]+ \\|")
# Policies that read the memory of what was seen, trained briefly (for the DDS parity test).
add_test(NAME cli.train_a_policy_that_reads_the_memory
  COMMAND mapless train --config ${PROJECT_SOURCE_DIR}/tests/data/memory_policy.pbtxt --out ${CMAKE_CURRENT_BINARY_DIR}/memory_policy)
set_tests_properties(cli.train_a_policy_that_reads_the_memory PROPERTIES LABELS cli FIXTURES_SETUP mapless_memory_policy
  PASS_REGULAR_EXPRESSION "trained 1024 env steps")
# Policies with the opening action, trained briefly (for the DDS parity test); an experiment
# without the action refuses them by name.
add_test(NAME cli.train_a_policy_with_the_opening_action
  COMMAND mapless train --config ${PROJECT_SOURCE_DIR}/tests/data/opening_action_policy.pbtxt
          --out ${CMAKE_CURRENT_BINARY_DIR}/opening_action_policy --json ${CMAKE_CURRENT_BINARY_DIR}/opening_action_policy.json)
set_tests_properties(cli.train_a_policy_with_the_opening_action PROPERTIES LABELS cli FIXTURES_SETUP mapless_opening_action_policy
  PASS_REGULAR_EXPRESSION "trained 1024 env steps")
add_test(NAME cli.eval_refuses_the_opening_action_where_the_experiment_has_none
  COMMAND mapless eval --config ${PROJECT_SOURCE_DIR}/tests/data/memory_policy.pbtxt --episodes 1
          --policy 0=${CMAKE_CURRENT_BINARY_DIR}/opening_action_policy/robot0.ckpt
          --policy 1=${CMAKE_CURRENT_BINARY_DIR}/opening_action_policy/robot1.ckpt)
set_tests_properties(cli.eval_refuses_the_opening_action_where_the_experiment_has_none PROPERTIES LABELS cli
  FIXTURES_REQUIRED mapless_opening_action_policy
  PASS_REGULAR_EXPRESSION "robot0.ckpt: a policy with the opening action \\(5 outputs\\): run it with an experiment that sets exploration.seen.opening_action")
add_test(NAME cli.eval_reports_the_share_of_the_opening_action
  COMMAND mapless eval --config ${PROJECT_SOURCE_DIR}/tests/data/opening_action_policy.pbtxt --episodes 2 --greedy
          --policy 0=${CMAKE_CURRENT_BINARY_DIR}/opening_action_policy/robot0.ckpt
          --policy 1=${CMAKE_CURRENT_BINARY_DIR}/opening_action_policy/robot1.ckpt)
set_tests_properties(cli.eval_reports_the_share_of_the_opening_action PROPERTIES LABELS cli
  FIXTURES_REQUIRED mapless_opening_action_policy
  PASS_REGULAR_EXPRESSION "the opening action \\(the map-free explorer's move\\) made [0-9]+\\.[0-9] % of the robots' steps")
add_test(NAME cli.launch_refuses_to_train_the_opening_action_over_dds
  COMMAND mapless launch --config ${PROJECT_SOURCE_DIR}/tests/data/opening_action_policy.pbtxt --train --steps 256
          --out ${CMAKE_CURRENT_BINARY_DIR}/opening_action_launch)
set_tests_properties(cli.launch_refuses_to_train_the_opening_action_over_dds PROPERTIES LABELS cli
  PASS_REGULAR_EXPRESSION "opening_action_policy.pbtxt: exploration.seen.opening_action: training over DDS does not take the opening action; `mapless train` does")
add_test(NAME cli.eval_names_a_missing_opening_policy
  COMMAND mapless eval --config ${PROJECT_SOURCE_DIR}/tests/data/seen_memory.pbtxt --episodes 1 --baseline openings
          --openings-policy /nonexistent/opening.pbtxt)
set_tests_properties(cli.eval_names_a_missing_opening_policy PROPERTIES LABELS cli
  PASS_REGULAR_EXPRESSION "/nonexistent/opening.pbtxt: cannot open the opening policy")
add_test(NAME cli.eval_refuses_an_opening_policy_without_the_openings_explorer
  COMMAND mapless eval --config ${PROJECT_SOURCE_DIR}/tests/data/seen_memory.pbtxt --episodes 1 --baseline random
          --openings-policy /nonexistent/opening.pbtxt)
set_tests_properties(cli.eval_refuses_an_opening_policy_without_the_openings_explorer PROPERTIES LABELS cli
  PASS_REGULAR_EXPRESSION "--openings-policy goes with --baseline openings")
add_test(NAME cli.agent_refuses_a_memory_its_samples_cannot_carry
  COMMAND mapless-agent --config ${PROJECT_SOURCE_DIR}/tests/data/seen_memory_wide.pbtxt --robot-id 0 --baseline openings)
set_tests_properties(cli.agent_refuses_a_memory_its_samples_cannot_carry PROPERTIES LABELS cli
  PASS_REGULAR_EXPRESSION "exploration.seen.viewpoints = 128: a DDS trajectory carries a memory of at most 64 viewpoints a message")
add_test(NAME cli.agent_frontier_options_need_the_frontier_baseline
  COMMAND mapless-agent --config ${PROJECT_SOURCE_DIR}/tests/data/parity_2robots_loss25.pbtxt --robot-id 0 --map-history 3)
set_tests_properties(cli.agent_frontier_options_need_the_frontier_baseline PROPERTIES LABELS cli
  PASS_REGULAR_EXPRESSION "--map-history is an option of --baseline frontier")
add_test(NAME cli.launch_frontier_options_need_the_frontier_baseline
  COMMAND mapless launch --config ${PROJECT_SOURCE_DIR}/tests/data/parity_2robots_loss25.pbtxt --frontier-maps own)
set_tests_properties(cli.launch_frontier_options_need_the_frontier_baseline PROPERTIES LABELS cli
  PASS_REGULAR_EXPRESSION "--frontier-maps is an option of --baseline frontier")
add_test(NAME cli.agent_baseline_takes_no_policy
  COMMAND mapless-agent --config ${PROJECT_SOURCE_DIR}/tests/data/seen_memory.pbtxt --robot-id 0 --baseline openings --train)
set_tests_properties(cli.agent_baseline_takes_no_policy PROPERTIES LABELS cli
  PASS_REGULAR_EXPRESSION "--baseline openings drives the robot by hand-made rules: not with --train or --policy")
add_test(NAME cli.map_info_previews_the_warehouse
  COMMAND mapless map-info ${PROJECT_SOURCE_DIR}/simulator/maps/nav2/warehouse.yaml --png ${CMAKE_CURRENT_BINARY_DIR}/warehouse_grid.png)
set_tests_properties(cli.map_info_previews_the_warehouse PROPERTIES LABELS cli
  PASS_REGULAR_EXPRESSION "1006 x 1674 pixels of 0.03 m, trinary mode.*resampled onto 151 x 252 cells.*grid: 151 x 252 cells \\(30.2 m x 50.4 m\\).*reachable: [0-9]+ cells.*warning: .*runs to the map's edge.*wrote .*warehouse_grid.png")
add_test(NAME cli.map_info_cleans_a_map_and_says_what_changed
  COMMAND mapless map-info ${PROJECT_SOURCE_DIR}/simulator/maps/nav2/warehouse.yaml --remove-specks 0.01 --close-gaps 0.3
          --png ${CMAKE_CURRENT_BINARY_DIR}/warehouse_cleaned.png)
set_tests_properties(cli.map_info_cleans_a_map_and_says_what_changed PROPERTIES LABELS cli
  PASS_REGULAR_EXPRESSION "map frame: the grid's bottom-left corner at \\(-15.100, -25.180\\) m.*reading: removed [1-9][0-9]* speck\\(s\\) below 0.01 m\\^2 \\([0-9]+ pixel\\(s\\)\\): [1-9][0-9]* cell\\(s\\) turned free.*reading: closed gaps up to 0.3 m \\(10 pixels\\) in walls: [0-9]+ pixel\\(s\\) made obstacle")
add_test(NAME cli.eval_warns_of_a_map_open_to_its_edge
  COMMAND mapless eval --config ${PROJECT_SOURCE_DIR}/deploy/experiments/general.pbtxt --baseline random --episodes 1
          --map ${PROJECT_SOURCE_DIR}/simulator/maps/nav2/warehouse.yaml)
set_tests_properties(cli.eval_warns_of_a_map_open_to_its_edge PROPERTIES LABELS cli
  PASS_REGULAR_EXPRESSION "mapless eval: warning: .*warehouse.yaml: the reachable area runs to the map's edge.*random walk.*\\| 0\\.[0-9]+ \\|")
add_test(NAME cli.eval_reads_a_map_as_the_experiment_says
  COMMAND mapless eval --config ${PROJECT_SOURCE_DIR}/tests/data/warehouse_cleaned.pbtxt --baseline random --episodes 1)
set_tests_properties(cli.eval_reads_a_map_as_the_experiment_says PROPERTIES LABELS cli
  PASS_REGULAR_EXPRESSION "mapless eval: .*warehouse.yaml: removed [1-9][0-9]* speck.*mapless eval: .*warehouse.yaml: closed gaps up to 0.9 m.*random walk.*\\| 0\\.[0-9]+ \\|"
  FAIL_REGULAR_EXPRESSION "runs to the map's edge")
add_test(NAME cli.eval_baselines_avoid_teammates_and_coordinate_by_default
  COMMAND mapless eval --config ${PROJECT_SOURCE_DIR}/deploy/experiments/reference.pbtxt --robots 4 --episodes 2 --baseline frontier)
set_tests_properties(cli.eval_baselines_avoid_teammates_and_coordinate_by_default PROPERTIES LABELS cli
  PASS_REGULAR_EXPRESSION "4 robot\\(s\\), 2 episodes, frontier baseline, utility, teammate avoidance.*steps per episode [0-9.]+ \\(std [0-9.]+\\); to finish")
add_test(NAME cli.eval_frontier_robots_send_their_maps_and_count_the_bytes
  COMMAND mapless eval --config ${PROJECT_SOURCE_DIR}/tests/data/parity_2robots_loss25.pbtxt --episodes 2 --baseline frontier
          --frontier-maps sent --map-history 1 --map-keyframe-ticks 20)
set_tests_properties(cli.eval_frontier_robots_send_their_maps_and_count_the_bytes PROPERTIES LABELS cli
  PASS_REGULAR_EXPRESSION "frontier baseline, utility, teammate avoidance, maps sent \\(history 1, keyframe every 20 ticks\\).*bytes a robot sent a tick: [0-9]+ of trajectory, [0-9]+ of map updates \\(mean; the largest message [0-9]+\\)")
add_test(NAME cli.map_info_names_a_missing_map
  COMMAND mapless map-info ${CMAKE_CURRENT_BINARY_DIR}/no_such_map.yaml)
set_tests_properties(cli.map_info_names_a_missing_map PROPERTIES LABELS cli
  PASS_REGULAR_EXPRESSION "mapless map-info: .*no_such_map.yaml: cannot open map YAML file")
add_test(NAME cli.eval_without_policy_is_refused
  COMMAND mapless eval --config ${PROJECT_SOURCE_DIR}/tests/data/no_policy.pbtxt --episodes 1)
set_tests_properties(cli.eval_without_policy_is_refused PROPERTIES LABELS cli
  PASS_REGULAR_EXPRESSION "robot 0 has no policy")
add_test(NAME cli.eval_shipped_reference_policy
  COMMAND mapless eval --config ${PROJECT_SOURCE_DIR}/deploy/experiments/reference.pbtxt --episodes 5 --greedy)
set_tests_properties(cli.eval_shipped_reference_policy PROPERTIES LABELS cli
  PASS_REGULAR_EXPRESSION "reference: 1 robot\\(s\\), 5 episodes, policy, greedy")
add_test(NAME cli.optimum_simple_maze
  COMMAND mapless optimum --config ${PROJECT_SOURCE_DIR}/deploy/experiments/simple_maze.pbtxt)
set_tests_properties(cli.optimum_simple_maze PROPERTIES LABELS cli
  PASS_REGULAR_EXPRESSION "over all 30 start cells: mean 4\\.96 m")
# Per start cell (--cells): from (6, 6) the shortest exploration is the longest, 27 steps.
add_test(NAME cli.optimum_simple_maze_per_cell
  COMMAND mapless optimum --config ${PROJECT_SOURCE_DIR}/deploy/experiments/simple_maze.pbtxt --cells)
set_tests_properties(cli.optimum_simple_maze_per_cell PROPERTIES LABELS cli
  PASS_REGULAR_EXPRESSION "cell 6 6: 27 steps, 5\\.40 m.*max 5\\.40 m")

# DDS tests: real participants on the loopback UDP and shared-memory profiles.
add_executable(mapless_dds_tests dds/participant_test.cpp dds/sample_check_test.cpp dds/sample_inbox_test.cpp dds/agent_parts_test.cpp)
target_link_libraries(mapless_dds_tests PRIVATE mapless_dds_agent GTest::gtest mapless_warnings)
# Every DDS test has a domain of its own (MAPLESS_TEST_DOMAIN), so tests run side by side never meet.
gtest_discover_tests(mapless_dds_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS dds TIMEOUT 60 ENVIRONMENT MAPLESS_TEST_DOMAIN=20)
# A publisher of malformed samples on every topic, for the bad-sample test.
add_executable(mapless_inject dds/inject_main.cpp)
target_link_libraries(mapless_inject PRIVATE mapless_dds mapless_warnings)
mapless_script_test(dds.bad_samples_dropped_counted_and_harmless dds/bad_samples_test.sh 19 600 "bad samples: all dropped")
# Serial: it compares /dev/shm before and after, which another shared-memory test would disturb.
mapless_script_test(dds.signals_stop_cleanly_and_free_shared_memory dds/signal_test.sh 32 300 "signals: 4 processes stopped cleanly")
mapless_script_test(dds.tools_stop_their_processes_on_a_signal dds/tool_signal_test.sh 69 300
  "tool signals: bench dds and launch stopped with their processes")
set_tests_properties(dds.signals_stop_cleanly_and_free_shared_memory PROPERTIES RUN_SERIAL TRUE)
mapless_script_test(dds.domains_do_not_see_each_other dds/domain_isolation_test.sh 30 300 "domain isolation: runs in domains")
mapless_script_test(dds.trainer_killed_resumes_from_its_checkpoint dds/train_resume_test.sh 33 600 "trainer resume: killed after update 60")
mapless_script_test(dds.simulator_killed_mid_training_restarts dds/train_sim_restart_test.sh 47 600
  "training through a simulator restart: killed after update [0-9]+ of 160, all 160 updates once each, 1280 rollouts used")
mapless_script_test(dds.trainer_killed_resumes_with_policy_lag dds/train_resume_test.sh 65 600
  "trainer resume: killed after update 60" lag)
mapless_script_test(dds.simulator_killed_mid_training_restarts_with_policy_lag dds/train_sim_restart_test.sh 66 600
  "training through a simulator restart: killed after update [0-9]+ of 160, all 160 updates once each, 1280 rollouts used" lag)
mapless_script_test(dds.security_keeps_intruders_out dds/security_test.sh 34 600 "security: intruders without a valid certificate read 0 trajectories")
mapless_script_test(dds.simulator_restarted_agents_follow dds/sim_restart_test.sh 36 300 "simulator restart: the agents followed")
mapless_script_test(dds.soak_memory_flat_counts_add_up dds/soak_test.sh 37 900 "soak: [0-9]+ episodes")
mapless_script_test(dds.agent_killed_mid_training_rejoins dds/train_fault_test.sh 38 600 "training faults: the restarted agent got the latest weights")
mapless_script_test(dds.agent_killed_mid_training_rejoins_with_policy_lag dds/train_fault_test.sh 63 600
  "training faults: the restarted agent got the latest weights" lag)
mapless_script_test(deploy.robot_unit_runs_an_agent deploy/robot_unit_test.sh 42 300 "robot unit: .*played 3 episodes|SKIPPED")
mapless_script_test(dds.parity_launch_vs_eval dds/parity_test.sh 10 300 "parity: 4 episodes identical" 4)
add_test(NAME cli.bench_dds_measures_the_lockstep
  COMMAND mapless bench dds --config ${PROJECT_SOURCE_DIR}/tests/data/eight_robots.pbtxt --agents 1,2 --ticks 300
          --profiles udp_loopback --one-robot-policy ${PROJECT_SOURCE_DIR}/deploy/policies/reference/robot0.ckpt
          --out ${CMAKE_CURRENT_BINARY_DIR}/bench_dds --json ${CMAKE_CURRENT_BINARY_DIR}/bench_dds/dds.json --raw)
# Each row ends with Fast DDS alone in the same pattern and mapless's share of it.
set_tests_properties(cli.bench_dds_measures_the_lockstep PROPERTIES LABELS dds TIMEOUT 120
  PASS_REGULAR_EXPRESSION "\\| 1 \\| 1 \\| udp_loopback \\| 300 \\| [0-9]+ \\| [0-9]+ \\| [0-9.]+ \\| [0-9.]+ \\|[^\n]*\\| [0-9]+ \\| [0-9]+ % \\|\n\\| 2 \\| 1 \\| udp_loopback \\| 300 \\| [0-9]+ \\|[^\n]*\\| [0-9]+ \\| [0-9]+ % \\|")
# Generated buildings: a family written, each file loaded by eval; a bad kind refused by name.
add_test(NAME cli.generate_maps_writes_buildings_eval_reads
  COMMAND sh -c "$<TARGET_FILE:mapless> generate-maps --kind corridors --size 60x40 --seed 5 --count 2 --out ${CMAKE_CURRENT_BINARY_DIR}/buildings && $<TARGET_FILE:mapless> eval --config ${PROJECT_SOURCE_DIR}/deploy/experiments/reference.pbtxt --map ${CMAKE_CURRENT_BINARY_DIR}/buildings --episodes 2 --greedy && $<TARGET_FILE:mapless> generate-maps --kind castle --out ${CMAKE_CURRENT_BINARY_DIR}/buildings; echo exit=$?")
set_tests_properties(cli.generate_maps_writes_buildings_eval_reads PROPERTIES LABELS cli TIMEOUT 120
  PASS_REGULAR_EXPRESSION "corridors_60x40_5.txt: 60 x 40 cells, [0-9]+ free.*corridors_60x40_6.txt: 60 x 40 cells.*2 episodes.*building kind 'castle': expected rooms, corridors or hall.*exit=2")
# One network for any team size: trained with team.share_policy, evaluated with --robots 1, 2, 4 on
# a generated building named in the experiment; --robots refused for one network per robot.
add_test(NAME cli.shared_policy_runs_any_team_size
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/shared_team_test.sh $<TARGET_FILE_DIR:mapless> ${PROJECT_SOURCE_DIR}
          ${CMAKE_CURRENT_BINARY_DIR}/shared_team)
set_tests_properties(cli.shared_policy_runs_any_team_size PROPERTIES LABELS cli TIMEOUT 300
  PASS_REGULAR_EXPRESSION "shared team: one checkpoint ran teams of 1, 2 and 4")
# The shipped generated families (test and validation buildings) are what the generator gives today:
# rebuilt into a fresh folder, they equal the committed files.
add_test(NAME cli.generated_families_are_reproducible
  COMMAND sh -c "MAPLESS_BUILD=${PROJECT_BINARY_DIR} bash ${PROJECT_SOURCE_DIR}/deploy/generate-families.sh ${CMAKE_CURRENT_BINARY_DIR}/families && diff -r ${PROJECT_SOURCE_DIR}/simulator/maps/generated ${CMAKE_CURRENT_BINARY_DIR}/families && echo families-equal")
set_tests_properties(cli.generated_families_are_reproducible PROPERTIES LABELS cli TIMEOUT 300
  PASS_REGULAR_EXPRESSION "wrote 300 buildings.*families-equal")
# Large maps: eval on an open map written by the benchmark, as a process of its own.
add_test(NAME cli.bench_world_runs_eval_on_an_open_map
  COMMAND mapless bench world --config ${PROJECT_SOURCE_DIR}/deploy/experiments/reference.pbtxt --sizes 300
          --out ${CMAKE_CURRENT_BINARY_DIR}/bench_world --json ${CMAKE_CURRENT_BINARY_DIR}/bench_world/world.json)
set_tests_properties(cli.bench_world_runs_eval_on_an_open_map PROPERTIES LABELS cli TIMEOUT 120
  PASS_REGULAR_EXPRESSION "\\| reference.txt \\| 40 x 25 \\| 1 \\| [0-9.]+ \\| [0-9]+ \\|\n\\| open_300.txt \\| 300 x 300 \\| 1 \\| [0-9.]+ \\| [0-9]+ \\|")
# With one robot the 208-input policy is refused by the agent: the table says so and the exit code is 1.
add_test(NAME cli.bench_dds_reports_a_failing_agent
  COMMAND sh -c "$<TARGET_FILE:mapless> bench dds --config ${PROJECT_SOURCE_DIR}/tests/data/eight_robots.pbtxt --agents 1 --ticks 100 --profiles udp_loopback --out ${CMAKE_CURRENT_BINARY_DIR}/bench_dds_fail; echo exit=$?")
set_tests_properties(cli.bench_dds_reports_a_failing_agent PROPERTIES LABELS dds TIMEOUT 120
  PASS_REGULAR_EXPRESSION "failed: agent0 stopped with exit code 1: .*takes 208 inputs, the robot's state has 108.*exit=1")
add_test(NAME cli.export_policy_acts_like_the_checkpoint
  COMMAND sh -c "$<TARGET_FILE:mapless> export-policy --in ${PROJECT_SOURCE_DIR}/deploy/policies/reference/robot0.ckpt --out ${CMAKE_CURRENT_BINARY_DIR}/reference_actor.policy && $<TARGET_FILE:mapless> eval --config ${PROJECT_SOURCE_DIR}/deploy/experiments/reference.pbtxt --episodes 3 --greedy --policy 0=${CMAKE_CURRENT_BINARY_DIR}/reference_actor.policy --json ${CMAKE_CURRENT_BINARY_DIR}/actor.json && $<TARGET_FILE:mapless> eval --config ${PROJECT_SOURCE_DIR}/deploy/experiments/reference.pbtxt --episodes 3 --greedy --json ${CMAKE_CURRENT_BINARY_DIR}/full.json && cmp ${CMAKE_CURRENT_BINARY_DIR}/actor.json ${CMAKE_CURRENT_BINARY_DIR}/full.json && echo same-episodes")
set_tests_properties(cli.export_policy_acts_like_the_checkpoint PROPERTIES LABELS cli
  PASS_REGULAR_EXPRESSION "wrote .*reference_actor.policy: the actor of .*same-episodes")
add_test(NAME cli.train_refuses_an_inference_policy
  COMMAND mapless train --config ${PROJECT_SOURCE_DIR}/deploy/experiments/reference.pbtxt --steps 512
          --init 0=${CMAKE_CURRENT_BINARY_DIR}/reference_actor.policy --out ${CMAKE_CURRENT_BINARY_DIR}/train_from_actor)
set_tests_properties(cli.train_refuses_an_inference_policy PROPERTIES LABELS cli DEPENDS cli.export_policy_acts_like_the_checkpoint
  PASS_REGULAR_EXPRESSION "an inference-only policy")
# Macro moves run in one process: mapless eval runs them; mapless launch and the simulator refuse them.
add_test(NAME cli.a_teacher_trains_in_one_process_only
  COMMAND sh -c "$<TARGET_FILE:mapless> train --config ${PROJECT_SOURCE_DIR}/tests/data/teacher.pbtxt --steps 256 --out ${CMAKE_CURRENT_BINARY_DIR}/teacher_train; echo train=$?; $<TARGET_FILE:mapless> launch --config ${PROJECT_SOURCE_DIR}/tests/data/teacher.pbtxt --train --steps 256 --out ${CMAKE_CURRENT_BINARY_DIR}/teacher_launch; echo launch=$?; $<TARGET_FILE:mapless-trainer> --config ${PROJECT_SOURCE_DIR}/tests/data/teacher.pbtxt; echo trainer=$?")
set_tests_properties(cli.a_teacher_trains_in_one_process_only PROPERTIES LABELS cli
  PASS_REGULAR_EXPRESSION "trained 256 env steps.*train=0.*teacher.pbtxt: ppo.teacher = TEACHER_FRONTIER: a teacher trains in one process only.*launch=1.*ppo.teacher = TEACHER_FRONTIER: a teacher trains in one process only.*trainer=[1-9]")
add_test(NAME cli.macro_moves_run_in_one_process_only
  COMMAND sh -c "$<TARGET_FILE:mapless> eval --config ${PROJECT_SOURCE_DIR}/tests/data/macro_moves.pbtxt --episodes 2 --greedy; echo eval=$?; $<TARGET_FILE:mapless> launch --config ${PROJECT_SOURCE_DIR}/tests/data/macro_moves.pbtxt --episodes 1 --out ${CMAKE_CURRENT_BINARY_DIR}/macro_launch; echo launch=$?; $<TARGET_FILE:mapless-sim> --config ${PROJECT_SOURCE_DIR}/tests/data/macro_moves.pbtxt; echo sim=$?")
set_tests_properties(cli.macro_moves_run_in_one_process_only PROPERTIES LABELS cli
  PASS_REGULAR_EXPRESSION "macro_moves: 1 robot\\(s\\), 2 episodes, policy, greedy.*eval=0.*macro_moves.pbtxt: exploration.move_cells = 2: macro moves run in one process only.*launch=1.*exploration.move_cells = 2: macro moves run in one process only.*sim=[1-9]")
add_test(NAME cli.render_writes_a_png
  COMMAND sh -c "$<TARGET_FILE:mapless> eval --config ${PROJECT_SOURCE_DIR}/deploy/experiments/simple_room.pbtxt --episodes 1 --png ${CMAKE_CURRENT_BINARY_DIR}/render_test.png && head -c 8 ${CMAKE_CURRENT_BINARY_DIR}/render_test.png | od -An -c")
set_tests_properties(cli.render_writes_a_png PROPERTIES LABELS cli PASS_REGULAR_EXPRESSION "P   N   G")

# Every command and subcommand has --help; usage errors read the same everywhere.
add_test(NAME cli.help_on_every_command COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli/help_test.sh ${CMAKE_BINARY_DIR}/bin)
set_tests_properties(cli.help_on_every_command PROPERTIES LABELS cli
  PASS_REGULAR_EXPRESSION "help: every command and subcommand lists its options")
# Every arm of the fine-tuning ablations makes a valid experiment, changed as the arm says.
add_test(NAME cli.sweep_arms_make_valid_experiments
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli/sweep_arms_test.sh ${PROJECT_SOURCE_DIR} ${CMAKE_BINARY_DIR}/bin ${CMAKE_CURRENT_BINARY_DIR}/sweep_arms)
set_tests_properties(cli.sweep_arms_make_valid_experiments PROPERTIES LABELS cli
  PASS_REGULAR_EXPRESSION "sweep arms: [0-9]+ arms of 2 ablations make valid experiments")
# docs/configuration.md is what the schema's comments give (deploy/config-doc.sh regenerates it).
add_test(NAME cli.configuration_reference_is_current
  COMMAND mapless_config_doc --desc ${CMAKE_BINARY_DIR}/idl/mapless_config.desc --check ${PROJECT_SOURCE_DIR}/docs/configuration.md)
set_tests_properties(cli.configuration_reference_is_current PROPERTIES LABELS cli
  PASS_REGULAR_EXPRESSION "matches idl/mapless_config.proto")
# The JSON files read back by Node.js and by mapless bench targets (DDS processes on loopback).
add_test(NAME cli.json_read_by_an_independent_reader
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli/json_test.sh ${CMAKE_BINARY_DIR}/bin ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/json_test)
set_tests_properties(cli.json_read_by_an_independent_reader PROPERTIES LABELS dds TIMEOUT 180
  ENVIRONMENT MAPLESS_TEST_DOMAIN=45 PASS_REGULAR_EXPRESSION "json: eval and bench dds files read by Node.js, bench targets read both")

# Another DDS implementation in a run: a peer on Cyclone DDS, generated from the same IDL by its idlc.
find_package(CycloneDDS CONFIG REQUIRED)  # deploy/install-deps.sh: cyclonedds-dev, cyclonedds-tools
enable_language(C)
idlc_generate(TARGET mapless_cyclone_types FILES ${PROJECT_SOURCE_DIR}/idl/mapless_dds.idl)
add_executable(mapless_cyclone_peer interop/cyclone_peer.c)
target_link_libraries(mapless_cyclone_peer PRIVATE mapless_cyclone_types CycloneDDS::ddsc m)
add_test(NAME interop.cyclone_dds_peer_reads_and_plays_a_robot
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/interop/cyclone_test.sh ${CMAKE_BINARY_DIR}/bin ${PROJECT_SOURCE_DIR} $<TARGET_FILE:mapless_cyclone_peer>)
set_tests_properties(interop.cyclone_dds_peer_reads_and_plays_a_robot PROPERTIES LABELS "interop;dds" ENVIRONMENT MAPLESS_TEST_DOMAIN=54
  TIMEOUT 300 PASS_REGULAR_EXPRESSION "cyclone: a Cyclone DDS peer read the run field by field.*read the hand-made explorer.s memories of what was seen and sent its own")
# A ROS 2 robot played on Cyclone DDS with ROS 2's type names and QoS, driven by mapless-agent --ros2.
idlc_generate(TARGET mapless_cyclone_ros2_types FILES ${PROJECT_SOURCE_DIR}/idl/ros2_messages.idl)
add_executable(mapless_ros2_robot interop/ros2_robot.c)
target_link_libraries(mapless_ros2_robot PRIVATE mapless_cyclone_ros2_types CycloneDDS::ddsc m)
add_test(NAME interop.agent_drives_a_ros2_robot
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/interop/ros2_test.sh ${CMAKE_BINARY_DIR}/bin ${PROJECT_SOURCE_DIR} $<TARGET_FILE:mapless_ros2_robot>)
set_tests_properties(interop.agent_drives_a_ros2_robot PROPERTIES LABELS "interop;dds" ENVIRONMENT MAPLESS_TEST_DOMAIN=55
  TIMEOUT 300 PASS_REGULAR_EXPRESSION "ros2: a ROS 2 robot on Cyclone DDS made the [0-9]+ moves of the in-process episode.*the [0-9]+ of a recurrent actor's and the [0-9]+ of the hand-made explorer's")

# Recordings and live views read by clients we did not write (tests/node, pinned npm packages).
add_test(NAME view.eval_mcap_read_by_mcap_core
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/view/mcap_eval_test.sh ${CMAKE_BINARY_DIR}/bin ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/view_mcap_eval)
set_tests_properties(view.eval_mcap_read_by_mcap_core PROPERTIES LABELS view TIMEOUT 120
  PASS_REGULAR_EXPRESSION "mcap check: [0-9]+ chunks, 3 episodes, [0-9]+ ticks match the records.*truncated copy refused")
# Live runs (DDS processes on loopback) watched by a Foxglove WebSocket client, by headless
# Chromium, and by clients that break the protocol.
function(mapless_view_test name mode domain pass)
  add_test(NAME ${name} COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/view/live_test.sh ${CMAKE_BINARY_DIR}/bin ${PROJECT_SOURCE_DIR} ${mode} ${ARGN})
  set_tests_properties(${name} PROPERTIES LABELS "view;dds" ENVIRONMENT MAPLESS_TEST_DOMAIN=${domain} TIMEOUT 180
    PASS_REGULAR_EXPRESSION "${pass}")
endfunction()
mapless_view_test(view.launch_view_watched_by_foxglove_client ws 50
  "ws check: mapless-view: [0-9]+ scene updates over [0-9]+ episodes match the simulator's records")
mapless_view_test(view.page_in_headless_chromium page 51 "page check: 2 robots drawn on a 40 x 25 map, episodes finished"
  ${CMAKE_CURRENT_BINARY_DIR}/view_page.png)
mapless_view_test(view.launch_mcap_read_by_mcap_core mcap 53
  "mcap check: [0-9]+ chunks, 3 episodes, [0-9]+ ticks match the records.*2 links' figures match the agents' logs.*truncated copy refused")
mapless_view_test(view.bad_clients_dropped_others_keep_receiving bad 52
  "bad clients: 8 dropped .*stalled client: [0-9]+ oldest messages dropped.*the viewer logged 8 dropped clients")

# The README's and the manual's runnable command blocks, as written, on short settings (DDS
# processes on loopback and shared memory among them).
add_test(NAME cli.docs_commands_run_as_written
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli/docs_commands_test.sh ${PROJECT_SOURCE_DIR} ${CMAKE_BINARY_DIR} ${CMAKE_CURRENT_BINARY_DIR}/docs_commands)
set_tests_properties(cli.docs_commands_run_as_written PROPERTIES LABELS dds TIMEOUT 600
  PASS_REGULAR_EXPRESSION "docs: [0-9]+ commands of [0-9]+ runnable blocks ran as written")

# The Debian packages of this build tree (cpack) and the install: contents, the agent package
# unpacked and run, an outside project that finds the installed package (deploy/package.sh makes
# the portable ones).
set(_mapless_pkg_args ${CMAKE_BINARY_DIR}/bin ${PROJECT_SOURCE_DIR} ${CMAKE_BINARY_DIR} ${CMAKE_CURRENT_BINARY_DIR}/package)
add_test(NAME package.built COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/package/package_test.sh build ${_mapless_pkg_args})
set_tests_properties(package.built PROPERTIES LABELS cli TIMEOUT 300 FIXTURES_SETUP mapless_packages
  PASS_REGULAR_EXPRESSION "package: built 2 packages")
add_test(NAME package.contents_listed_and_checked COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/package/package_test.sh contents ${_mapless_pkg_args})
set_tests_properties(package.contents_listed_and_checked PROPERTIES LABELS cli FIXTURES_REQUIRED mapless_packages
  PASS_REGULAR_EXPRESSION "package: contents as listed")
add_test(NAME package.agent_deb_unpacked_runs_an_episode COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/package/package_test.sh agent ${_mapless_pkg_args})
set_tests_properties(package.agent_deb_unpacked_runs_an_episode PROPERTIES LABELS dds TIMEOUT 120 FIXTURES_REQUIRED mapless_packages
  ENVIRONMENT MAPLESS_TEST_DOMAIN=46 PASS_REGULAR_EXPRESSION "package: the unpacked mapless-agent played an episode")
add_test(NAME package.outside_project_links_the_world COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/package/package_test.sh consumer ${_mapless_pkg_args})
set_tests_properties(package.outside_project_links_the_world PROPERTIES LABELS cli TIMEOUT 300
  PASS_REGULAR_EXPRESSION "package: an outside project found mapless in .* and ran the world library")

# Benchmarks: built with everything, run by deploy/bench.sh (never as timed tests).
find_package(benchmark REQUIRED)
add_executable(mapless_core_bench bench/core_bench.cpp)
target_link_libraries(mapless_core_bench PRIVATE mapless_trainer benchmark::benchmark mapless_warnings)
target_compile_definitions(mapless_core_bench PRIVATE MAPLESS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# Fast DDS alone in mapless's lockstep pattern (`mapless bench dds --raw` runs it beside mapless).
add_executable(mapless_dds_pattern bench/dds_pattern.cpp)
target_link_libraries(mapless_dds_pattern PRIVATE mapless_dds_types fastrtps mapless_warnings)
target_compile_definitions(mapless_dds_pattern PRIVATE MAPLESS_DEFAULT_PROFILE_DIR="${PROJECT_SOURCE_DIR}/deploy/profiles")
mapless_script_test(dds.parity_line_of_sight dds/parity_test.sh 44 300 "parity: 4 episodes identical"
  4 ${PROJECT_SOURCE_DIR}/tests/data/parity_2robots_los.pbtxt)
mapless_script_test(dds.eight_agents_parity dds/parity_test.sh 11 300 "parity: 3 episodes identical"
  3 ${PROJECT_SOURCE_DIR}/tests/data/eight_robots.pbtxt)
# One network for the team, teammate masks and a generated building, over DDS.
mapless_script_test(dds.shared_team_parity dds/parity_test.sh 56 300 "parity: 3 episodes identical"
  3 ${PROJECT_SOURCE_DIR}/tests/data/shared_team.pbtxt)
# Many environments per sample: 6 environments (batches of 6 per robot and tick), then 70 (two
# batch parts per robot and tick, of 64 and 6).
mapless_script_test(dds.batched_envs_parity dds/parity_test.sh 21 300 "parity: 12 episodes identical.*6 environment"
  12 ${PROJECT_SOURCE_DIR}/tests/data/parity_2robots_loss25.pbtxt 6)
mapless_script_test(dds.batched_parts_parity dds/parity_test.sh 22 300 "parity: 80 episodes identical.*70 environment"
  80 ${PROJECT_SOURCE_DIR}/tests/data/parity_2robots_loss25.pbtxt 70)
# The hand-made explorer, whose memory of what was seen travels in the trajectory samples: with
# 25 % loss, and in batches of 6 environments.
mapless_script_test(dds.openings_parity dds/parity_test.sh 73 300 "parity: 4 episodes identical.*openings"
  4 ${PROJECT_SOURCE_DIR}/tests/data/parity_2robots_loss25.pbtxt 1 openings)
mapless_script_test(dds.openings_batched_parity dds/parity_test.sh 74 300 "parity: 12 episodes identical.*6 environment.*openings"
  12 ${PROJECT_SOURCE_DIR}/tests/data/parity_2robots_loss25.pbtxt 6 openings)
# The learned choice of opening (cli.train_openings_writes_a_policy's file), its choices drawn
# from each robot's stream in both.
mapless_script_test(dds.openings_learned_parity dds/parity_test.sh 78 300 "parity: 4 episodes identical.*openings"
  4 ${PROJECT_SOURCE_DIR}/tests/data/parity_2robots_loss25.pbtxt 1 openings
  "--openings-policy ${CMAKE_CURRENT_BINARY_DIR}/cli_opening_policy.pbtxt")
set_tests_properties(dds.openings_learned_parity PROPERTIES FIXTURES_REQUIRED mapless_opening_policy)
# Policies whose states read the memory, over DDS: the memories travel in the trajectory
# samples through the loss, and each agent's state is the one in one process.
mapless_script_test(dds.memory_policy_parity dds/parity_test.sh 79 300 "parity: 4 episodes identical"
  4 ${PROJECT_SOURCE_DIR}/tests/data/memory_policy.pbtxt 1 -
  "--policy 0=${CMAKE_CURRENT_BINARY_DIR}/memory_policy/robot0.ckpt --policy 1=${CMAKE_CURRENT_BINARY_DIR}/memory_policy/robot1.ckpt")
set_tests_properties(dds.memory_policy_parity PROPERTIES FIXTURES_REQUIRED mapless_memory_policy)
# Policies with the opening action over DDS: each agent hands its steps to its own explorer as
# `mapless eval` does.
mapless_script_test(dds.opening_action_parity dds/parity_test.sh 80 300 "parity: 4 episodes identical"
  4 ${PROJECT_SOURCE_DIR}/tests/data/opening_action_policy.pbtxt 1 -
  "--policy 0=${CMAKE_CURRENT_BINARY_DIR}/opening_action_policy/robot0.ckpt --policy 1=${CMAKE_CURRENT_BINARY_DIR}/opening_action_policy/robot1.ckpt")
set_tests_properties(dds.opening_action_parity PROPERTIES FIXTURES_REQUIRED mapless_opening_action_policy)
mapless_script_test(dds.openings_eight_agents_parity dds/parity_test.sh 75 300 "parity: 3 episodes identical.*openings"
  3 ${PROJECT_SOURCE_DIR}/tests/data/eight_robots.pbtxt 1 openings)
# The frontier agents (mapless-agent --baseline frontier) against `mapless eval --baseline frontier
# --frontier-maps sent`: two robots at 25 % loss; four in the office with a tick of delay, one tick
# of history and a keyframe every 20 ticks (dropping one map message in seven, or misreading a
# keyframe's cells, made both records differ).
mapless_script_test(dds.frontier_parity dds/parity_test.sh 76 300 "parity: 4 episodes identical.*frontier"
  4 ${PROJECT_SOURCE_DIR}/tests/data/parity_2robots_loss25.pbtxt 1 frontier)
mapless_script_test(dds.frontier_team_parity dds/parity_test.sh 77 300 "parity: 2 episodes identical.*frontier"
  2 ${PROJECT_SOURCE_DIR}/tests/data/frontier_4robots_delay.pbtxt 1 frontier "--map-history 1 --map-keyframe-ticks 20")
# A recurrent actor (a GRU core) with range sectors, trained in one process: the same episodes over
# DDS, one environment per agent and three in batches.
mapless_script_test(dds.recurrent_parity dds/recurrent_parity_test.sh 59 300 "parity: 4 episodes identical" 4)
mapless_script_test(dds.recurrent_batched_parity dds/recurrent_parity_test.sh 60 300 "parity: 9 episodes identical.*3 environment" 9 3)
mapless_script_test(dds.point_encoder_parity dds/recurrent_parity_test.sh 68 300 "parity: 4 episodes identical" 4 1 points)
mapless_script_test(dds.agent_killed_and_restarted dds/agent_fault_test.sh 12 300 "faults: simulator survived the killed agent")
mapless_script_test(dds.distributed_training_return_rises dds/train_test.sh 13 600 "distributed training: both robots' returns rose")
mapless_script_test(dds.distributed_shared_training dds/train_shared_test.sh 57 600 "distributed shared training: both robots' returns rose")
mapless_script_test(dds.distributed_centralised_critic dds/train_shared_test.sh 58 600
  "distributed centralised critic: the critic takes [0-9]+ inputs" central)
mapless_script_test(dds.distributed_recurrent_training dds/train_shared_test.sh 61 600
  "distributed recurrent training: both robots' returns rose" recurrent)
mapless_script_test(dds.distributed_recurrent_training_with_late_moves dds/train_shared_test.sh 64 600
  "late moves: the agents dropped [0-9]+ transitions" late)
mapless_script_test(dds.distributed_point_encoder_training dds/train_shared_test.sh 67 600
  "distributed point-encoder training: both robots' returns rose" points)
mapless_script_test(dds.distributed_training_with_policy_lag dds/train_shared_test.sh 62 600
  "distributed training with policy lag: both robots' returns rose" lag)
mapless_script_test(dds.loss_measured_per_link dds/loss_measured_test.sh 14 600 "loss per link \\(model\\): within 2 points"
  model 80)
mapless_script_test(dds.transport_loss_measured_per_link dds/loss_measured_test.sh 15 900 "loss per link \\(transport\\): within 2 points"
  transport 80)
mapless_script_test(dds.several_hosts_in_network_namespaces dds/netns_test.sh 16 300 "several hosts: simulator and two agents|SKIPPED: cannot create network namespaces")
mapless_script_test(dds.discovery_server_profile dds/discovery_server_test.sh 17 300 "discovery server: 3 episodes")
set_tests_properties(dds.discovery_server_profile PROPERTIES RUN_SERIAL TRUE)

if(MAPLESS_FUZZ)
  add_subdirectory(fuzz)
endif()

# The Python module (python/): the PettingZoo Parallel API's rules, episodes equal to mapless eval's
# records, the batched environment, policy files and bad input, under Debian's interpreter.
if(MAPLESS_PYTHON_BUILT)
  add_test(NAME python.module COMMAND ${MAPLESS_PYTHON_EXECUTABLE} -m unittest -v test_mapless
           WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/python)
  set_tests_properties(python.module PROPERTIES LABELS python TIMEOUT 300
    ENVIRONMENT "PYTHONPATH=${CMAKE_BINARY_DIR}/python;MAPLESS_BIN=${CMAKE_BINARY_DIR}/bin;MAPLESS_ROOT=${PROJECT_SOURCE_DIR}"
    PASS_REGULAR_EXPRESSION "Ran [0-9]+ tests.*OK")
  add_test(NAME python.ppo_example_learns_the_simple_room COMMAND ${MAPLESS_PYTHON_EXECUTABLE} -m unittest -v test_ppo_example
           WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/python)
  set_tests_properties(python.ppo_example_learns_the_simple_room PROPERTIES LABELS python TIMEOUT 600
    ENVIRONMENT "PYTHONPATH=${CMAKE_BINARY_DIR}/python;MAPLESS_BIN=${CMAKE_BINARY_DIR}/bin;MAPLESS_ROOT=${PROJECT_SOURCE_DIR}"
    PASS_REGULAR_EXPRESSION "Ran 1 test.*OK")
endif()
