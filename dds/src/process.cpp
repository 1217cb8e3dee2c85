#include "mapless/dds/process.hpp"

#include <csignal>

namespace mapless::dds {
namespace {

std::atomic<bool> g_stop{false};

extern "C" void on_signal(int) { g_stop.store(true); }

}  // namespace

std::map<std::string, bool> with_process_options(std::map<std::string, bool> own) {
  own.insert({{"config", true}, {"domain", true}, {"profile", true}, {"seed", true}, {"security", true}});
  return own;
}

Result<ProcessOptions> read_process_options(const Args& args, MapFiles maps) {
  ProcessOptions o;
  const auto config = args.get("config");
  if (!config) return Status::invalid_argument("--config FILE is required");
  auto experiment = load_experiment(*config, maps);
  if (!experiment.ok()) return experiment.status();
  o.experiment = std::move(experiment).value();
  const auto domain = args.get_int("domain", 0, 0, 232);
  if (!domain.ok()) return domain.status();
  o.domain_id = static_cast<int>(*domain);
  auto profile = resolve_profile(args.get("profile").value_or("udp_loopback"), default_profile_dir());
  if (!profile.ok()) return profile.status();
  o.profile = profile.value();
  o.profile.security_dir = args.get("security").value_or("");
  if (o.profile.security_dir.empty() && !o.experiment.config.security_dir().empty()) {
    o.profile.security_dir = resolve_experiment_path(o.experiment, o.experiment.config.security_dir());
  }
  const auto seed = args.get_u64("seed", o.experiment.config.seed());
  if (!seed.ok()) return seed.status();
  o.seed = *seed;
  return o;
}

const std::atomic<bool>& install_stop_handler() {
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  return g_stop;
}

}  // namespace mapless::dds
