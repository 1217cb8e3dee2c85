#pragma once
// The DDS shell's base: one owner per DomainParticipant (RAII), Fast DDS's two error styles
// (ReturnCode_t and nullptr) folded into mapless::Status, and the profiles of deploy/profiles/.

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/DataWriterListener.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>

#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "mapless/common/status.hpp"

namespace mapless::dds {

namespace fdds = eprosima::fastdds::dds;

/// Status of a Fast DDS return code; `what` names the call.
Status check(const eprosima::fastrtps::types::ReturnCode_t& rc, const std::string& what);

/// The same, with the description made by `what()` only when Fast DDS failed: for the writes of
/// every tick, whose description would otherwise be built for nothing.
template <class What, class = std::enable_if_t<std::is_invocable_r_v<std::string, What&>>>
Status check(const eprosima::fastrtps::types::ReturnCode_t& rc, What&& what) {
  if (rc == eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK) return Status::ok();
  return check(rc, std::string(what()));
}

/// The pointer, or an error naming `what` when Fast DDS returned nullptr.
template <class T>
Result<T*> check(T* p, const std::string& what) {
  if (p == nullptr) return Status::internal(what + " failed (Fast DDS returned no entity)");
  return p;
}

/// A profile file and the participant profile in it, and the DDS Security material to use.
struct Profile {
  std::string file;
  std::string name;
  /// DDS Security on when not empty: the folder deploy/security/make-certs.sh filled (ca.cert.pem,
  /// governance.p7s, permissions.p7s, and <participant name>.cert.pem / .key.pem per process).
  std::string security_dir;
};

/// The participant QoS properties that turn DDS Security on for participant `name` (PKI-DH
/// authentication, permissions access control, AES-GCM encryption); an error names a missing file.
Result<std::vector<std::pair<std::string, std::string>>> security_properties(const std::string& dir, const std::string& name);

/// Resolves a transport choice: "udp_loopback" or "shm" (files of deploy/profiles/ in
/// `profile_dir`, participant profiles mapless_<name>), or "FILE.xml:PROFILE" for a user's own.
Result<Profile> resolve_profile(const std::string& choice, const std::string& profile_dir);

/// A number that differs between process starts (time, process id, random device): the session
/// id a simulator or trainer puts in its samples, so that peers notice a restart.
std::uint64_t new_session_id();

/// Folder of the shipped profiles: $MAPLESS_PROFILES if set, else share/mapless/deploy/profiles
/// beside an installed program's bin/, else the source tree's deploy/profiles.
std::string default_profile_dir();

/// Turns Fast DDS's intra-process delivery off for this process, so that every sample crosses the
/// transport (needed when loss is injected in the transport). Call before any participant exists.
Status disable_intraprocess_delivery();

/// Loss injected in the transport: the DATA submessages of one writer are dropped at random, per
/// datagram (so per destination), with probability p, by Fast DDS's test UDP transport.
struct TransportLoss {
  double p = 0.0;
  std::uint64_t seed = 1;
};

/// A reader's listener that hands each "data available" to its owner: owner->take(source, robot,
/// reader), on the middleware's receive thread. `robot` names whose topic the reader is on (-1:
/// none). It must outlive the reader (keep it beside the Participant, destroyed after it).
template <class Owner, class Source>
struct ForwardingListener : fdds::DataReaderListener {
  ForwardingListener(Owner* o, Source s, int r) : owner(o), source(s), robot(r) {}
  Owner* owner;
  Source source;
  int robot;
  void on_data_available(fdds::DataReader* reader) override { owner->take(source, robot, reader); }
};

/// Owns one DomainParticipant and everything created in it; deletes them all when destroyed.
class Participant {
 public:
  /// Throws BuildError naming the domain, profile and the call that failed. With `loss`, the
  /// profile's UDP transport is replaced by the test UDP transport (same whitelist, loopback).
  /// `user_data`: the participant's USER_DATA QoS (ROS 2 participants carry "enclave=/;").
  Participant(int domain_id, const Profile& profile, const std::string& name, const TransportLoss* loss = nullptr,
              const std::string& user_data = "");

  /// With a TransportLoss: from now on, drop the DATA of `writer` at random. Counts below.
  void drop_data_of(const fdds::DataWriter* writer);
  /// Datagrams of the armed writer dropped and let through so far.
  std::uint64_t transport_dropped() const;
  std::uint64_t transport_passed() const;
  ~Participant();
  Participant(const Participant&) = delete;
  Participant& operator=(const Participant&) = delete;

  /// The topic `name` of the type of PubSubType (registered once); throws BuildError.
  template <class PubSubType>
  fdds::Topic* topic(const std::string& name) {
    fdds::TypeSupport type(new PubSubType());
    const std::string type_name = type.get_type_name();
    if (!registered_.count(type_name)) {
      throw_if_error(check(type.register_type(participant_), "register_type " + type_name));
      registered_[type_name] = true;
    }
    return value_or_throw(check(participant_->create_topic(name, type_name, fdds::TOPIC_QOS_DEFAULT), "create_topic " + name));
  }

  /// A writer on `topic`, with an optional listener that must outlive the participant; throws.
  fdds::DataWriter* writer(fdds::Topic* topic, const fdds::DataWriterQos& qos, fdds::DataWriterListener* listener = nullptr);
  /// A reader on `topic`, with an optional listener that must outlive the participant; throws.
  fdds::DataReader* reader(fdds::Topic* topic, const fdds::DataReaderQos& qos, fdds::DataReaderListener* listener = nullptr);

  fdds::DomainParticipant* get() { return participant_; }
  int domain_id() const { return domain_id_; }

 private:
  int domain_id_;
  fdds::DomainParticipant* participant_ = nullptr;
  fdds::Publisher* publisher_ = nullptr;
  fdds::Subscriber* subscriber_ = nullptr;
  std::map<std::string, bool> registered_;
  struct LossState;
  std::shared_ptr<LossState> loss_;
};

}  // namespace mapless::dds
