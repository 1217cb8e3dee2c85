#include "mapless/dds/process.hpp"

namespace mapless::dds {

void add_process_options(CLI::App& app, ProcessArgs& args) {
  app.add_option("--config", args.config, "experiment file (Protobuf text format)")->required()->type_name("FILE");
  app.add_option("--domain", args.domain, "DDS domain id")->check(integer_in(0, kLastDdsDomain))->capture_default_str();
  app.add_option("--profile", args.profile,
                 "transport profile: udp_loopback, shm, or FILE.xml:PROFILE (a Fast DDS XML profile)")
      ->capture_default_str()
      ->type_name("P");
  app.add_option("--seed", args.seed, "random seed (default: the experiment's seed)")->check(unsigned_integer())->type_name("S");
  app.add_option("--security", args.security,
                 "DDS Security folder of certificates and signed documents (default: the experiment's security_dir; "
                 "neither: security off)")
      ->type_name("DIR");
}

Result<ProcessOptions> read_process_options(const ProcessArgs& args, MapFiles maps) {
  ProcessOptions o;
  auto experiment = load_experiment(args.config, maps);
  if (!experiment.ok()) return experiment.status();
  o.experiment = std::move(experiment).value();
  if (auto s = check_runs_over_dds(o.experiment.config, o.experiment.path); !s.is_ok()) return s;
  o.domain_id = args.domain;
  auto profile = resolve_profile(args.profile, default_profile_dir());
  if (!profile.ok()) return profile.status();
  o.profile = profile.value();
  o.profile.security_dir = args.security;
  if (o.profile.security_dir.empty() && !o.experiment.config.security_dir().empty()) {
    o.profile.security_dir = resolve_experiment_path(o.experiment, o.experiment.config.security_dir());
  }
  o.seed = args.seed.empty() ? o.experiment.config.seed() : std::stoull(args.seed);
  return o;
}

}  // namespace mapless::dds
