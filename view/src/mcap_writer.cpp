#include "mapless/view/mcap_writer.hpp"

#include <zlib.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <filesystem>

namespace mapless::view {
namespace {

constexpr std::uint8_t kMagic[8] = {0x89, 'M', 'C', 'A', 'P', '0', '\r', '\n'};
enum Op : std::uint8_t {
  kHeader = 0x01,
  kFooter = 0x02,
  kSchema = 0x03,
  kChannel = 0x04,
  kMessage = 0x05,
  kChunk = 0x06,
  kMessageIndex = 0x07,
  kChunkIndex = 0x08,
  kStatistics = 0x0B,
  kSummaryOffset = 0x0E,
  kDataEnd = 0x0F,
};

// Little-endian field encoders of the MCAP records.
struct Bytes {
  std::vector<std::uint8_t> b;
  template <class T>
  void le(T v) {
    for (std::size_t i = 0; i < sizeof(T); ++i) b.push_back(static_cast<std::uint8_t>(static_cast<std::uint64_t>(v) >> (8 * i)));
  }
  void raw(std::span<const std::uint8_t> s) { b.insert(b.end(), s.begin(), s.end()); }
  void str(const std::string& s) {
    le<std::uint32_t>(static_cast<std::uint32_t>(s.size()));
    b.insert(b.end(), s.begin(), s.end());
  }
  void bytes32(std::span<const std::uint8_t> s) {
    le<std::uint32_t>(static_cast<std::uint32_t>(s.size()));
    raw(s);
  }
};

// One record: opcode, u64 length, content.
std::vector<std::uint8_t> record(std::uint8_t op, const Bytes& content) {
  Bytes r;
  r.le(op);
  r.le<std::uint64_t>(content.b.size());
  r.raw(content.b);
  return std::move(r.b);
}

std::uint32_t crc(std::uint32_t c, std::span<const std::uint8_t> s) {
  return static_cast<std::uint32_t>(crc32(c, s.data(), static_cast<uInt>(s.size())));
}

}  // namespace

McapWriter::McapWriter(const std::string& path, const std::string& profile, std::size_t chunk_bytes)
    : path_(path), partial_(path + ".partial"), chunk_bytes_(std::max<std::size_t>(chunk_bytes, 1024)) {
  const auto parent = std::filesystem::path(path).parent_path();
  std::error_code ec;
  if (!parent.empty()) std::filesystem::create_directories(parent, ec);
  file_ = std::fopen(partial_.c_str(), "wb");
  if (file_ == nullptr) throw BuildError(path + ": cannot create the MCAP file: " + std::strerror(errno));
  data_crc_ = static_cast<std::uint32_t>(crc32(0, nullptr, 0));
  Bytes header;
  header.str(profile);
  header.str("mapless");
  std::vector<std::uint8_t> start(std::begin(kMagic), std::end(kMagic));
  const auto h = record(kHeader, header);
  start.insert(start.end(), h.begin(), h.end());
  if (auto s = put(start); !s.is_ok()) throw BuildError(s.message());
}

McapWriter::~McapWriter() { (void)close(); }

std::uint16_t McapWriter::add_schema(const std::string& name, const std::string& encoding, std::span<const std::uint8_t> data) {
  schemas_.push_back({name, encoding, {data.begin(), data.end()}});
  schema_in_chunk_.push_back(false);
  return static_cast<std::uint16_t>(schemas_.size());
}

std::uint16_t McapWriter::add_channel(std::uint16_t schema_id, const std::string& topic, const std::string& message_encoding,
                                      const std::map<std::string, std::string>& metadata) {
  channels_.push_back({schema_id, topic, message_encoding, metadata});
  channel_in_chunk_.push_back(false);
  return static_cast<std::uint16_t>(channels_.size() - 1);
}

namespace {

Bytes schema_content(std::uint16_t id, const std::string& name, const std::string& encoding, std::span<const std::uint8_t> data) {
  Bytes c;
  c.le(id);
  c.str(name);
  c.str(encoding);
  c.bytes32(data);
  return c;
}

Bytes channel_content(std::uint16_t id, std::uint16_t schema_id, const std::string& topic, const std::string& encoding,
                      const std::map<std::string, std::string>& metadata) {
  Bytes c;
  c.le(id);
  c.le(schema_id);
  c.str(topic);
  c.str(encoding);
  Bytes m;
  for (const auto& [k, v] : metadata) {
    m.str(k);
    m.str(v);
  }
  c.bytes32(m.b);
  return c;
}

}  // namespace

Status McapWriter::write(std::uint16_t channel_id, std::uint64_t log_time_ns, std::uint64_t publish_time_ns,
                         std::span<const std::uint8_t> data) {
  if (closed_) return Status::failed_precondition(path_ + ": the MCAP file is closed");
  if (!error_.is_ok()) return error_;
  if (channel_id >= channels_.size()) return Status::invalid_argument(path_ + ": no channel " + std::to_string(channel_id));
  const auto& ch = channels_[channel_id];
  // A chunk carries the schema and channel records of its messages, so each chunk reads alone.
  if (ch.schema_id != 0 && !schema_in_chunk_[ch.schema_id - 1]) {
    const auto& s = schemas_[ch.schema_id - 1];
    const auto r = record(kSchema, schema_content(ch.schema_id, s.name, s.encoding, s.data));
    chunk_.insert(chunk_.end(), r.begin(), r.end());
    schema_in_chunk_[ch.schema_id - 1] = true;
  }
  if (!channel_in_chunk_[channel_id]) {
    const auto r = record(kChannel, channel_content(channel_id, ch.schema_id, ch.topic, ch.message_encoding, ch.metadata));
    chunk_.insert(chunk_.end(), r.begin(), r.end());
    channel_in_chunk_[channel_id] = true;
  }
  Bytes m;
  m.le(channel_id);
  m.le<std::uint32_t>(sequence_[channel_id]++);
  m.le(log_time_ns);
  m.le(publish_time_ns);
  m.raw(data);
  if (chunk_index_.empty()) chunk_start_ns_ = chunk_end_ns_ = log_time_ns;
  chunk_start_ns_ = std::min(chunk_start_ns_, log_time_ns);
  chunk_end_ns_ = std::max(chunk_end_ns_, log_time_ns);
  chunk_index_[channel_id].emplace_back(log_time_ns, chunk_.size());
  const auto r = record(kMessage, m);
  chunk_.insert(chunk_.end(), r.begin(), r.end());
  if (message_count_ == 0) start_ns_ = end_ns_ = log_time_ns;
  start_ns_ = std::min(start_ns_, log_time_ns);
  end_ns_ = std::max(end_ns_, log_time_ns);
  ++message_count_;
  ++channel_counts_[channel_id];
  if (chunk_.size() >= chunk_bytes_) return flush_chunk();
  return Status::ok();
}

Status McapWriter::put(const std::vector<std::uint8_t>& bytes) {
  if (std::fwrite(bytes.data(), 1, bytes.size(), file_) != bytes.size()) {
    error_ = Status::io_error(partial_ + ": write failed: " + std::strerror(errno));
    return error_;
  }
  offset_ += bytes.size();
  if (!in_summary_) data_crc_ = crc(data_crc_, bytes);
  return Status::ok();
}

Status McapWriter::flush_chunk() {
  if (chunk_index_.empty()) return Status::ok();
  Bytes c;
  c.le(chunk_start_ns_);
  c.le(chunk_end_ns_);
  c.le<std::uint64_t>(chunk_.size());
  c.le<std::uint32_t>(crc(static_cast<std::uint32_t>(crc32(0, nullptr, 0)), chunk_));
  c.str("");
  c.le<std::uint64_t>(chunk_.size());
  c.raw(chunk_);
  const auto chunk_record = record(kChunk, c);
  ChunkIndex index{chunk_start_ns_, chunk_end_ns_, offset_, chunk_record.size(), 0, chunk_.size(), {}};
  std::vector<std::uint8_t> out = chunk_record;
  for (const auto& [channel, entries] : chunk_index_) {
    Bytes mi;
    mi.le(channel);
    Bytes list;
    for (const auto& [time, off] : entries) {
      list.le(time);
      list.le(off);
    }
    mi.bytes32(list.b);
    const auto r = record(kMessageIndex, mi);
    index.index_offsets[channel] = offset_ + out.size();
    index.index_length += r.size();
    out.insert(out.end(), r.begin(), r.end());
  }
  if (auto s = put(out); !s.is_ok()) return s;
  chunk_indexes_.push_back(std::move(index));
  chunk_.clear();
  chunk_index_.clear();
  std::fill(schema_in_chunk_.begin(), schema_in_chunk_.end(), false);
  std::fill(channel_in_chunk_.begin(), channel_in_chunk_.end(), false);
  return Status::ok();
}

Status McapWriter::close() {
  if (closed_) return error_;
  closed_ = true;
  auto finish = [&]() -> Status {
    if (!error_.is_ok()) return error_;
    if (auto s = flush_chunk(); !s.is_ok()) return s;
    Bytes de;
    de.le(data_crc_);
    in_summary_ = true;
    if (auto s = put(record(kDataEnd, de)); !s.is_ok()) return s;

    // Summary section: one group per record kind, each named by a summary offset.
    const std::uint64_t summary_start = offset_;
    std::vector<std::uint8_t> summary;
    struct Group {
      std::uint8_t op;
      std::uint64_t start, length;
    };
    std::vector<Group> groups;
    auto group = [&](std::uint8_t op, const std::vector<std::vector<std::uint8_t>>& records) {
      if (records.empty()) return;
      Group g{op, summary_start + summary.size(), 0};
      for (const auto& r : records) summary.insert(summary.end(), r.begin(), r.end());
      g.length = summary_start + summary.size() - g.start;
      groups.push_back(g);
    };
    std::vector<std::vector<std::uint8_t>> records;
    for (std::size_t i = 0; i < schemas_.size(); ++i) {
      const auto& s = schemas_[i];
      records.push_back(record(kSchema, schema_content(static_cast<std::uint16_t>(i + 1), s.name, s.encoding, s.data)));
    }
    group(kSchema, records);
    records.clear();
    for (std::size_t i = 0; i < channels_.size(); ++i) {
      const auto& ch = channels_[i];
      records.push_back(record(kChannel, channel_content(static_cast<std::uint16_t>(i), ch.schema_id, ch.topic,
                                                         ch.message_encoding, ch.metadata)));
    }
    group(kChannel, records);
    records.clear();
    Bytes st;
    st.le(message_count_);
    st.le<std::uint16_t>(static_cast<std::uint16_t>(schemas_.size()));
    st.le<std::uint32_t>(static_cast<std::uint32_t>(channels_.size()));
    st.le<std::uint32_t>(0);  // attachments
    st.le<std::uint32_t>(0);  // metadata
    st.le<std::uint32_t>(static_cast<std::uint32_t>(chunk_indexes_.size()));
    st.le(start_ns_);
    st.le(end_ns_);
    Bytes counts;
    for (const auto& [channel, count] : channel_counts_) {
      counts.le(channel);
      counts.le(count);
    }
    st.bytes32(counts.b);
    records.push_back(record(kStatistics, st));
    group(kStatistics, records);
    records.clear();
    for (const auto& ci : chunk_indexes_) {
      Bytes c;
      c.le(ci.start_ns);
      c.le(ci.end_ns);
      c.le(ci.offset);
      c.le(ci.length);
      Bytes offsets;
      for (const auto& [channel, off] : ci.index_offsets) {
        offsets.le(channel);
        offsets.le(off);
      }
      c.bytes32(offsets.b);
      c.le(ci.index_length);
      c.str("");
      c.le(ci.size);  // compressed size: stored uncompressed
      c.le(ci.size);
      records.push_back(record(kChunkIndex, c));
    }
    group(kChunkIndex, records);
    const std::uint64_t summary_offset_start = summary_start + summary.size();
    for (const auto& g : groups) {
      Bytes so;
      so.le(g.op);
      so.le(g.start);
      so.le(g.length);
      const auto r = record(kSummaryOffset, so);
      summary.insert(summary.end(), r.begin(), r.end());
    }
    // Footer; its CRC covers the summary up to and including summary_offset_start.
    Bytes footer_head;
    footer_head.le(kFooter);
    footer_head.le<std::uint64_t>(8 + 8 + 4);
    footer_head.le(summary_start);
    footer_head.le(summary_offset_start);
    std::uint32_t summary_crc = crc(static_cast<std::uint32_t>(crc32(0, nullptr, 0)), summary);
    summary_crc = crc(summary_crc, footer_head.b);
    summary.insert(summary.end(), footer_head.b.begin(), footer_head.b.end());
    Bytes tail;
    tail.le(summary_crc);
    tail.raw(kMagic);
    summary.insert(summary.end(), tail.b.begin(), tail.b.end());
    if (auto s = put(summary); !s.is_ok()) return s;
    if (std::fclose(file_) != 0) {
      file_ = nullptr;
      return Status::io_error(partial_ + ": close failed: " + std::strerror(errno));
    }
    file_ = nullptr;
    std::error_code ec;
    std::filesystem::rename(partial_, path_, ec);
    if (ec) return Status::io_error(path_ + ": cannot rename " + partial_ + ": " + ec.message());
    return Status::ok();
  };
  error_ = finish();
  if (file_ != nullptr) {
    std::fclose(file_);
    file_ = nullptr;
  }
  return error_;
}

void add_channels(McapWriter& writer, const std::vector<ChannelInfo>& channels) {
  std::map<std::string, std::uint16_t> schema_ids;
  for (const auto& c : channels) {
    auto it = schema_ids.find(c.schema_name);
    if (it == schema_ids.end()) it = schema_ids.emplace(c.schema_name, writer.add_schema(c.schema_name, c.schema_encoding, c.schema)).first;
    writer.add_channel(it->second, c.topic, c.message_encoding);
  }
}

Status write_messages(McapWriter& writer, const std::vector<EncodedMessage>& messages) {
  for (const auto& m : messages) {
    const auto* p = reinterpret_cast<const std::uint8_t*>(m.data.data());
    if (auto s = writer.write(m.channel, m.time_ns, m.time_ns, {p, m.data.size()}); !s.is_ok()) return s;
  }
  return Status::ok();
}

}  // namespace mapless::view
