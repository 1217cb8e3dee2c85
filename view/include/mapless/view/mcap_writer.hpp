#pragma once
// An MCAP writer (https://mcap.dev/spec, format version 0): chunked, with a message index per
// channel after each chunk and a summary section (schemas, channels, statistics, chunk indexes,
// summary offsets), so that readers open the file as indexed. CRC32 from zlib. Chunks are stored
// uncompressed (compression ""), which every MCAP reader accepts.
//
// The file is written as PATH.partial and renamed to PATH by close(): a run that dies leaves no
// file at PATH that looks whole.

#include <cstdint>
#include <cstdio>
#include <map>
#include <span>
#include <string>
#include <vector>

#include "mapless/common/status.hpp"
#include "mapless/view/channel.hpp"

namespace mapless::view {

/// Writes one MCAP file. Not thread-safe: one writer per thread.
class McapWriter {
 public:
  /// Opens PATH.partial for writing and writes the header (`profile`, e.g. "" or "ros2"). Throws
  /// BuildError naming the file if it cannot be created. `chunk_bytes`: a chunk is closed when its
  /// records reach this size.
  explicit McapWriter(const std::string& path, const std::string& profile = "", std::size_t chunk_bytes = 1 << 20);
  ~McapWriter();
  McapWriter(const McapWriter&) = delete;
  McapWriter& operator=(const McapWriter&) = delete;

  /// Registers a schema (name, encoding such as "protobuf" or "jsonschema", data) and returns its id (>= 1).
  std::uint16_t add_schema(const std::string& name, const std::string& encoding, std::span<const std::uint8_t> data);
  /// Registers a channel on a schema (0: none) and returns its id.
  std::uint16_t add_channel(std::uint16_t schema_id, const std::string& topic, const std::string& message_encoding,
                            const std::map<std::string, std::string>& metadata = {});

  /// Appends a message; times in nanoseconds. Fails on an unknown channel or a write error.
  Status write(std::uint16_t channel_id, std::uint64_t log_time_ns, std::uint64_t publish_time_ns,
               std::span<const std::uint8_t> data);

  /// Writes the last chunk, the summary and the footer, then renames PATH.partial to PATH.
  /// Idempotent; the destructor calls it if it was not called (and drops its status).
  Status close();

  std::uint64_t message_count() const { return message_count_; }
  const std::string& path() const { return path_; }

 private:
  struct Schema {
    std::string name, encoding;
    std::vector<std::uint8_t> data;
  };
  struct Channel {
    std::uint16_t schema_id;
    std::string topic, message_encoding;
    std::map<std::string, std::string> metadata;
  };
  struct ChunkIndex {
    std::uint64_t start_ns, end_ns, offset, length, index_length, size;
    std::map<std::uint16_t, std::uint64_t> index_offsets;
  };

  Status flush_chunk();
  Status put(const std::vector<std::uint8_t>& bytes);

  std::string path_, partial_;
  std::FILE* file_ = nullptr;
  std::size_t chunk_bytes_;
  std::uint64_t offset_ = 0;       // bytes written to the file
  std::uint32_t data_crc_ = 0;     // CRC32 of the data section so far
  bool in_summary_ = false;        // past the data section: data_crc_ is final
  std::vector<Schema> schemas_;    // id = index + 1
  std::vector<Channel> channels_;  // id = index
  std::vector<bool> schema_in_chunk_, channel_in_chunk_;
  std::vector<std::uint8_t> chunk_;  // records of the open chunk
  std::map<std::uint16_t, std::vector<std::pair<std::uint64_t, std::uint64_t>>> chunk_index_;  // log time, offset
  std::uint64_t chunk_start_ns_ = 0, chunk_end_ns_ = 0;
  std::vector<ChunkIndex> chunk_indexes_;
  std::map<std::uint16_t, std::uint64_t> channel_counts_;
  std::map<std::uint16_t, std::uint32_t> sequence_;
  std::uint64_t message_count_ = 0, start_ns_ = 0, end_ns_ = 0;
  bool closed_ = false;
  Status error_;
};

/// Registers `channels` on a writer that has none yet, in order (channel id = index), one schema
/// per distinct schema name.
void add_channels(McapWriter& writer, const std::vector<ChannelInfo>& channels);
/// Writes encoded messages (log and publish time = their time_ns).
Status write_messages(McapWriter& writer, const std::vector<EncodedMessage>& messages);

}  // namespace mapless::view
