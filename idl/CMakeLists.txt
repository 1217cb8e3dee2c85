# Schemas: Protobuf (config, checkpoints, records) and the DDS types (mapless_dds.idl, built in dds/).
add_library(mapless_proto STATIC)
set(MAPLESS_PROTOS
  ${CMAKE_CURRENT_SOURCE_DIR}/mapless_config.proto
  ${CMAKE_CURRENT_SOURCE_DIR}/mapless_record.proto
  ${CMAKE_CURRENT_SOURCE_DIR}/mapless_checkpoint.proto
  ${CMAKE_CURRENT_SOURCE_DIR}/tensorboard_event.proto
)
target_sources(mapless_proto PRIVATE ${MAPLESS_PROTOS})
protobuf_generate(TARGET mapless_proto
  PROTOS ${MAPLESS_PROTOS}
  IMPORT_DIRS ${CMAKE_CURRENT_SOURCE_DIR}
  PROTOC_OUT_DIR ${CMAKE_CURRENT_BINARY_DIR})
target_include_directories(mapless_proto PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_BINARY_DIR}> $<INSTALL_INTERFACE:include/mapless/proto>)
target_link_libraries(mapless_proto PUBLIC protobuf::libprotobuf)

# The configuration reference (docs/configuration.md) is generated from the schema's comments:
# protoc keeps them in a descriptor set with source info, mapless_config_doc writes the page.
if(NOT MAPLESS_AGENT_ONLY)
  set(MAPLESS_CONFIG_DESC ${CMAKE_CURRENT_BINARY_DIR}/mapless_config.desc)
  add_custom_command(OUTPUT ${MAPLESS_CONFIG_DESC}
    COMMAND protobuf::protoc --include_source_info --descriptor_set_out=${MAPLESS_CONFIG_DESC}
            -I${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/mapless_config.proto
    DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/mapless_config.proto
    COMMENT "Descriptor set of mapless_config.proto with its comments")
  add_executable(mapless_config_doc config_doc.cpp ${MAPLESS_CONFIG_DESC})
  target_link_libraries(mapless_config_doc PRIVATE protobuf::libprotobuf mapless_warnings)
endif()

# Foxglove's well-known message schemas (idl/foxglove/), for the views of a run (view/).
if(NOT MAPLESS_AGENT_ONLY)
  add_library(mapless_foxglove_proto STATIC)
  set(MAPLESS_FOXGLOVE_PROTOS
    ${CMAKE_CURRENT_SOURCE_DIR}/foxglove/geometry.proto
    ${CMAKE_CURRENT_SOURCE_DIR}/foxglove/Grid.proto
    ${CMAKE_CURRENT_SOURCE_DIR}/foxglove/LaserScan.proto
    ${CMAKE_CURRENT_SOURCE_DIR}/foxglove/FrameTransform.proto
    ${CMAKE_CURRENT_SOURCE_DIR}/foxglove/SceneUpdate.proto
  )
  target_sources(mapless_foxglove_proto PRIVATE ${MAPLESS_FOXGLOVE_PROTOS})
  protobuf_generate(TARGET mapless_foxglove_proto
    PROTOS ${MAPLESS_FOXGLOVE_PROTOS}
    IMPORT_DIRS ${CMAKE_CURRENT_SOURCE_DIR}
    PROTOC_OUT_DIR ${CMAKE_CURRENT_BINARY_DIR})
  target_include_directories(mapless_foxglove_proto PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_BINARY_DIR}>)
  target_link_libraries(mapless_foxglove_proto PUBLIC protobuf::libprotobuf)
endif()

# ONNX's model format (idl/onnx/onnx.proto, vendored): policies written as ONNX models.
if(NOT MAPLESS_AGENT_ONLY)
  add_library(mapless_onnx_proto STATIC)
  target_sources(mapless_onnx_proto PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/onnx/onnx.proto)
  protobuf_generate(TARGET mapless_onnx_proto
    PROTOS ${CMAKE_CURRENT_SOURCE_DIR}/onnx/onnx.proto
    IMPORT_DIRS ${CMAKE_CURRENT_SOURCE_DIR}
    PROTOC_OUT_DIR ${CMAKE_CURRENT_BINARY_DIR})
  target_include_directories(mapless_onnx_proto PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_BINARY_DIR}>)
  target_link_libraries(mapless_onnx_proto PUBLIC protobuf::libprotobuf)
endif()
