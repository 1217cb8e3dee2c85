// `mapless export-policy`: the inference-only policy of a checkpoint, for a robot's board; `mapless
// export --onnx`: its actor as an ONNX model, for ONNX Runtime or TensorRT.
#include <cstdio>
#include <filesystem>
#include <iostream>

#include "commands.hpp"
#include "mapless/common/command_line.hpp"
#include "mapless/trainer/checkpoint.hpp"
#include "mapless/trainer/onnx_export.hpp"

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

int export_onnx_command(const std::vector<std::string>& argv) {
  CLI::App cli("Writes the actor of a checkpoint as an ONNX model (opset 17): input \"state\" [batch, inputs] float32, "
               "output \"logits\" [batch, 4], before the mask of forbidden moves. Feedforward actors only.",
               "mapless export");
  std::string in, out;
  cli.add_option("--policy", in, "checkpoint or policy file")->required()->type_name("CHECKPOINT");
  cli.add_option("--onnx", out, "ONNX model to write")->required()->type_name("OUT.onnx");
  if (auto code = parse_command_line(cli, argv)) return *code;
  auto ckpt = load_checkpoint(in);
  if (!ckpt.ok()) {
    std::cerr << "mapless export: " << ckpt.status().message() << "\n";
    return 1;
  }
  auto model = actor_onnx(ckpt.value(), in);
  if (!model.ok()) {
    std::cerr << "mapless export: " << model.status().message() << "\n";
    return 1;
  }
  if (auto s = write_file_atomically(out, model.value()); !s.is_ok()) {
    std::cerr << "mapless export: " << s.message() << "\n";
    return 1;
  }
  std::printf("wrote %s: the actor of %s as an ONNX model (%d inputs, %zu bytes)\n", out.c_str(), in.c_str(),
              ckpt->actor().sizes(0), model->size());
  return 0;
}

}  // namespace mapless::cli
