// libFuzzer target: the ASCII map parser. A map it accepts must survive to_ascii and every
// symmetry: parse(to_ascii(m)) == m, and the 8 transforms keep the cell counts.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "mapless/simulator/grid_map.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  auto map = mapless::parse_ascii_map(text, "fuzz");
  if (!map.ok()) {
    if (map.status().message().empty()) __builtin_trap();  // every refusal says why
    return 0;
  }
  auto again = mapless::parse_ascii_map(mapless::to_ascii(map.value()), "fuzz-again");
  if (!again.ok() || again->occupied != map->occupied || again->width != map->width) __builtin_trap();
  for (int s = 0; s < 8; ++s) {
    const auto t = mapless::transformed(map.value(), s);
    if (t.num_cells() != map->num_cells()) __builtin_trap();
  }
  return 0;
}
