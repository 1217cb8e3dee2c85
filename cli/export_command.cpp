// `mapless export-policy`: the inference-only policy of a checkpoint, for a robot's board.
#include <cstdio>
#include <filesystem>
#include <iostream>

#include "commands.hpp"
#include "mapless/common/command_line.hpp"
#include "mapless/trainer/checkpoint.hpp"

namespace mapless::cli {

int export_command(const std::vector<std::string>& argv) {
  CLI::App cli("Writes the actor of a checkpoint alone (no critic, no optimiser state): the policy file for an "
               "agent on a robot's board.",
               "mapless export-policy");
  std::string in, out;
  cli.add_option("--in", in, "training checkpoint")->required()->type_name("CHECKPOINT");
  cli.add_option("--out", out, "policy file to write")->required()->type_name("POLICY");
  if (auto code = parse_command_line(cli, argv)) return *code;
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
