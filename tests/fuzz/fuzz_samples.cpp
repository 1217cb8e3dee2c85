// libFuzzer target: DDS samples as they come off the wire. The first byte picks the type; the rest
// is a CDR payload, deserialized by the generated type support and then checked by sample_check.
// Whatever the bytes, neither may crash, and a sample that passes its check must be usable.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>

#include "mapless/dds/sample_check.hpp"
#include "mapless_ddsPubSubTypes.h"

namespace {

namespace gen = mapless::msg;
using namespace mapless::dds;

template <class PubSub, class T>
bool decode(const std::uint8_t* data, std::size_t size, T& out) {
  PubSub type;
  eprosima::fastrtps::rtps::SerializedPayload_t payload(static_cast<std::uint32_t>(size));
  std::memcpy(payload.data, data, size);
  payload.length = static_cast<std::uint32_t>(size);
  try {
    return type.deserialize(&payload, &out);
  } catch (...) {
    return false;  // fastcdr throws on a short buffer; the DataReader drops such a sample
  }
}

// A batch that passed its check indexes the receiver's envs and robots safely: 1 to kBatchEnvs
// elements of the batch's robot, each env in range and once.
template <class Elements>
void batch_usable(std::uint16_t robot, std::uint16_t part, const Elements& elements, const SampleLimits& l,
                  bool may_be_empty = false) {
  if (robot >= l.robots || (elements.empty() && !may_be_empty) || elements.size() > gen::kBatchEnvs) __builtin_trap();
  std::uint64_t seen = 0;
  for (const auto& e : elements) {
    if (e.robot_id() != robot || e.env_id() >= l.envs || batch_part(e.env_id()) != part) __builtin_trap();
    const std::uint64_t bit = std::uint64_t{1} << (e.env_id() % gen::kBatchEnvs);
    if ((seen & bit) != 0) __builtin_trap();
    seen |= bit;
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 2 || size > (1u << 20)) return 0;  // a kind byte and a payload: the reader never gets an empty one
  SampleLimits l;
  l.robots = 4;
  l.envs = 4;
  l.trajectory_values = 32;
  l.max_tick = 1000;
  const std::uint8_t kind = data[0] % 11;
  ++data;
  --size;
  switch (kind) {
    case 0: {
      gen::LaserScan s;
      if (decode<gen::LaserScanPubSubType>(data, size, s) && check(s, l) == SampleFault::kNone) {
        for (float r : s.ranges_m()) {
          if (!std::isfinite(r) || r < 0) __builtin_trap();
        }
      }
      break;
    }
    case 1: {
      gen::Pose s;
      if (decode<gen::PosePubSubType>(data, size, s) && check(s, l) == SampleFault::kNone && s.robot_id() >= l.robots)
        __builtin_trap();
      break;
    }
    case 2: {
      gen::Trajectory s;
      if (decode<gen::TrajectoryPubSubType>(data, size, s) && check(s, l) == SampleFault::kNone && s.values_m().size() != 32)
        __builtin_trap();
      break;
    }
    case 3: {
      gen::Action s;
      if (decode<gen::ActionPubSubType>(data, size, s) && check(s, l) == SampleFault::kNone && s.move() >= 4)
        __builtin_trap();
      break;
    }
    case 4: {
      gen::StepFeedback s;
      if (decode<gen::StepFeedbackPubSubType>(data, size, s) && check(s, l) == SampleFault::kNone &&
          !std::isfinite(s.reward()))
        __builtin_trap();
      break;
    }
    case 5: {
      gen::PolicyUpdate s;
      if (decode<gen::PolicyUpdatePubSubType>(data, size, s) && check(s, l, {3, 2, 4}) == SampleFault::kNone &&
          s.params().size() != 20) {
        __builtin_trap();
      }
      break;
    }
    case 6: {
      gen::LaserScanBatch s;
      if (decode<gen::LaserScanBatchPubSubType>(data, size, s) && check(s, l) == SampleFault::kNone) {
        if (s.scans().empty() && s.feedback().empty()) __builtin_trap();
        batch_usable(s.robot_id(), s.part(), s.scans(), l, true);
        batch_usable(s.robot_id(), s.part(), s.feedback(), l, true);
      }
      break;
    }
    case 7: {
      gen::TrajectoryBatch s;
      if (decode<gen::TrajectoryBatchPubSubType>(data, size, s) && check(s, l) == SampleFault::kNone)
        batch_usable(s.robot_id(), s.part(), s.trajectories(), l);
      break;
    }
    case 8: {
      gen::ActionBatch s;
      if (decode<gen::ActionBatchPubSubType>(data, size, s) && check(s, l) == SampleFault::kNone)
        batch_usable(s.robot_id(), s.part(), s.actions(), l);
      break;
    }
    case 9: {
      // A scan batch's step feedback, element by element, as a training agent takes it.
      gen::LaserScanBatch s;
      if (decode<gen::LaserScanBatchPubSubType>(data, size, s) && check(s, l) == SampleFault::kNone) {
        for (const auto& f : s.feedback()) {
          if (check(f, l) == SampleFault::kNone && !std::isfinite(f.reward())) __builtin_trap();
        }
      }
      break;
    }
    default: {
      gen::Rollout s;
      if (decode<gen::RolloutPubSubType>(data, size, s) && check(s, l, 3, 4) == SampleFault::kNone) {
        if (s.states().size() != 12 || s.next_state().size() != 3) __builtin_trap();
      }
      break;
    }
  }
  return 0;
}
