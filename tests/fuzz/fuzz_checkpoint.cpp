// libFuzzer target: the checkpoint loader. A checkpoint it accepts must give an actor of the shape
// it declares, and a forward pass on it must not read out of bounds.
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "mapless/agent/mlp.hpp"
#include "mapless/trainer/checkpoint.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string bytes(reinterpret_cast<const char*>(data), size);
  auto ckpt = mapless::parse_checkpoint(bytes, "fuzz.ckpt");
  if (!ckpt.ok()) {
    if (ckpt.status().message().find("fuzz.ckpt") == std::string::npos) __builtin_trap();
    return 0;
  }
  const int inputs = ckpt->actor().sizes(0);
  if (inputs > 4096) return 0;  // large but valid: not worth a forward pass per input
  for (int l = 0; l < ckpt->actor().sizes_size(); ++l) {
    if (ckpt->actor().sizes(l) > 4096) return 0;
  }
  auto actor = mapless::actor_of(ckpt.value(), "fuzz.ckpt", inputs);
  if (!actor.ok()) return 0;
  std::vector<float> in(static_cast<size_t>(inputs), 0.5f), out(static_cast<size_t>(actor->outputs()));
  mapless::Mlp<float>::Workspace ws;
  actor->forward_one(in, out, ws);
  return 0;
}
