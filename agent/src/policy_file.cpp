#include "mapless/agent/policy_file.hpp"

#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "mapless/common/types.hpp"

namespace mapless {
namespace {

template <class Sizes>
std::string sizes_text(const Sizes& sizes) {
  std::string s;
  for (int v : sizes) {
    if (!s.empty()) s += '-';
    s += std::to_string(v);
  }
  return s;
}

}  // namespace

Result<checkpoint::Checkpoint> load_checkpoint(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return Status::not_found(path + ": cannot open checkpoint");
  std::ostringstream os;
  os << in.rdbuf();
  return parse_checkpoint(os.str(), path);
}

Result<checkpoint::Checkpoint> parse_checkpoint(const std::string& bytes, const std::string& path) {
  checkpoint::Checkpoint c;
  if (!c.ParseFromString(bytes)) return Status::invalid_argument(path + ": not a checkpoint, or truncated or corrupt");
  if (!c.has_schema_version()) return Status::invalid_argument(path + ": not a mapless checkpoint (no schema version)");
  if (c.schema_version() != kCheckpointSchemaVersion) {
    return Status::invalid_argument(path + ": checkpoint schema version " + std::to_string(c.schema_version()) +
                                    ", this build reads version " + std::to_string(kCheckpointSchemaVersion));
  }
  if (!c.has_actor()) return Status::invalid_argument(path + ": the checkpoint holds no actor");
  for (const auto* net : {&c.actor(), &c.critic()}) {
    const char* which = net == &c.actor() ? "actor" : "critic";
    if (net == &c.critic() && !c.has_critic()) continue;  // an inference-only policy (actor_only())
    if (net->sizes_size() < 2) return Status::invalid_argument(path + ": " + which + " has no layer sizes");
    long expected = 0;
    for (int l = 0; l + 1 < net->sizes_size(); ++l) {
      if (net->sizes(l) < 1 || net->sizes(l + 1) < 1 || net->sizes(l) > 1 << 20) {
        return Status::invalid_argument(path + ": " + which + " layer sizes " + sizes_text(net->sizes()) +
                                        " are not valid");
      }
      expected += static_cast<long>(net->sizes(l + 1)) * (net->sizes(l) + 1);
    }
    if (net->params_size() != expected) {
      return Status::invalid_argument(path + ": " + which + " " + sizes_text(net->sizes()) + " needs " +
                                      std::to_string(expected) + " parameters, the file has " +
                                      std::to_string(net->params_size()) + " (truncated or corrupt)");
    }
  }
  if (const int outputs = c.actor().sizes(c.actor().sizes_size() - 1);
      outputs != kNumActions && outputs != kNumActions + 1) {
    return Status::invalid_argument(path + ": the actor gives " + std::to_string(outputs) + " outputs, expected " +
                                    std::to_string(kNumActions) + " (the moves) or " + std::to_string(kNumActions + 1) +
                                    " (and the opening action)");
  }
  if (c.has_actor_core()) {
    const auto& core = c.actor_core();
    if (core.sizes_size() != 2 || core.sizes(0) < 1 || core.sizes(1) < 1 || core.sizes(0) > 1 << 20 ||
        core.sizes(1) > 4096) {
      return Status::invalid_argument(path + ": recurrent core sizes " + sizes_text(core.sizes()) +
                                      " are not valid (expected inputs-hidden)");
    }
    const long in = core.sizes(0), hd = core.sizes(1);
    if (core.params_size() != 3 * hd * (in + hd + 2)) {
      return Status::invalid_argument(path + ": recurrent core " + sizes_text(core.sizes()) + " needs " +
                                      std::to_string(3 * hd * (in + hd + 2)) + " parameters, the file has " +
                                      std::to_string(core.params_size()) + " (truncated or corrupt)");
    }
    if (c.actor().sizes(0) != in + hd) {
      return Status::invalid_argument(path + ": the actor takes " + std::to_string(c.actor().sizes(0)) +
                                      " inputs, its recurrent core gives it " + std::to_string(in) + " + " +
                                      std::to_string(hd) + " (corrupt)");
    }
  }
  if (c.has_actor_points()) {
    const auto& pe = c.actor_points();
    const auto& phi = pe.phi();
    if (c.has_actor_core()) {
      return Status::invalid_argument(path + ": both a recurrent core and a point encoder (not supported together)");
    }
    if (phi.sizes_size() != 2 || phi.sizes(0) != 2 || phi.sizes(1) < 1 || phi.sizes(1) > 4096) {
      return Status::invalid_argument(path + ": point encoder sizes " + sizes_text(phi.sizes()) +
                                      " are not valid (expected 2-features)");
    }
    const long f = phi.sizes(1), expected = 3 * f;
    if (phi.params_size() != expected) {
      return Status::invalid_argument(path + ": point encoder " + sizes_text(phi.sizes()) + " needs " +
                                      std::to_string(expected) + " parameters, the file has " +
                                      std::to_string(phi.params_size()) + " (truncated or corrupt)");
    }
    const int sets = pe.set_offset_size();
    if (sets < 1 || sets > 4 || pe.set_points_size() != sets) {
      return Status::invalid_argument(path + ": point encoder has " + std::to_string(sets) + " set offsets and " +
                                      std::to_string(pe.set_points_size()) +
                                      " set sizes (expected 1 to 4 of each, as many)");
    }
    const long state = c.actor().sizes(0) - f * sets;
    for (int k = 0; k < sets; ++k) {
      if (pe.set_offset(k) < 0 || pe.set_points(k) < 1 || pe.set_offset(k) + 2L * pe.set_points(k) > state) {
        return Status::invalid_argument(path + ": point set " + std::to_string(k) + " (" +
                                        std::to_string(pe.set_points(k)) + " points from number " +
                                        std::to_string(pe.set_offset(k)) + ") does not lie in the actor's state of " +
                                        std::to_string(state) + " numbers");
      }
    }
  }
  return c;
}

checkpoint::Checkpoint actor_only(const checkpoint::Checkpoint& ckpt) {
  checkpoint::Checkpoint out;
  out.set_schema_version(ckpt.schema_version());
  out.set_robot(ckpt.robot());
  *out.mutable_actor() = ckpt.actor();
  if (ckpt.has_actor_core()) *out.mutable_actor_core() = ckpt.actor_core();
  if (ckpt.has_actor_points()) *out.mutable_actor_points() = ckpt.actor_points();
  if (ckpt.has_experiment()) *out.mutable_experiment() = ckpt.experiment();
  out.set_env_steps(ckpt.env_steps());
  out.set_updates(ckpt.updates());
  return out;
}

Status restore_network(const checkpoint::Network& net, const std::string& what, Mlp<float>& mlp) {
  const std::vector<int> sizes(net.sizes().begin(), net.sizes().end());
  if (sizes != mlp.sizes()) {
    return Status::invalid_argument(what + " has shape " + sizes_text(sizes) + ", expected " + sizes_text(mlp.sizes()));
  }
  std::copy(net.params().begin(), net.params().end(), mlp.params().data());
  return Status::ok();
}

Status restore_network_widening(const checkpoint::Network& net, const std::string& what, Mlp<float>& mlp) {
  std::vector<int> sizes(net.sizes().begin(), net.sizes().end());
  if (sizes.size() < 2 || (sizes.front() >= mlp.inputs() && sizes.back() >= mlp.sizes().back())) {
    return restore_network(net, what, mlp);
  }
  const int narrow = sizes.front(), fewer = sizes.back();
  sizes.front() = std::max(narrow, mlp.inputs());
  sizes.back() = std::max(fewer, mlp.sizes().back());
  if (sizes != mlp.sizes()) {
    return Status::invalid_argument(what + " has shape " + sizes_text(net.sizes()) + ", expected " +
                                    sizes_text(mlp.sizes()));
  }
  Mlp<float> small(std::vector<int>(net.sizes().begin(), net.sizes().end()));
  std::copy(net.params().begin(), net.params().end(), small.params().data());
  mlp.params().setZero();
  for (int l = 0; l < mlp.num_layers(); ++l) {
    // The new inputs' columns and the new outputs' rows stay zero.
    mlp.weight(l).topLeftCorner(small.weight(l).rows(), small.weight(l).cols()) = small.weight(l);
    mlp.bias(l).head(small.bias(l).size()) = small.bias(l);
  }
  return Status::ok();
}

Result<Mlp<float>> load_actor(const std::string& path, int state_size) {
  auto ckpt = load_checkpoint(path);
  if (!ckpt.ok()) return ckpt.status();
  return actor_of(ckpt.value(), path, state_size);
}

Result<Mlp<float>> actor_of(const checkpoint::Checkpoint& ckpt, const std::string& path, int state_size) {
  if (ckpt.has_actor_core()) {
    return Status::invalid_argument(path + ": a recurrent policy (a GRU core of " +
                                    std::to_string(ckpt.actor_core().sizes(1)) +
                                    " states): this program runs feedforward policies only; `mapless train` and "
                                    "`mapless eval` run it");
  }
  if (ckpt.has_actor_points()) {
    return Status::invalid_argument(
        path + ": a policy with a point encoder (" + std::to_string(ckpt.actor_points().phi().sizes(1)) +
        " features per point set): this program runs plain MLP policies only; `mapless train` and "
        "`mapless eval` run it");
  }
  const std::vector<int> sizes(ckpt.actor().sizes().begin(), ckpt.actor().sizes().end());
  if (sizes.front() != state_size) {
    return Status::invalid_argument(path + ": the policy takes " + std::to_string(sizes.front()) +
                                    " inputs, the robot's state has " + std::to_string(state_size));
  }
  Mlp<float> actor(sizes);
  if (auto s = restore_network(ckpt.actor(), path + ": actor", actor); !s.is_ok()) return s;
  return actor;
}

Status restore_core(const checkpoint::Network& net, const std::string& what, Gru<float>& gru) {
  const std::vector<int> sizes(net.sizes().begin(), net.sizes().end());
  if (sizes != std::vector<int>{gru.inputs(), gru.hidden()} || net.params_size() != gru.num_params()) {
    return Status::invalid_argument(what + " has shape " + sizes_text(sizes) + ", expected " +
                                    sizes_text(std::vector<int>{gru.inputs(), gru.hidden()}));
  }
  std::copy(net.params().begin(), net.params().end(), gru.params().data());
  return Status::ok();
}

Result<Actor> load_policy(const std::string& path, int state_size) {
  auto ckpt = load_checkpoint(path);
  if (!ckpt.ok()) return ckpt.status();
  return policy_of(ckpt.value(), path, state_size);
}

namespace {
// The point sets a checkpoint's encoder reads.
std::vector<PointSet> point_sets_of(const checkpoint::PointEncoder& pe) {
  std::vector<PointSet> sets;
  for (int k = 0; k < pe.set_offset_size() && k < pe.set_points_size(); ++k)
    sets.push_back({pe.set_offset(k), pe.set_points(k)});
  return sets;
}
}  // namespace

PointEncoder<float> point_encoder_of(const checkpoint::PointEncoder& pe) {
  std::vector<PointSet> sets = point_sets_of(pe);
  return PointEncoder<float>(std::move(sets), pe.phi().sizes_size() == 2 ? pe.phi().sizes(1) : 0);
}

Status restore_points(const checkpoint::PointEncoder& pe, const std::string& what, PointEncoder<float>& points) {
  const std::vector<PointSet> sets = point_sets_of(pe);
  auto sets_text = [](const std::vector<PointSet>& v) {
    std::string t;
    for (const PointSet& p : v)
      t += (t.empty() ? "" : ", ") + std::to_string(p.points) + " at " + std::to_string(p.offset);
    return t;
  };
  if (sets != points.sets()) {
    return Status::invalid_argument(what + " reads point sets " + sets_text(sets) + ", expected " +
                                    sets_text(points.sets()));
  }
  return restore_network(pe.phi(), what, points.phi());
}

Result<Actor> policy_of(const checkpoint::Checkpoint& ckpt, const std::string& path, int state_size) {
  if (ckpt.has_actor_points()) {
    const int f = ckpt.actor_points().phi().sizes(1) * ckpt.actor_points().set_offset_size();
    if (ckpt.actor().sizes(0) - f != state_size) {
      return Status::invalid_argument(path + ": the policy takes " + std::to_string(ckpt.actor().sizes(0) - f) +
                                      " inputs, the robot's state has " + std::to_string(state_size));
    }
    Actor actor{Mlp<float>(std::vector<int>(ckpt.actor().sizes().begin(), ckpt.actor().sizes().end())),
                {},
                point_encoder_of(ckpt.actor_points())};
    if (auto s = restore_network(ckpt.actor(), path + ": actor", actor.head); !s.is_ok()) return s;
    if (auto s = restore_points(ckpt.actor_points(), path + ": point encoder", actor.points); !s.is_ok()) return s;
    return actor;
  }
  if (!ckpt.has_actor_core()) {
    auto head = actor_of(ckpt, path, state_size);
    if (!head.ok()) return head.status();
    return Actor{std::move(head.value()), {}, {}};
  }
  const int inputs = ckpt.actor_core().sizes(0), hidden = ckpt.actor_core().sizes(1);
  if (inputs != state_size) {
    return Status::invalid_argument(path + ": the policy takes " + std::to_string(inputs) +
                                    " inputs, the robot's state has " + std::to_string(state_size));
  }
  Actor actor{Mlp<float>(std::vector<int>(ckpt.actor().sizes().begin(), ckpt.actor().sizes().end())),
              Gru<float>(inputs, hidden),
              {}};
  if (auto s = restore_network(ckpt.actor(), path + ": actor", actor.head); !s.is_ok()) return s;
  if (auto s = restore_core(ckpt.actor_core(), path + ": recurrent core", actor.core); !s.is_ok()) return s;
  return actor;
}

}  // namespace mapless
