// The MCAP writer: the file's layout read back record by record, its CRCs, its summary and
// chunk indexes, and what happens on bad use. (tests/node/mcap_check.js reads it with @mcap/core.)
#include "mapless/view/mcap_writer.hpp"

#include <gtest/gtest.h>
#include <zlib.h>

#include <cstring>
#include <filesystem>

#include "test_maps.hpp"

namespace mapless::view {
namespace {

std::uint64_t u64(const std::string& b, size_t at) {
  std::uint64_t v = 0;
  for (int i = 7; i >= 0; --i) v = (v << 8) | static_cast<std::uint8_t>(b[at + static_cast<size_t>(i)]);
  return v;
}
std::uint32_t u32(const std::string& b, size_t at) { return static_cast<std::uint32_t>(u64(b + std::string(4, '\0'), at) & 0xFFFFFFFFU); }
std::uint32_t crc_of(const std::string& b, size_t from, size_t to) {
  return static_cast<std::uint32_t>(crc32(0, reinterpret_cast<const Bytef*>(b.data() + from), static_cast<uInt>(to - from)));
}

struct Record {
  std::uint8_t op;
  size_t at;  // offset of the opcode
  size_t content;
  std::uint64_t length;
};

// The records of the data section (magic to Data End included).
std::vector<Record> records(const std::string& b, size_t from, size_t to) {
  std::vector<Record> out;
  size_t at = from;
  while (at < to) {
    Record r{static_cast<std::uint8_t>(b[at]), at, at + 9, u64(b, at + 1)};
    out.push_back(r);
    at = r.content + r.length;
  }
  return out;
}

std::span<const std::uint8_t> bytes(const std::string& s) { return {reinterpret_cast<const std::uint8_t*>(s.data()), s.size()}; }

TEST(McapWriter, FileHasMagicRecordsIndexesSummaryAndValidCrcs) {
  const std::string path = test::temp_dir() + "/a.mcap";
  {
    McapWriter w(path, "", 1024);  // small chunks: several of them
    const auto schema = w.add_schema("test.Msg", "jsonschema", bytes("{}"));
    const auto a = w.add_channel(schema, "/a", "json");
    const auto c = w.add_channel(schema, "/c", "json");
    for (int i = 0; i < 100; ++i) ASSERT_TRUE(w.write(i % 3 ? a : c, 1000u + i, 1000u + i, bytes("{\"i\":" + std::to_string(i) + "}")).is_ok());
    EXPECT_FALSE(std::filesystem::exists(path)) << "the file appears only when it is whole";
    EXPECT_TRUE(std::filesystem::exists(path + ".partial"));
    ASSERT_TRUE(w.close().is_ok());
    EXPECT_EQ(w.message_count(), 100u);
  }
  EXPECT_FALSE(std::filesystem::exists(path + ".partial"));
  const std::string b = test::read_file(path);
  ASSERT_GT(b.size(), 16u);
  const std::string magic("\x89MCAP0\r\n", 8);
  EXPECT_EQ(b.substr(0, 8), magic);
  EXPECT_EQ(b.substr(b.size() - 8), magic);
  // Footer: opcode 0x02, then summary_start, summary_offset_start and the summary CRC.
  const size_t footer = b.size() - 8 - (1 + 8 + 20);
  ASSERT_EQ(static_cast<std::uint8_t>(b[footer]), 0x02);
  const std::uint64_t summary_start = u64(b, footer + 9), summary_offset_start = u64(b, footer + 17);
  EXPECT_EQ(u32(b, footer + 25), crc_of(b, summary_start, footer + 25));
  // Data section: header first, chunks each followed by message indexes, then Data End with the CRC of all before it.
  const auto data = records(b, 8, summary_start);
  ASSERT_GE(data.size(), 3u);
  EXPECT_EQ(data.front().op, 0x01);
  EXPECT_EQ(data.back().op, 0x0F);
  EXPECT_EQ(u32(b, data.back().content), crc_of(b, 0, data.back().at));
  int chunks = 0;
  std::uint64_t messages = 0;
  for (const auto& r : data) {
    if (r.op != 0x06) continue;
    ++chunks;
    const std::uint64_t size = u64(b, r.content + 16);
    const std::uint32_t crc = u32(b, r.content + 24);
    const std::uint32_t compression_len = u32(b, r.content + 28);
    EXPECT_EQ(compression_len, 0u) << "stored uncompressed";
    const size_t inner = r.content + 32 + compression_len + 8;
    EXPECT_EQ(u64(b, r.content + 32), size);
    EXPECT_EQ(crc, crc_of(b, inner, inner + size));
    for (const auto& m : records(b, inner, inner + size)) messages += m.op == 0x05;
  }
  EXPECT_GE(chunks, 2);
  EXPECT_EQ(messages, 100u);
  // Summary: schemas, channels, statistics and chunk indexes, each group named by a summary offset.
  const auto summary = records(b, summary_start, summary_offset_start);
  int chunk_indexes = 0;
  for (const auto& r : summary) {
    if (r.op == 0x0B) {
      EXPECT_EQ(u64(b, r.content), 100u) << "statistics: message count";
    }
    if (r.op == 0x08) {
      ++chunk_indexes;
      const std::uint64_t at = u64(b, r.content + 16);
      EXPECT_EQ(static_cast<std::uint8_t>(b[at]), 0x06) << "a chunk index points at its chunk";
    }
  }
  EXPECT_EQ(chunk_indexes, chunks);
  const auto offsets = records(b, summary_offset_start, footer);
  EXPECT_EQ(offsets.size(), 4u);
  for (const auto& r : offsets) {
    EXPECT_EQ(r.op, 0x0E);
    EXPECT_EQ(static_cast<std::uint8_t>(b[u64(b, r.content + 1)]), static_cast<std::uint8_t>(b[r.content]))
        << "each group starts with a record of its kind";
  }
}

TEST(McapWriter, RefusesUnknownChannelAndWritesAfterClose) {
  const std::string path = test::temp_dir() + "/b.mcap";
  McapWriter w(path);
  const auto ch = w.add_channel(0, "/x", "json");
  EXPECT_EQ(w.write(static_cast<std::uint16_t>(ch + 1), 1, 1, bytes("{}")).code(), Status::Code::kInvalidArgument);
  ASSERT_TRUE(w.write(ch, 1, 1, bytes("{}")).is_ok());
  ASSERT_TRUE(w.close().is_ok());
  EXPECT_TRUE(w.close().is_ok()) << "close is idempotent";
  EXPECT_EQ(w.write(ch, 2, 2, bytes("{}")).code(), Status::Code::kFailedPrecondition);
}

TEST(McapWriter, UnwritableFolderIsABuildErrorNamingTheFile) {
  try {
    McapWriter w("/proc/no/such/dir/c.mcap");
    FAIL() << "expected BuildError";
  } catch (const BuildError& e) {
    EXPECT_NE(std::string(e.what()).find("/proc/no/such/dir/c.mcap"), std::string::npos) << e.what();
  }
}

TEST(McapWriter, EmptyFileIsStillWhole) {
  const std::string path = test::temp_dir() + "/d.mcap";
  McapWriter w(path);
  ASSERT_TRUE(w.close().is_ok());
  const std::string b = test::read_file(path);
  EXPECT_EQ(b.substr(b.size() - 8), std::string("\x89MCAP0\r\n", 8));
}

}  // namespace
}  // namespace mapless::view
