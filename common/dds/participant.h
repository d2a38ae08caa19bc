#pragma once
// One DDS participant per process, created from the mode's XML profile, with one publisher and one
// subscriber. Topics are created on first use and shared by the process's writers and readers.

#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>

#include "dds/msg_traits.h"
#include "dds/qos.h"

namespace stork::dds {

/// Where the participant's settings come from; all optional (see qos.h for the fallbacks).
struct ParticipantOptions {
  Mode mode = Mode::kLockstep;
  std::string qos_file;               ///< empty: ResolveQosFile()
  std::optional<int> domain_id;       ///< overridden by $STORK_DOMAIN_ID
  /// DDS-Security identity when STORK_SECURE=1 (security.h); empty: $STORK_SECURITY_IDENTITY,
  /// else the executable's file name.
  std::string process_name;
  /// kIsolated: the `_udp` profiles for the participant and every Reader/Writer made from it
  /// (UDPv4 only, no data-sharing; qos.h).
  Memory memory = Memory::kShared;
};

class Participant {
 public:
  /// Loads the QoS file, creates the participant from ParticipantProfile(mode, memory) (with the
  /// DDS-Security properties when STORK_SECURE=1 and the $STORK_DDS_TRANSPORT override, see
  /// security.h), a publisher and a subscriber. Throws std::runtime_error on failure.
  explicit Participant(const ParticipantOptions& options);
  ~Participant();
  Participant(const Participant&) = delete;
  Participant& operator=(const Participant&) = delete;

  Mode mode() const { return mode_; }
  Memory memory() const { return memory_; }
  int domain_id() const { return domain_id_; }
  /// True if the participant runs with DDS-Security (authentication, access control, encryption).
  bool secure() const { return secure_; }
  eprosima::fastdds::dds::DomainParticipant* get() const { return participant_; }
  eprosima::fastdds::dds::Publisher* publisher() const { return publisher_; }
  eprosima::fastdds::dds::Subscriber* subscriber() const { return subscriber_; }

  /// The topic `name` of message type Msg, created (and the type registered) on first use.
  template <typename Msg>
  eprosima::fastdds::dds::Topic* GetTopic(const std::string& name = MsgTraits<Msg>::kTopic) {
    return GetTopic(name, eprosima::fastdds::dds::TypeSupport(new typename MsgTraits<Msg>::PubSubType()));
  }

  /// Untyped variant (the type is registered under its own name if not yet registered).
  eprosima::fastdds::dds::Topic* GetTopic(const std::string& name,
                                          eprosima::fastdds::dds::TypeSupport type);

 private:
  Mode mode_;
  Memory memory_ = Memory::kShared;
  int domain_id_ = 0;
  bool secure_ = false;
  eprosima::fastdds::dds::DomainParticipant* participant_ = nullptr;
  eprosima::fastdds::dds::Publisher* publisher_ = nullptr;
  eprosima::fastdds::dds::Subscriber* subscriber_ = nullptr;
  std::mutex mutex_;
  std::map<std::string, eprosima::fastdds::dds::Topic*> topics_;
};

}  // namespace stork::dds
