// libFuzzer target: the experiment config parser and its validation (text-format Protobuf).
#include <cstddef>
#include <cstdint>
#include <string>

#include "mapless/common/config.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  auto e = mapless::parse_experiment(text, "fuzz.pbtxt");
  if (!e.ok()) {
    if (e.status().message().find("fuzz.pbtxt") == std::string::npos) __builtin_trap();  // names the file
    return 0;
  }
  auto s = mapless::validate_experiment(e.value(), "fuzz.pbtxt");
  if (!s.is_ok() && s.message().find("fuzz.pbtxt") == std::string::npos) __builtin_trap();
  return 0;
}
