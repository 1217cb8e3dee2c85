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

void to_proto(const Gru<float>& gru, checkpoint::Network* net) {
  net->Clear();
  net->add_sizes(gru.inputs());
  net->add_sizes(gru.hidden());
  net->mutable_params()->Add(gru.params().data(), gru.params().data() + gru.num_params());
}

void to_proto(const PointEncoder<float>& points, checkpoint::PointEncoder* pe) {
  pe->Clear();
  to_proto(points.phi(), pe->mutable_phi());
  for (const PointSet& s : points.sets()) {
    pe->add_set_offset(s.offset);
    pe->add_set_points(s.points);
  }
}

void to_proto(const Adam& adam, checkpoint::AdamState* st) {
  st->mutable_m()->Add(adam.m().data(), adam.m().data() + adam.m().size());
  st->mutable_v()->Add(adam.v().data(), adam.v().data() + adam.v().size());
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
  if (learner.recurrent()) {
    to_proto(learner.core(), c.mutable_actor_core());
    to_proto(learner.core_adam(), c.mutable_actor_core_adam());
  }
  if (!learner.points().empty()) {
    to_proto(learner.points(), c.mutable_actor_points());
    to_proto(learner.points_adam(), c.mutable_actor_points_adam());
  }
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

Status restore_learner(const checkpoint::Checkpoint& ckpt, const std::string& path, PpoLearner& learner) {
  if (!ckpt.has_critic()) {
    return Status::invalid_argument(path + ": an inference-only policy (the actor alone, no critic or optimiser state): "
                                           "it can act, but training cannot start from it");
  }
  if (ckpt.has_actor_core() != learner.recurrent()) {
    return Status::invalid_argument(path + (ckpt.has_actor_core() ? ": a recurrent policy, the experiment's actor is feedforward"
                                                                  : ": a feedforward policy, the experiment's actor is recurrent"));
  }
  if (ckpt.has_actor_points() == learner.points().empty()) {
    return Status::invalid_argument(path + (ckpt.has_actor_points() ? ": a policy with a point encoder, the experiment's actor has none"
                                                                    : ": a policy without a point encoder, the experiment's actor has one"));
  }
  if (auto s = restore_network(ckpt.actor(), path + ": actor", learner.actor()); !s.is_ok()) return s;
  if (!learner.points().empty()) {
    if (auto s = restore_points(ckpt.actor_points(), path + ": point encoder", learner.points()); !s.is_ok()) return s;
  }
  if (auto s = restore_network(ckpt.critic(), path + ": critic", learner.critic()); !s.is_ok()) return s;
  if (learner.recurrent()) {
    if (auto s = restore_core(ckpt.actor_core(), path + ": recurrent core", learner.core()); !s.is_ok()) return s;
  }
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
    if (learner.recurrent() && !restore_adam(ckpt.actor_core_adam(), learner.core_adam())) {
      return Status::invalid_argument(path + ": optimiser state does not match the recurrent core");
    }
    if (!learner.points().empty() && !restore_adam(ckpt.actor_points_adam(), learner.points_adam())) {
      return Status::invalid_argument(path + ": optimiser state does not match the point encoder");
    }
    learner.set_adam_steps(ckpt.adam_steps());
  }
  return Status::ok();
}

}  // namespace mapless
