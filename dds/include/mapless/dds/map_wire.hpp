#pragma once
// A frontier robot's map updates on the wire (mapless-agent --baseline frontier): a MapMessage of
// the trainer's FrontierRobot packed into a DDS MapUpdates sample, and back. Positions travel as the
// 32-bit floats a MapUpdate holds and cell states at 2 bits, so a message
// unpacked equals the one packed: one process and DDS take the same updates.

#include <cstdint>

#include "mapless/trainer/frontier.hpp"
#include "mapless_dds.h"

namespace mapless::dds {

/// Cells a keyframe may hold on the wire (kMaxKeyframeBytes at 2 bits a cell).
inline constexpr int kMaxKeyframeCells = 4 * static_cast<int>(mapless::msg::kMaxKeyframeBytes);

/// Writes `message` into `out`'s scans and keyframe (the keys, episode and tick are the caller's).
/// Needs at most kMaxMapScans updates and kMaxKeyframeCells cells (FrontierRobot's options and the
/// agent's start see to both).
void pack_map(const MapMessage& message, mapless::msg::MapUpdates& out);

/// The message `in` holds (a sample that passed check(MapUpdates)).
MapMessage unpack_map(const mapless::msg::MapUpdates& in);

}  // namespace mapless::dds
