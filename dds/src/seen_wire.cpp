#include "mapless/dds/seen_wire.hpp"

#include <algorithm>
#include <cstdint>
#include <string>

#include "mapless/common/status.hpp"

namespace mapless::dds {

namespace gen = mapless::msg;

void check_seen_fits(const config::ExplorationConfig& x, const std::string& source) {
  const auto& seen = x.seen();
  if (seen.viewpoints() == 0) return;
  const int sent = seen.broadcast_viewpoints() > 0 ? seen.broadcast_viewpoints() : seen.viewpoints();
  const auto refuse = [&source](const std::string& what, int value, int most, const std::string& how) {
    throw BuildError(source + ": " + what + " = " + std::to_string(value) + ": a DDS trajectory carries a memory of at most " +
                     std::to_string(most) + " " + how);
  };
  if (sent > gen::kMaxSeenViewpoints) {
    refuse(seen.broadcast_viewpoints() > 0 ? "exploration.seen.broadcast_viewpoints" : "exploration.seen.viewpoints", sent,
           gen::kMaxSeenViewpoints, "viewpoints a message (set seen.broadcast_viewpoints to send the kept ones in turn)");
  }
  if (seen.sectors() > gen::kMaxSeenSectors)
    refuse("exploration.seen.sectors", seen.sectors(), gen::kMaxSeenSectors, "sectors a viewpoint");
  if (seen.openings() > gen::kMaxSeenOpenings)
    refuse("exploration.seen.openings", seen.openings(), gen::kMaxSeenOpenings, "openings");
}

// The message's layout (SeenMemory::write_message): viewpoint count, B x (x, y, S ranges),
// opening count, M x (x, y, anchor x, anchor y).
void pack_seen(const SeenMemory& memory, std::span<const float> m, gen::SeenMemory& out) {
  const int s = memory.sectors();
  const auto stride = 2 + static_cast<size_t>(s);
  const auto n = static_cast<size_t>(m[0]);
  const size_t obase = 1 + static_cast<size_t>(memory.broadcast_capacity()) * stride;
  const auto no = static_cast<size_t>(m[obase]);
  out.sectors(static_cast<std::uint8_t>(s));
  out.viewpoint_xy().resize(2 * n);
  out.viewpoint_ranges().resize(n * static_cast<size_t>(s));
  for (size_t i = 0; i < n; ++i) {
    const size_t k = 1 + i * stride;
    out.viewpoint_xy()[2 * i] = seen_position_to_wire(m[k]);
    out.viewpoint_xy()[2 * i + 1] = seen_position_to_wire(m[k + 1]);
    for (size_t j = 0; j < static_cast<size_t>(s); ++j)
      out.viewpoint_ranges()[i * static_cast<size_t>(s) + j] = static_cast<std::uint8_t>(m[k + 2 + j]);
  }
  out.opening_xy().resize(4 * no);
  for (size_t i = 0; i < 4 * no; ++i) out.opening_xy()[i] = seen_position_to_wire(m[obase + 1 + i]);
}

void unpack_seen(const SeenMemory& memory, const gen::SeenMemory& in, std::span<float> out) {
  std::fill(out.begin(), out.end(), 0.0f);
  const int s = memory.sectors();
  const auto stride = 2 + static_cast<size_t>(s);
  const size_t n = in.viewpoint_xy().size() / 2;
  out[0] = static_cast<float>(n);
  for (size_t i = 0; i < n; ++i) {
    const size_t k = 1 + i * stride;
    out[k] = seen_position_from_wire(in.viewpoint_xy()[2 * i]);
    out[k + 1] = seen_position_from_wire(in.viewpoint_xy()[2 * i + 1]);
    for (size_t j = 0; j < static_cast<size_t>(s); ++j)
      out[k + 2 + j] = static_cast<float>(in.viewpoint_ranges()[i * static_cast<size_t>(s) + j]);
  }
  const size_t obase = 1 + static_cast<size_t>(memory.broadcast_capacity()) * stride;
  out[obase] = static_cast<float>(in.opening_xy().size() / 4);
  for (size_t i = 0; i < in.opening_xy().size(); ++i) out[obase + 1 + i] = seen_position_from_wire(in.opening_xy()[i]);
}

void write_message(ExplorationModule& module, gen::Trajectory& out) {
  const auto message = module.message();
  const auto values = message.first(module.trajectory().values().size());
  out.values_m().assign(values.begin(), values.end());
  if (const SeenMemory* memory = module.seen_memory()) {
    out.seen().resize(1);
    pack_seen(*memory, message.subspan(values.size()), out.seen()[0]);
  }
}

std::span<const float> read_message(const ExplorationModule& module, const gen::Trajectory& t, std::vector<float>& scratch) {
  const SeenMemory* memory = module.seen_memory();
  if (memory == nullptr) return t.values_m();
  std::copy(t.values_m().begin(), t.values_m().end(), scratch.begin());
  unpack_seen(*memory, t.seen()[0], std::span<float>(scratch).subspan(t.values_m().size()));
  return scratch;
}

}  // namespace mapless::dds
