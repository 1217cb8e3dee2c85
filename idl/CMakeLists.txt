# Schemas: Protobuf (config, checkpoints, records). DDS .idl files join later.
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
target_include_directories(mapless_proto PUBLIC ${CMAKE_CURRENT_BINARY_DIR})
target_link_libraries(mapless_proto PUBLIC protobuf::libprotobuf)
