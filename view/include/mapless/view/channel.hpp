#pragma once
// Channels and encoded messages, shared by the scene encoder, the MCAP writer's users and the
// WebSocket server. C++17 on purpose: the server's file is compiled as C++17 (websocketpp 0.8).

#include <cstdint>
#include <string>
#include <vector>

namespace mapless::view {

/// A channel as MCAP and the Foxglove WebSocket protocol describe it.
struct ChannelInfo {
  std::string topic;
  std::string message_encoding;  // "protobuf" or "json"
  std::string schema_name;       // "foxglove.Grid", ...
  std::string schema_encoding;   // "protobuf" (a FileDescriptorSet) or "jsonschema"
  std::vector<std::uint8_t> schema;
};

/// One encoded message of a channel (index into SceneEncoder::channels()).
struct EncodedMessage {
  std::uint16_t channel = 0;
  std::uint64_t time_ns = 0;
  std::string data;
};

}  // namespace mapless::view
