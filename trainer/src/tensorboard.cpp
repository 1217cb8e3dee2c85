#include "mapless/trainer/tensorboard.hpp"

#include <array>
#include <chrono>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "tensorboard_event.pb.h"

namespace mapless {
namespace {

constexpr std::array<std::uint32_t, 256> make_crc_table() {
  std::array<std::uint32_t, 256> t{};
  for (std::uint32_t i = 0; i < 256; ++i) {
    std::uint32_t c = i;
    for (int k = 0; k < 8; ++k) c = (c & 1u) ? (c >> 1) ^ 0x82f63b78u : c >> 1;
    t[i] = c;
  }
  return t;
}
constexpr auto kCrcTable = make_crc_table();

void put_le(std::string& out, std::uint64_t v, int bytes) {
  for (int i = 0; i < bytes; ++i) out.push_back(static_cast<char>((v >> (8 * i)) & 0xffu));
}

std::uint64_t get_le(const char* p, int bytes) {
  std::uint64_t v = 0;
  for (int i = bytes - 1; i >= 0; --i) v = (v << 8) | static_cast<unsigned char>(p[i]);
  return v;
}

double now_s() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

}  // namespace

std::uint32_t crc32c(std::string_view data, std::uint32_t crc) {
  crc = ~crc;
  for (char ch : data) crc = kCrcTable[(crc ^ static_cast<unsigned char>(ch)) & 0xffu] ^ (crc >> 8);
  return ~crc;
}

std::string tfrecord_frame(std::string_view data) {
  std::string out;
  out.reserve(data.size() + 16);
  put_le(out, data.size(), 8);
  put_le(out, mask_crc(crc32c(out)), 4);
  out.append(data);
  put_le(out, mask_crc(crc32c(data)), 4);
  return out;
}

Result<std::vector<std::string>> read_tfrecords(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return Status::not_found(path + ": cannot open");
  std::ostringstream os;
  os << in.rdbuf();
  const std::string s = os.str();
  std::vector<std::string> records;
  size_t pos = 0;
  while (pos < s.size()) {
    if (s.size() - pos < 12) return Status::invalid_argument(path + ": truncated record header at byte " + std::to_string(pos));
    const std::uint64_t len = get_le(s.data() + pos, 8);
    if (mask_crc(crc32c(std::string_view(s.data() + pos, 8))) != get_le(s.data() + pos + 8, 4)) {
      return Status::invalid_argument(path + ": bad length CRC at byte " + std::to_string(pos));
    }
    if (s.size() - pos - 12 < len + 4) return Status::invalid_argument(path + ": truncated record at byte " + std::to_string(pos));
    const std::string_view data(s.data() + pos + 12, len);
    if (mask_crc(crc32c(data)) != get_le(s.data() + pos + 12 + len, 4)) {
      return Status::invalid_argument(path + ": bad data CRC at byte " + std::to_string(pos));
    }
    records.emplace_back(data);
    pos += 12 + len + 4;
  }
  return records;
}

TensorBoardWriter::TensorBoardWriter(const std::string& dir) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw BuildError(dir + ": cannot create TensorBoard folder: " + ec.message());
  path_ = (std::filesystem::path(dir) / ("events.out.tfevents." + std::to_string(static_cast<long long>(now_s())) + ".mapless")).string();
  file_ = std::fopen(path_.c_str(), "wb");
  if (!file_) throw BuildError(path_ + ": cannot create event file: " + std::strerror(errno));
  tensorboard::Event e;
  e.set_wall_time(now_s());
  e.set_file_version("brain.Event:2");
  throw_if_error(write_event(e.SerializeAsString()));
  throw_if_error(flush());
}

TensorBoardWriter::~TensorBoardWriter() {
  if (file_) std::fclose(file_);
}

Status TensorBoardWriter::write_event(const std::string& bytes) {
  const std::string framed = tfrecord_frame(bytes);
  if (std::fwrite(framed.data(), 1, framed.size(), file_) != framed.size()) {
    return Status::io_error(path_ + ": write failed: " + std::strerror(errno));
  }
  return Status::ok();
}

Status TensorBoardWriter::add_scalar(const std::string& tag, double value, std::int64_t step) {
  tensorboard::Event e;
  e.set_wall_time(now_s());
  e.set_step(step);
  auto* v = e.mutable_summary()->add_value();
  v->set_tag(tag);
  v->set_simple_value(static_cast<float>(value));
  return write_event(e.SerializeAsString());
}

Status TensorBoardWriter::flush() {
  if (std::fflush(file_) != 0) return Status::io_error(path_ + ": flush failed: " + std::strerror(errno));
  return Status::ok();
}

}  // namespace mapless
