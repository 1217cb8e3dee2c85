#include "mapless/dds/participant.hpp"

#include <fastdds/rtps/transport/test_UDPv4TransportDescriptor.h>
#include <fastrtps/xmlparser/XMLProfileManager.h>
#include <unistd.h>

#include <array>
#include <atomic>
#include <chrono>
#include <cstdlib>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <filesystem>
#include <mutex>
#include <random>

#include "mapless/common/rng.hpp"

namespace mapless::dds {

Status check(const eprosima::fastrtps::types::ReturnCode_t& rc, const std::string& what) {
  if (rc == eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK) return Status::ok();
  return Status::internal(what + " failed (Fast DDS return code " + std::to_string(rc()) + ")");
}

Result<std::vector<std::pair<std::string, std::string>>> security_properties(const std::string& dir,
                                                                             const std::string& name) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::path base = fs::absolute(dir, ec);
  if (ec || !fs::is_directory(base))
    return Status::not_found("--security " + dir + ": not a folder (make one with deploy/security/make-certs.sh)");
  auto file = [&](const std::string& f) -> Result<std::string> {
    const fs::path p = base / f;
    if (!fs::is_regular_file(p))
      return Status::not_found("--security " + dir + ": no " + f + " (deploy/security/make-certs.sh makes it)");
    return "file://" + p.string();
  };
  std::vector<std::pair<std::string, std::string>> out;
  const std::pair<const char*, std::string> needed[] = {
      {"dds.sec.auth.builtin.PKI-DH.identity_ca", "ca.cert.pem"},
      {"dds.sec.auth.builtin.PKI-DH.identity_certificate", name + ".cert.pem"},
      {"dds.sec.auth.builtin.PKI-DH.private_key", name + ".key.pem"},
      {"dds.sec.access.builtin.Access-Permissions.permissions_ca", "ca.cert.pem"},
      {"dds.sec.access.builtin.Access-Permissions.governance", "governance.p7s"},
      {"dds.sec.access.builtin.Access-Permissions.permissions", "permissions.p7s"},
  };
  out.emplace_back("dds.sec.auth.plugin", "builtin.PKI-DH");
  out.emplace_back("dds.sec.access.plugin", "builtin.Access-Permissions");
  out.emplace_back("dds.sec.crypto.plugin", "builtin.AES-GCM-GMAC");
  for (const auto& [key, f] : needed) {
    auto uri = file(f);
    if (!uri.ok()) return uri.status();
    out.emplace_back(key, uri.value());
  }
  return out;
}

std::uint64_t new_session_id() {
  const auto t = static_cast<std::uint64_t>(std::chrono::system_clock::now().time_since_epoch().count());
  return hash_seed(t, static_cast<std::uint64_t>(::getpid()), std::random_device{}());
}

std::string default_profile_dir() {
  if (const char* d = std::getenv("MAPLESS_PROFILES")) return d;
  // An installed program (bin/ beside share/mapless/) takes the installed profiles; one in the
  // build tree the source tree's.
  std::error_code ec;
  const auto exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    const auto installed = exe.parent_path().parent_path() / "share/mapless/deploy/profiles";
    if (std::filesystem::exists(installed / "udp_loopback.xml", ec)) return installed.string();
  }
  return MAPLESS_DEFAULT_PROFILE_DIR;
}

Result<Profile> resolve_profile(const std::string& choice, const std::string& profile_dir) {
  if (choice == "udp_loopback" || choice == "shm") {
    const std::string file = (std::filesystem::path(profile_dir) / (choice + ".xml")).string();
    if (!std::filesystem::exists(file)) return Status::not_found("DDS profile file " + file + " does not exist");
    return Profile{file, "mapless_" + choice, {}};
  }
  const auto colon = choice.rfind(':');
  if (colon == std::string::npos || colon == 0 || colon + 1 == choice.size()) {
    return Status::invalid_argument("DDS profile '" + choice + "': expected udp_loopback, shm or FILE.xml:PROFILE");
  }
  const std::string file = choice.substr(0, colon);
  if (!std::filesystem::exists(file)) return Status::not_found("DDS profile file " + file + " does not exist");
  return Profile{file, choice.substr(colon + 1), {}};
}

Status disable_intraprocess_delivery() {
  eprosima::fastrtps::LibrarySettingsAttributes settings;
  settings.intraprocess_delivery = eprosima::fastrtps::INTRAPROCESS_OFF;
  eprosima::fastrtps::xmlparser::XMLProfileManager::library_settings(settings);
  return Status::ok();
}

struct Participant::LossState {
  std::mutex mutex;
  Rng rng;
  double p = 0.0;
  std::array<std::uint8_t, 4> entity{};
  std::atomic<bool> armed{false};
  std::atomic<std::uint64_t> dropped{0}, passed{0};
};

void Participant::drop_data_of(const fdds::DataWriter* writer) {
  if (!loss_) return;
  const auto& e = writer->guid().entityId;
  for (size_t i = 0; i < 4; ++i) loss_->entity[i] = e.value[i];
  loss_->armed.store(true);
}

std::uint64_t Participant::transport_dropped() const { return loss_ ? loss_->dropped.load() : 0; }
std::uint64_t Participant::transport_passed() const { return loss_ ? loss_->passed.load() : 0; }

Participant::Participant(int domain_id, const Profile& profile, const std::string& name, const TransportLoss* loss,
                         const std::string& user_data)
    : domain_id_(domain_id) {
  auto* factory = fdds::DomainParticipantFactory::get_instance();
  {
    // Loading the same file twice is harmless, but the factory is shared by every participant.
    static std::mutex mutex;
    std::lock_guard<std::mutex> lock(mutex);
    throw_if_error(check(factory->load_XML_profiles_file(profile.file), "loading DDS profiles " + profile.file)
                       .with_context(name));
  }
  fdds::DomainParticipantQos qos;
  throw_if_error(check(factory->get_participant_qos_from_profile(profile.name, qos),
                       "participant profile '" + profile.name + "' in " + profile.file)
                     .with_context(name));
  qos.name(name);
  if (!user_data.empty()) qos.user_data().setValue(std::vector<eprosima::fastrtps::rtps::octet>(user_data.begin(), user_data.end()));
  if (!profile.security_dir.empty()) {
    auto props = security_properties(profile.security_dir, name);
    if (!props.ok()) throw BuildError(name + ": " + props.status().message());
    for (auto& [k, v] : props.value()) qos.properties().properties().emplace_back(k, v);
  }
  if (loss) {
    // The filter sees each DATA submessage about to be sent, positioned after its header:
    // extraFlags (2), octetsToInlineQos (2), readerId (4), writerId (4).
    loss_ = std::make_shared<LossState>();
    loss_->p = loss->p;
    loss_->rng.reseed(loss->seed);
    auto test = std::make_shared<eprosima::fastdds::rtps::test_UDPv4TransportDescriptor>();
    test->interfaceWhiteList = {"127.0.0.1"};
    test->maxInitialPeersRange = 40;
    std::weak_ptr<LossState> weak = loss_;
    test->drop_data_messages_filter_ = [weak](eprosima::fastrtps::rtps::CDRMessage_t& msg) {
      auto st = weak.lock();
      if (!st || !st->armed.load() || msg.pos + 12 > msg.length) return false;
      for (size_t i = 0; i < 4; ++i) {
        if (msg.buffer[msg.pos + 8 + i] != st->entity[i]) return false;
      }
      std::lock_guard<std::mutex> lock(st->mutex);
      const bool drop = st->rng.bernoulli(st->p);
      (drop ? st->dropped : st->passed).fetch_add(1);
      return drop;
    };
    qos.transport().user_transports.clear();
    qos.transport().user_transports.push_back(test);
    qos.transport().use_builtin_transports = false;
  }
  participant_ = value_or_throw(check(factory->create_participant(static_cast<fdds::DomainId_t>(domain_id), qos),
                                      name + ": create_participant in domain " + std::to_string(domain_id)));
  try {
    publisher_ =
        value_or_throw(check(participant_->create_publisher(fdds::PUBLISHER_QOS_DEFAULT), name + ": create_publisher"));
    subscriber_ = value_or_throw(
        check(participant_->create_subscriber(fdds::SUBSCRIBER_QOS_DEFAULT), name + ": create_subscriber"));
  } catch (...) {
    participant_->delete_contained_entities();
    factory->delete_participant(participant_);
    throw;
  }
}

Participant::~Participant() {
  if (!participant_) return;
  participant_->delete_contained_entities();
  fdds::DomainParticipantFactory::get_instance()->delete_participant(participant_);
}

fdds::DataWriter* Participant::writer(fdds::Topic* topic, const fdds::DataWriterQos& qos,
                                      fdds::DataWriterListener* listener) {
  return value_or_throw(
      check(publisher_->create_datawriter(topic, qos, listener), "create_datawriter on " + topic->get_name()));
}

fdds::DataReader* Participant::reader(fdds::Topic* topic, const fdds::DataReaderQos& qos,
                                      fdds::DataReaderListener* listener) {
  return value_or_throw(
      check(subscriber_->create_datareader(topic, qos, listener), "create_datareader on " + topic->get_name()));
}

}  // namespace mapless::dds
