#include "mapless/trainer/tensorboard.hpp"

#include <gtest/gtest.h>

#include <filesystem>

#include "tensorboard_event.pb.h"
#include "test_maps.hpp"

namespace mapless {
namespace {

TEST(Crc32c, MatchesTheStandardCheckValues) {
  EXPECT_EQ(crc32c("123456789"), 0xe3069283u);  // the CRC-32C check value
  EXPECT_EQ(crc32c(""), 0u);
  EXPECT_EQ(crc32c(std::string(32, '\0')), 0x8a9136aau);  // RFC 3720 B.4: 32 bytes of zeros
  EXPECT_EQ(crc32c("6789", crc32c("12345")), crc32c("123456789"));
}

TEST(TfRecord, FrameIsLengthCrcDataCrc) {
  const std::string f = tfrecord_frame("abc");
  ASSERT_EQ(f.size(), 8u + 4u + 3u + 4u);
  EXPECT_EQ(static_cast<unsigned char>(f[0]), 3u);
  for (int i = 1; i < 8; ++i) EXPECT_EQ(f[static_cast<size_t>(i)], '\0');
  EXPECT_EQ(f.substr(12, 3), "abc");
}

TEST(TensorBoardWriter, WritesAFileVersionThenScalarsThatReadBack) {
  const auto dir = test::temp_dir();
  std::string path;
  {
    TensorBoardWriter w(dir + "/tb");
    path = w.path();
    ASSERT_TRUE(w.add_scalar("charts/exploration_rate", 0.5, 10).is_ok());
    ASSERT_TRUE(w.add_scalar("losses/entropy", 1.25, 20).is_ok());
  }
  EXPECT_EQ(std::filesystem::path(path).filename().string().rfind("events.out.tfevents.", 0), 0u);
  auto records = read_tfrecords(path);
  ASSERT_TRUE(records.ok()) << records.status().message();
  ASSERT_EQ(records->size(), 3u);
  tensorboard::Event first, second, third;
  ASSERT_TRUE(first.ParseFromString((*records)[0]));
  EXPECT_EQ(first.file_version(), "brain.Event:2");
  ASSERT_TRUE(second.ParseFromString((*records)[1]));
  EXPECT_EQ(second.step(), 10);
  EXPECT_EQ(second.summary().value(0).tag(), "charts/exploration_rate");
  EXPECT_FLOAT_EQ(second.summary().value(0).simple_value(), 0.5f);
  ASSERT_TRUE(third.ParseFromString((*records)[2]));
  EXPECT_FLOAT_EQ(third.summary().value(0).simple_value(), 1.25f);
  // A flipped byte is caught by the CRC.
  auto bytes = test::read_file(path);
  bytes[bytes.size() - 6] ^= 1;
  test::write_file(dir + "/bad", bytes);
  EXPECT_FALSE(read_tfrecords(dir + "/bad").ok());
}

}  // namespace
}  // namespace mapless
