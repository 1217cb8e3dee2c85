#pragma once
// The memory of what was seen on the wire: an ExplorationModule's message (its trajectory, then
// its SeenMemory's message, in floats) packed into a DDS Trajectory with its SeenMemory, and back.
// The memory's floats already hold the wire's fixed point (SeenMemory::write_message), so a
// message unpacked equals, number for number, the one packed: one process and DDS merge the same.

#include <span>
#include <string>

#include "mapless/agent/exploration_module.hpp"
#include "mapless/agent/seen_memory.hpp"
#include "mapless_dds.h"

namespace mapless::dds {

/// Throws BuildError, naming the field, when the experiment's memory of what was seen sends more
/// in a message than a DDS Trajectory carries (`source`: the experiment file, for the message) (kMaxSeenViewpoints, kMaxSeenSectors, kMaxSeenOpenings).
void check_seen_fits(const config::ExplorationConfig& exploration, const std::string& source);

/// Writes the memory part of a message (`memory_message`: SeenMemory::message_size() floats laid
/// out as SeenMemory::write_message writes them) into `out` (t.seen()[0], its sequences resized:
/// no allocation once they have grown to their bounds).
void pack_seen(const SeenMemory& memory, std::span<const float> memory_message, mapless::msg::SeenMemory& out);

/// Writes `in` (a sample that passed check(Trajectory) with this experiment's limits) as the
/// memory part of a message into `out` (SeenMemory::message_size() floats).
void unpack_seen(const SeenMemory& memory, const mapless::msg::SeenMemory& in, std::span<float> out);

/// Writes the module's message (ExplorationModule::message(), which moves its memory's turn of
/// viewpoints on: once a tick) into a trajectory sample: the trajectory in values_m, the memory of
/// what was seen in seen (one, or none when the module keeps no memory).
void write_message(ExplorationModule& module, mapless::msg::Trajectory& out);

/// What a received trajectory sample (checked with this experiment's limits) carries as the
/// module's message: values_m alone, or followed by its memory unpacked, in `scratch` (sized to
/// the trajectory and SeenMemory::message_size()).
std::span<const float> read_message(const ExplorationModule& module, const mapless::msg::Trajectory& t,
                                    std::vector<float>& scratch);

}  // namespace mapless::dds
