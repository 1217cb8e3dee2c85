#include "mapless/dds/participant.hpp"

#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastrtps/xmlparser/XMLProfileManager.h>

#include <cstdlib>
#include <filesystem>
#include <mutex>

namespace mapless::dds {

Status check(const eprosima::fastrtps::types::ReturnCode_t& rc, const std::string& what) {
  if (rc == eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK) return Status::ok();
  return Status::internal(what + " failed (Fast DDS return code " + std::to_string(rc()) + ")");
}

std::string default_profile_dir() {
  if (const char* d = std::getenv("MAPLESS_PROFILES")) return d;
  return MAPLESS_DEFAULT_PROFILE_DIR;
}

Result<Profile> resolve_profile(const std::string& choice, const std::string& profile_dir) {
  if (choice == "udp_loopback" || choice == "shm") {
    const std::string file = (std::filesystem::path(profile_dir) / (choice + ".xml")).string();
    if (!std::filesystem::exists(file)) return Status::not_found("DDS profile file " + file + " does not exist");
    return Profile{file, "mapless_" + choice};
  }
  const auto colon = choice.rfind(':');
  if (colon == std::string::npos || colon == 0 || colon + 1 == choice.size()) {
    return Status::invalid_argument("DDS profile '" + choice + "': expected udp_loopback, shm or FILE.xml:PROFILE");
  }
  const std::string file = choice.substr(0, colon);
  if (!std::filesystem::exists(file)) return Status::not_found("DDS profile file " + file + " does not exist");
  return Profile{file, choice.substr(colon + 1)};
}

Status disable_intraprocess_delivery() {
  eprosima::fastrtps::LibrarySettingsAttributes settings;
  settings.intraprocess_delivery = eprosima::fastrtps::INTRAPROCESS_OFF;
  eprosima::fastrtps::xmlparser::XMLProfileManager::library_settings(settings);
  return Status::ok();
}

Participant::Participant(int domain_id, const Profile& profile, const std::string& name) : domain_id_(domain_id) {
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
  participant_ = value_or_throw(
      check(factory->create_participant(static_cast<fdds::DomainId_t>(domain_id), qos), name + ": create_participant in domain " +
                                                                                            std::to_string(domain_id)));
  try {
    publisher_ = value_or_throw(check(participant_->create_publisher(fdds::PUBLISHER_QOS_DEFAULT), name + ": create_publisher"));
    subscriber_ = value_or_throw(check(participant_->create_subscriber(fdds::SUBSCRIBER_QOS_DEFAULT), name + ": create_subscriber"));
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

fdds::DataWriter* Participant::writer(fdds::Topic* topic, const fdds::DataWriterQos& qos) {
  return value_or_throw(check(publisher_->create_datawriter(topic, qos), "create_datawriter on " + topic->get_name()));
}

fdds::DataReader* Participant::reader(fdds::Topic* topic, const fdds::DataReaderQos& qos, fdds::DataReaderListener* listener) {
  return value_or_throw(check(subscriber_->create_datareader(topic, qos, listener), "create_datareader on " + topic->get_name()));
}

}  // namespace mapless::dds
