# mapless_dds: the DDS shell. Types generated from idl/mapless_dds.idl by fastddsgen at build
# time, the participant owner, QoS and profiles. The world and exploration cores never see it.
find_package(fastcdr REQUIRED)
find_package(fastrtps REQUIRED)
find_program(FASTDDSGEN fastddsgen REQUIRED)

set(MAPLESS_DDS_GEN ${CMAKE_CURRENT_BINARY_DIR}/generated)
set(MAPLESS_DDS_IDL ${PROJECT_SOURCE_DIR}/idl/mapless_dds.idl)
set(MAPLESS_DDS_GEN_SOURCES
  ${MAPLESS_DDS_GEN}/mapless_dds.cxx
  ${MAPLESS_DDS_GEN}/mapless_ddsPubSubTypes.cxx)
add_custom_command(
  OUTPUT ${MAPLESS_DDS_GEN_SOURCES} ${MAPLESS_DDS_GEN}/mapless_dds.h ${MAPLESS_DDS_GEN}/mapless_ddsPubSubTypes.h
  COMMAND ${CMAKE_COMMAND} -E make_directory ${MAPLESS_DDS_GEN}
  COMMAND ${FASTDDSGEN} -replace -d ${MAPLESS_DDS_GEN} ${MAPLESS_DDS_IDL}
  DEPENDS ${MAPLESS_DDS_IDL}
  COMMENT "fastddsgen idl/mapless_dds.idl"
  VERBATIM)

# The ROS 2 messages of `mapless-agent --ros2` (idl/ros2_messages.idl, already in ROS 2's DDS spelling).
set(MAPLESS_ROS2_IDL ${PROJECT_SOURCE_DIR}/idl/ros2_messages.idl)
set(MAPLESS_ROS2_GEN_SOURCES ${MAPLESS_DDS_GEN}/ros2_messages.cxx ${MAPLESS_DDS_GEN}/ros2_messagesPubSubTypes.cxx)
add_custom_command(
  OUTPUT ${MAPLESS_ROS2_GEN_SOURCES} ${MAPLESS_DDS_GEN}/ros2_messages.h ${MAPLESS_DDS_GEN}/ros2_messagesPubSubTypes.h
  COMMAND ${CMAKE_COMMAND} -E make_directory ${MAPLESS_DDS_GEN}
  COMMAND ${FASTDDSGEN} -replace -d ${MAPLESS_DDS_GEN} ${MAPLESS_ROS2_IDL}
  DEPENDS ${MAPLESS_ROS2_IDL}
  COMMENT "fastddsgen idl/ros2_messages.idl"
  VERBATIM)

add_library(mapless_dds_types STATIC ${MAPLESS_DDS_GEN_SOURCES} ${MAPLESS_ROS2_GEN_SOURCES})
target_include_directories(mapless_dds_types PUBLIC ${MAPLESS_DDS_GEN})
target_link_libraries(mapless_dds_types PUBLIC fastrtps fastcdr)

# The DDS base: participant owner, profiles, QoS, sample checks, the options every process takes. Needs no core but common, so the
# ThreadSanitizer build (deploy/sanitize.sh) is small.
add_library(mapless_dds_core STATIC
  src/participant.cpp
  src/process.cpp
  src/qos.cpp
  src/sample_check.cpp
)
target_include_directories(mapless_dds_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_compile_definitions(mapless_dds_core PRIVATE MAPLESS_DEFAULT_PROFILE_DIR="${PROJECT_SOURCE_DIR}/deploy/profiles")
target_link_libraries(mapless_dds_core PUBLIC mapless_common mapless_dds_types fastrtps PRIVATE mapless_warnings)

# The agent process's app: the exploration module and a policy over DDS. Needs neither the
# simulator nor the trainer, so that an inference-only build for a board (MAPLESS_AGENT_ONLY) is small.
add_library(mapless_dds_agent STATIC
  src/agent_app.cpp
  src/agent_main.cpp
  src/agent_receive.cpp
  src/agent_tick.cpp
  src/ros2_agent.cpp
  src/rollout_builder.cpp
  src/seen_wire.cpp
)
target_link_libraries(mapless_dds_agent PUBLIC mapless_dds_core mapless_agent PRIVATE mapless_warnings)
target_sources(mapless_dds_agent PRIVATE src/agent_frontier.cpp)
if(NOT MAPLESS_AGENT_ONLY)
  # The frontier baseline's robot (mapless-agent --baseline frontier) keeps a grid: the trainer's
  # FrontierRobot, left out of an inference-only build for a board.
  target_sources(mapless_dds_agent PRIVATE src/map_wire.cpp)
  target_link_libraries(mapless_dds_agent PUBLIC mapless_trainer)
  target_compile_definitions(mapless_dds_agent PUBLIC MAPLESS_AGENT_FRONTIER=1)
endif()

# Thin mains of the processes live in their folders; targets are declared here, once the shell exists.
add_executable(mapless-agent ${PROJECT_SOURCE_DIR}/agent/main.cpp)
target_link_libraries(mapless-agent PRIVATE mapless_dds_agent mapless_warnings)

if(NOT MAPLESS_AGENT_ONLY)
  # The simulator's and the trainer's apps around their cores.
  add_library(mapless_dds STATIC
    src/sim_app.cpp
    src/trainer_app.cpp
  )
  target_link_libraries(mapless_dds PUBLIC mapless_dds_agent mapless_trainer PRIVATE mapless_warnings)
  add_executable(mapless-sim ${PROJECT_SOURCE_DIR}/simulator/main.cpp)
  target_link_libraries(mapless-sim PRIVATE mapless_dds mapless_warnings)
  add_executable(mapless-trainer ${PROJECT_SOURCE_DIR}/trainer/main.cpp)
  target_link_libraries(mapless-trainer PRIVATE mapless_dds mapless_warnings)
  # The viewer's app: DDS readers around the view library (scene, MCAP, Foxglove WebSocket server).
  add_library(mapless_dds_view STATIC src/view_app.cpp)
  target_link_libraries(mapless_dds_view PUBLIC mapless_dds_core mapless_view PRIVATE mapless_warnings)
  add_executable(mapless-view ${PROJECT_SOURCE_DIR}/view/main.cpp)
  target_link_libraries(mapless-view PRIVATE mapless_dds_view mapless_warnings)
endif()
