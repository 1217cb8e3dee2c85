// `mapless export-policy`: the inference-only policy of a checkpoint, for a robot's board.
#include <cstdio>
#include <filesystem>
#include <iostream>

#include "commands.hpp"
#include "mapless/common/args.hpp"
#include "mapless/trainer/checkpoint.hpp"

namespace mapless::cli {

int export_command(const std::vector<std::string>& argv) {
  constexpr const char* kUsage = "usage: mapless export-policy --in CHECKPOINT --out POLICY\n";
  auto args = Args::parse(argv, {{"in", true}, {"out", true}});
  if (!args.ok() || !args->has("in") || !args->has("out")) {
    std::cerr << "mapless export-policy: " << (args.ok() ? "--in and --out are required" : args.status().message()) << "\n"
              << kUsage;
    return 2;
  }
  const std::string in = *args->get("in"), out = *args->get("out");
  auto ckpt = load_checkpoint(in);
  if (!ckpt.ok()) {
    std::cerr << "mapless export-policy: " << ckpt.status().message() << "\n";
    return 1;
  }
  if (auto s = save_checkpoint(actor_only(ckpt.value()), out); !s.is_ok()) {
    std::cerr << "mapless export-policy: " << s.message() << "\n";
    return 1;
  }
  std::printf("wrote %s: the actor of %s (%lld bytes, from %lld)\n", out.c_str(), in.c_str(),
              static_cast<long long>(std::filesystem::file_size(out)), static_cast<long long>(std::filesystem::file_size(in)));
  return 0;
}

}  // namespace mapless::cli
