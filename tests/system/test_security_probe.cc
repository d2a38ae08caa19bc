// stork-security-probe (test-only): one DDS participant acting as an intruder, an authorised
// publisher or a subscriber for the DDS-Security system tests (test_security.cc). Its identity
// comes from the environment like every Stork process (STORK_SECURE, STORK_SECURITY_DIR,
// STORK_SECURITY_IDENTITY; common/dds/security.h). It prints "ready" once its endpoints exist and
// ends with one line of key=value results.
//
//   intrude   a JointCommand writer (lockstep profile) and a SensorData reader; counts discovered
//             participants, remote writers and readers (DomainParticipantListener), matches and
//             received samples; writes a JointCommand each 10 ms once matched. An endpoint that
//             DDS-Security refuses is reported as "refused".
//   publish   a SensorData writer without data-sharing whose every double is the 8 bytes
//             "STORKPAT", at 100 Hz once a reader matched.
//   subscribe a SensorData reader without data-sharing; counts samples carrying the pattern.

#include <signal.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <memory>
#include <optional>
#include <string>
#include <thread>

#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/domain/DomainParticipantListener.hpp>

#include "dds/participant.h"
#include "dds/reader.h"
#include "dds/writer.h"

namespace fdds = eprosima::fastdds::dds;
using namespace std::chrono_literals;

namespace {

std::atomic<bool> g_stop{false};
void OnSignal(int) { g_stop = true; }

// Same settings as the lockstep stream profiles, but without data-sharing: every sample then goes
// through the participant's transports (UDP with STORK_DDS_TRANSPORT=udp), where it can be captured.
constexpr const char* kNoDataSharingProfiles = R"(<?xml version="1.0" encoding="UTF-8" ?>
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles"><profiles>
  <data_writer profile_name="sectest_writer">
    <topic><historyQos><kind>KEEP_LAST</kind><depth>16</depth></historyQos></topic>
    <qos><reliability><kind>RELIABLE</kind></reliability>
      <data_sharing><kind>OFF</kind></data_sharing></qos>
  </data_writer>
  <data_reader profile_name="sectest_reader">
    <topic><historyQos><kind>KEEP_LAST</kind><depth>16</depth></historyQos></topic>
    <qos><reliability><kind>RELIABLE</kind></reliability>
      <data_sharing><kind>OFF</kind></data_sharing></qos>
  </data_reader>
</profiles></dds>
)";

constexpr char kPattern[9] = "STORKPAT";

double PatternDouble() {
  double d = 0.0;
  std::memcpy(&d, kPattern, sizeof d);
  return d;
}

/// Counts remote participants and endpoints (Fast DDS also reports the participant's own
/// endpoints here: those are skipped by their GUID prefix).
class Discovery : public fdds::DomainParticipantListener {
 public:
  explicit Discovery(const eprosima::fastrtps::rtps::GuidPrefix_t& own) : own_(own) {}
  void on_participant_discovery(fdds::DomainParticipant*,
                                eprosima::fastrtps::rtps::ParticipantDiscoveryInfo&& info) override {
    if (info.status == eprosima::fastrtps::rtps::ParticipantDiscoveryInfo::DISCOVERED_PARTICIPANT &&
        info.info.m_guid.guidPrefix != own_) {
      ++participants;
    }
  }
  void on_publisher_discovery(fdds::DomainParticipant*,
                              eprosima::fastrtps::rtps::WriterDiscoveryInfo&& info) override {
    if (info.status == eprosima::fastrtps::rtps::WriterDiscoveryInfo::DISCOVERED_WRITER &&
        info.info.guid().guidPrefix != own_) {
      ++writers;
    }
  }
  void on_subscriber_discovery(fdds::DomainParticipant*,
                               eprosima::fastrtps::rtps::ReaderDiscoveryInfo&& info) override {
    if (info.status == eprosima::fastrtps::rtps::ReaderDiscoveryInfo::DISCOVERED_READER &&
        info.info.guid().guidPrefix != own_) {
      ++readers;
    }
  }
  std::atomic<int> participants{0}, writers{0}, readers{0};

 private:
  eprosima::fastrtps::rtps::GuidPrefix_t own_;
};

template <typename T, typename... Args>
std::unique_ptr<T> TryCreate(const char* what, Args&&... args) {
  try {
    return std::make_unique<T>(std::forward<Args>(args)...);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: %s\n", what, e.what());
    return nullptr;
  }
}

int Intrude(stork::dds::Participant& participant, double seconds) {
  Discovery discovery(participant.get()->guid().guidPrefix);
  participant.get()->set_listener(&discovery, fdds::StatusMask::none());
  auto commands = TryCreate<stork::dds::Writer<stork::msg::JointCommand>>("JointCommand writer",
                                                                           participant);
  auto sensors = TryCreate<stork::dds::Reader<stork::msg::SensorData>>("SensorData reader",
                                                                        participant);
  auto disturbances = TryCreate<stork::dds::Writer<stork::msg::Disturbance>>("Disturbance writer",
                                                                              participant);
  std::printf("ready\n");
  std::fflush(stdout);
  int sent = 0, received = 0;
  const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  stork::msg::SensorData sd;
  while (!g_stop && std::chrono::steady_clock::now() < until) {
    if (commands && commands->events().matched > 0) {
      stork::msg::JointCommand cmd;
      cmd.header().tick(0);
      if (commands->Write(cmd)) ++sent;
    }
    if (sensors && sensors->WaitTake(sd, 10ms)) {
      ++received;
    } else if (!sensors) {
      std::this_thread::sleep_for(10ms);
    }
  }
  std::printf("secure=%d participants_discovered=%d writers_discovered=%d readers_discovered=%d "
              "command_writer=%s command_readers_matched=%d commands_sent=%d sensor_reader=%s "
              "sensor_writers_matched=%d sensor_samples=%d disturbance_writer=%s "
              "disturbance_readers_matched=%d\n",
              participant.secure() ? 1 : 0, discovery.participants.load(), discovery.writers.load(),
              discovery.readers.load(), commands ? "created" : "refused",
              commands ? commands->events().matched : 0, sent, sensors ? "created" : "refused",
              sensors ? sensors->events().matched : 0, received,
              disturbances ? "created" : "refused",
              disturbances ? disturbances->events().matched : 0);
  participant.get()->set_listener(nullptr);
  return 0;
}

int Publish(stork::dds::Participant& participant, double seconds) {
  stork::dds::Writer<stork::msg::SensorData> writer(participant, stork::dds::kSensorDataTopic,
                                                    std::string("sectest_writer"));
  std::printf("ready\n");
  std::fflush(stdout);
  stork::msg::SensorData sd;
  const double p = PatternDouble();
  sd.joint_position().fill(p);
  sd.joint_velocity().fill(p);
  sd.joint_torque().fill(p);
  int published = 0;
  bool matched = false;
  const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  while (!g_stop && std::chrono::steady_clock::now() < until) {
    if (!matched) matched = writer.WaitMatched(1, 100ms);
    if (!matched) continue;
    sd.header().tick(static_cast<std::uint64_t>(published));
    if (writer.Write(sd)) ++published;
    std::this_thread::sleep_for(10ms);
  }
  std::printf("secure=%d published=%d readers_matched=%d\n", participant.secure() ? 1 : 0,
              published, writer.events().matched);
  return 0;
}

int Subscribe(stork::dds::Participant& participant, double seconds) {
  stork::dds::Reader<stork::msg::SensorData> reader(participant, stork::dds::kSensorDataTopic,
                                                    std::string("sectest_reader"));
  std::printf("ready\n");
  std::fflush(stdout);
  stork::msg::SensorData sd;
  int received = 0, with_pattern = 0;
  const double p = PatternDouble();
  const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  while (!g_stop && std::chrono::steady_clock::now() < until) {
    if (!reader.WaitTake(sd, 50ms)) continue;
    ++received;
    if (std::memcmp(&sd.joint_torque()[9], &p, sizeof p) == 0) ++with_pattern;
  }
  std::printf("secure=%d received=%d with_pattern=%d writers_matched=%d\n",
              participant.secure() ? 1 : 0, received, with_pattern, reader.events().matched);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: stork-security-probe intrude|publish|subscribe SECONDS\n");
    return 2;
  }
  const std::string role = argv[1];
  const double seconds = std::atof(argv[2]);
  if (role != "intrude" && role != "publish" && role != "subscribe") {
    std::fprintf(stderr, "unknown role '%s'\n", role.c_str());
    return 2;
  }
  signal(SIGINT, OnSignal);
  signal(SIGTERM, OnSignal);
  try {
    stork::dds::ParticipantOptions o;
    o.mode = stork::dds::Mode::kLockstep;
    stork::dds::Participant participant(o);
    if (fdds::DomainParticipantFactory::get_instance()->load_XML_profiles_string(
            kNoDataSharingProfiles, std::strlen(kNoDataSharingProfiles)) !=
        eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK) {
      std::fprintf(stderr, "cannot load the test profiles\n");
      return 1;
    }
    if (role == "intrude") return Intrude(participant, seconds);
    if (role == "publish") return Publish(participant, seconds);
    return Subscribe(participant, seconds);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "stork-security-probe: %s\n", e.what());
    std::printf("error=participant\n");
    return 1;
  }
}
