#include "mapless/trainer/checkpoint.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace mapless {
namespace {

namespace fs = std::filesystem;

void to_proto(const Mlp<float>& mlp, checkpoint::Network* net) {
  net->Clear();
  for (int s : mlp.sizes()) net->add_sizes(s);
  net->mutable_params()->Add(mlp.params().data(), mlp.params().data() + mlp.num_params());
}

void to_proto(const Adam& adam, checkpoint::AdamState* st) {
  st->mutable_m()->Add(adam.m().data(), adam.m().data() + adam.m().size());
  st->mutable_v()->Add(adam.v().data(), adam.v().data() + adam.v().size());
}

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

Status write_file_atomically(const std::string& path, const std::string& bytes) {
  const fs::path target(path);
  const fs::path dir = target.has_parent_path() ? target.parent_path() : fs::path(".");
  std::string tmp_name = ".";
  tmp_name += target.filename().string();
  tmp_name += ".tmp.";
  tmp_name += std::to_string(::getpid());
  const std::string tmp = (dir / tmp_name).string();
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) return Status::io_error(path + ": cannot create " + tmp + ": " + std::strerror(errno));
  size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
    if (n < 0) {
      if (errno == EINTR) continue;
      const std::string err = std::strerror(errno);
      ::close(fd);
      ::unlink(tmp.c_str());
      return Status::io_error(path + ": write failed: " + err);
    }
    done += static_cast<size_t>(n);
  }
  if (::fsync(fd) != 0 || ::close(fd) != 0) {
    const std::string err = std::strerror(errno);
    ::unlink(tmp.c_str());
    return Status::io_error(path + ": fsync failed: " + err);
  }
  if (::rename(tmp.c_str(), path.c_str()) != 0) {
    const std::string err = std::strerror(errno);
    ::unlink(tmp.c_str());
    return Status::io_error(path + ": rename failed: " + err);
  }
  const int dfd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dfd >= 0) {
    ::fsync(dfd);
    ::close(dfd);
  }
  return Status::ok();
}

checkpoint::Checkpoint make_checkpoint(const PpoLearner& learner, int robot, const config::Experiment& experiment,
                                       std::int64_t env_steps, std::int64_t updates) {
  checkpoint::Checkpoint c;
  c.set_schema_version(kCheckpointSchemaVersion);
  c.set_robot(robot);
  to_proto(learner.actor(), c.mutable_actor());
  to_proto(learner.critic(), c.mutable_critic());
  to_proto(learner.actor_adam(), c.mutable_actor_adam());
  to_proto(learner.critic_adam(), c.mutable_critic_adam());
  c.set_adam_steps(learner.adam_steps());
  *c.mutable_experiment() = experiment;
  c.set_env_steps(env_steps);
  c.set_updates(updates);
  return c;
}

Status save_checkpoint(const checkpoint::Checkpoint& ckpt, const std::string& path) {
  std::string bytes;
  if (!ckpt.SerializeToString(&bytes)) return Status::internal(path + ": cannot serialise checkpoint");
  return write_file_atomically(path, bytes);
}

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
  for (const auto* net : {&c.actor(), &c.critic()}) {
    const char* which = net == &c.actor() ? "actor" : "critic";
    if (net->sizes_size() < 2) return Status::invalid_argument(path + ": " + which + " has no layer sizes");
    long expected = 0;
    for (int l = 0; l + 1 < net->sizes_size(); ++l) {
      if (net->sizes(l) < 1 || net->sizes(l + 1) < 1 || net->sizes(l) > 1 << 20) {
        return Status::invalid_argument(path + ": " + which + " layer sizes " + sizes_text(net->sizes()) + " are not valid");
      }
      expected += static_cast<long>(net->sizes(l + 1)) * (net->sizes(l) + 1);
    }
    if (net->params_size() != expected) {
      return Status::invalid_argument(path + ": " + which + " " + sizes_text(net->sizes()) + " needs " +
                                      std::to_string(expected) + " parameters, the file has " +
                                      std::to_string(net->params_size()) + " (truncated or corrupt)");
    }
  }
  return c;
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
  if (sizes.empty() || sizes.front() >= mlp.inputs()) return restore_network(net, what, mlp);
  const int narrow = sizes.front();
  sizes.front() = mlp.inputs();
  if (sizes != mlp.sizes()) {
    return Status::invalid_argument(what + " has shape " + sizes_text(net.sizes()) + ", expected " + sizes_text(mlp.sizes()));
  }
  Mlp<float> small(std::vector<int>(net.sizes().begin(), net.sizes().end()));
  std::copy(net.params().begin(), net.params().end(), small.params().data());
  mlp.params().setZero();
  mlp.weight(0).leftCols(narrow) = small.weight(0);
  for (int l = 0; l < mlp.num_layers(); ++l) {
    if (l > 0) mlp.weight(l) = small.weight(l);
    mlp.bias(l) = small.bias(l);
  }
  return Status::ok();
}

Status restore_learner(const checkpoint::Checkpoint& ckpt, const std::string& path, PpoLearner& learner) {
  if (auto s = restore_network(ckpt.actor(), path + ": actor", learner.actor()); !s.is_ok()) return s;
  if (auto s = restore_network(ckpt.critic(), path + ": critic", learner.critic()); !s.is_ok()) return s;
  auto restore_adam = [](const checkpoint::AdamState& st, Adam& adam) {
    if (st.m_size() != adam.m().size() || st.v_size() != adam.v().size()) return false;
    std::copy(st.m().begin(), st.m().end(), adam.m().data());
    std::copy(st.v().begin(), st.v().end(), adam.v().data());
    return true;
  };
  if (ckpt.has_actor_adam() && ckpt.has_critic_adam()) {
    if (!restore_adam(ckpt.actor_adam(), learner.actor_adam()) || !restore_adam(ckpt.critic_adam(), learner.critic_adam())) {
      return Status::invalid_argument(path + ": optimiser state does not match the networks");
    }
    learner.set_adam_steps(ckpt.adam_steps());
  }
  return Status::ok();
}

Result<Mlp<float>> load_actor(const std::string& path, int state_size) {
  auto ckpt = load_checkpoint(path);
  if (!ckpt.ok()) return ckpt.status();
  return actor_of(ckpt.value(), path, state_size);
}

Result<Mlp<float>> actor_of(const checkpoint::Checkpoint& ckpt, const std::string& path, int state_size) {
  const std::vector<int> sizes(ckpt.actor().sizes().begin(), ckpt.actor().sizes().end());
  if (sizes.front() != state_size) {
    return Status::invalid_argument(path + ": the policy takes " + std::to_string(sizes.front()) +
                                    " inputs, the robot's state has " + std::to_string(state_size));
  }
  Mlp<float> actor(sizes);
  if (auto s = restore_network(ckpt.actor(), path + ": actor", actor); !s.is_ok()) return s;
  return actor;
}

}  // namespace mapless
