#include "mapless/dds/map_wire.hpp"

#include <algorithm>

namespace mapless::dds {

namespace gen = mapless::msg;

void pack_map(const MapMessage& message, gen::MapUpdates& out) {
  out.scans().resize(message.updates.size());
  for (size_t k = 0; k < message.updates.size(); ++k) {
    const MapUpdate& u = *message.updates[k];
    gen::MapScan& s = out.scans()[k];
    s.tick(static_cast<std::uint32_t>(u.tick));
    s.x_m(u.x_m);
    s.y_m(u.y_m);
    std::copy(u.scan.begin(), u.scan.end(), s.ranges_m().begin());
  }
  const size_t cells = message.keyframe ? message.keyframe->size() : 0;
  out.keyframe_cells(static_cast<std::uint32_t>(cells));
  out.keyframe().assign((cells + 3) / 4, 0);
  for (size_t i = 0; i < cells; ++i) {
    out.keyframe()[i / 4] = static_cast<std::uint8_t>(out.keyframe()[i / 4] | (((*message.keyframe)[i] & 3u) << (2 * (i % 4))));
  }
}

MapMessage unpack_map(const gen::MapUpdates& in) {
  MapMessage m;
  m.updates.reserve(in.scans().size());
  for (const gen::MapScan& s : in.scans()) {
    auto u = std::make_shared<MapUpdate>();
    u->tick = s.tick();
    u->x_m = s.x_m();
    u->y_m = s.y_m();
    std::copy(s.ranges_m().begin(), s.ranges_m().end(), u->scan.begin());
    m.updates.push_back(std::move(u));
  }
  if (in.keyframe_cells() > 0) {
    auto states = std::make_shared<std::vector<std::uint8_t>>(in.keyframe_cells());
    for (size_t i = 0; i < states->size(); ++i) (*states)[i] = static_cast<std::uint8_t>((in.keyframe()[i / 4] >> (2 * (i % 4))) & 3u);
    m.keyframe = std::move(states);
  }
  return m;
}

}  // namespace mapless::dds
