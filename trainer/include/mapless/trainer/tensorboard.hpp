#pragma once
// TensorBoard event files without TensorFlow: Event/Summary records (idl/tensorboard_event.proto)
// in TFRecord framing (length, masked CRC32C of the length, data, masked CRC32C of the data).

#include <cstdint>
#include <cstdio>
#include <string>
#include <string_view>
#include <vector>

#include "mapless/common/status.hpp"

namespace mapless {

/// CRC-32C (Castagnoli) of `data`, continuing from `crc` (0 to start).
std::uint32_t crc32c(std::string_view data, std::uint32_t crc = 0);

/// TFRecord's masking of a CRC: rotate right by 15 and add 0xa282ead8.
constexpr std::uint32_t mask_crc(std::uint32_t crc) { return ((crc >> 15) | (crc << 17)) + 0xa282ead8u; }

/// Frames one record as TFRecord does.
std::string tfrecord_frame(std::string_view data);

/// Reads back every record of a TFRecord file, checking both CRCs of each (for tests and tools).
Result<std::vector<std::string>> read_tfrecords(const std::string& path);

/// Appends scalar summaries to `events.out.tfevents.<seconds>.mapless` in a folder.
class TensorBoardWriter {
 public:
  /// Opens a new event file in `dir` (created if missing); throws BuildError if it cannot.
  explicit TensorBoardWriter(const std::string& dir);
  ~TensorBoardWriter();
  TensorBoardWriter(const TensorBoardWriter&) = delete;
  TensorBoardWriter& operator=(const TensorBoardWriter&) = delete;

  /// Writes one scalar at `step`.
  Status add_scalar(const std::string& tag, double value, std::int64_t step);
  /// Pushes buffered records to the file.
  Status flush();
  const std::string& path() const { return path_; }

 private:
  Status write_event(const std::string& bytes);
  std::string path_;
  std::FILE* file_ = nullptr;
};

}  // namespace mapless
