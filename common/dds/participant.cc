#include "dds/participant.h"

#include <stdexcept>

#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <spdlog/spdlog.h>

#include "dds/security.h"

namespace fdds = eprosima::fastdds::dds;

namespace stork::dds {

Participant::Participant(const ParticipantOptions& options)
    : mode_(options.mode), memory_(options.memory) {
  LoadQosProfiles(ResolveQosFile(options.qos_file));
  domain_id_ = ResolveDomainId(options.domain_id);
  const std::string profile = ParticipantProfile(mode_, memory_);
  auto* factory = fdds::DomainParticipantFactory::get_instance();
  const SecurityConfig security = ResolveSecurity(options.process_name);
  fdds::DomainParticipantQos qos;
  if (factory->get_participant_qos_from_profile(profile, qos) !=
      eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK) {
    throw std::runtime_error("no participant profile " + profile + " in the loaded QoS file");
  }
  const bool transport_override = ApplyTransportOverride(qos);
  const bool id_override = ApplyParticipantIdOverride(qos);
  if (security.enabled || transport_override || id_override) {
    // The profile's QoS plus the dds.sec.* properties / transports / participant id, nothing
    // else (security.h).
    AddSecurityProperties(security, qos);
    participant_ = factory->create_participant(static_cast<fdds::DomainId_t>(domain_id_), qos);
  } else {
    participant_ = factory->create_participant_with_profile(
        static_cast<fdds::DomainId_t>(domain_id_), profile);
  }
  if (participant_ == nullptr) {
    throw std::runtime_error("cannot create DDS participant from profile " + profile +
                             (security.enabled ? " with DDS-Security identity " + security.identity +
                                                     " from " + security.dir +
                                                     " (Fast DDS rejected the certificates, "
                                                     "governance or permissions; see its log)"
                                               : std::string()));
  }
  secure_ = security.enabled;
  if (secure_) {
    spdlog::info("DDS-Security on: identity {} from {}", security.identity, security.dir);
  }
  publisher_ = participant_->create_publisher(fdds::PUBLISHER_QOS_DEFAULT);
  subscriber_ = participant_->create_subscriber(fdds::SUBSCRIBER_QOS_DEFAULT);
  if (publisher_ == nullptr || subscriber_ == nullptr) {
    throw std::runtime_error("cannot create DDS publisher/subscriber");
  }
  spdlog::debug("DDS participant on domain {} ({} profiles)", domain_id_, ModeName(mode_));
}

Participant::~Participant() {
  if (participant_ != nullptr) {
    participant_->delete_contained_entities();
    fdds::DomainParticipantFactory::get_instance()->delete_participant(participant_);
  }
}

fdds::Topic* Participant::GetTopic(const std::string& name, fdds::TypeSupport type) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (auto it = topics_.find(name); it != topics_.end()) return it->second;
  const std::string type_name = type.get_type_name();
  if (participant_->find_type(type_name).empty()) {
    if (type.register_type(participant_) != eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK) {
      throw std::runtime_error("cannot register DDS type " + type_name);
    }
  }
  fdds::Topic* topic = participant_->create_topic(name, type_name, fdds::TOPIC_QOS_DEFAULT);
  if (topic == nullptr) throw std::runtime_error("cannot create DDS topic " + name);
  topics_.emplace(name, topic);
  return topic;
}

}  // namespace stork::dds
