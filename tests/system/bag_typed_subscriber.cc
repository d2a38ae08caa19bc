// Test helper for test_bag: a typed subscriber (generated SensorData / JointCommand types, the
// lockstep reader profile) that re-serializes every sample it receives and writes it to --out as
// records <topic byte: 0 sensor_data, 1 joint_command><uint32 length><CDR bytes>, until --count
// samples of each arrived or --timeout passed.

#include <chrono>
#include <cstdio>
#include <cstdint>
#include <fstream>
#include <string>
#include <thread>

#include <CLI/CLI.hpp>
#include <fastdds/rtps/common/SerializedPayload.h>

#include "dds/participant.h"
#include "dds/reader.h"
#include "log/log.h"

namespace {

template <typename Msg>
void Dump(std::ofstream& out, std::uint8_t topic, Msg& msg) {
  typename stork::dds::MsgTraits<Msg>::PubSubType type;
  eprosima::fastrtps::rtps::SerializedPayload_t payload(type.m_typeSize);
  type.serialize(&msg, &payload);
  const std::uint32_t n = payload.length;
  out.put(static_cast<char>(topic));
  out.write(reinterpret_cast<const char*>(&n), 4);
  out.write(reinterpret_cast<const char*>(payload.data), n);
}

int DoMain(int argc, char** argv) {
  CLI::App app{"bag_typed_subscriber"};
  int count = 0;
  double timeout = 30.0;
  std::string out_path;
  app.add_option("--count", count)->required();
  app.add_option("--timeout", timeout);
  app.add_option("--out", out_path)->required();
  CLI11_PARSE(app, argc, argv);
  stork::log::Init("bag_typed_subscriber", "warn");

  stork::dds::Participant participant(stork::dds::ParticipantOptions{});
  stork::dds::Reader<stork::msg::SensorData> sensor(participant);
  stork::dds::Reader<stork::msg::JointCommand> command(participant);
  std::ofstream out(out_path, std::ios::binary | std::ios::trunc);
  std::printf("subscribed\n");
  std::fflush(stdout);
  int ns = 0;
  int nc = 0;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout);
  stork::msg::SensorData s;
  stork::msg::JointCommand c;
  while ((ns < count || nc < count) && std::chrono::steady_clock::now() < deadline) {
    bool any = false;
    while (sensor.Take(s)) {
      Dump(out, 0, s);
      ++ns;
      any = true;
    }
    while (command.Take(c)) {
      Dump(out, 1, c);
      ++nc;
      any = true;
    }
    if (!any) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  out.close();
  std::printf("received stork/sensor_data %d\nreceived stork/joint_command %d\n", ns, nc);
  std::fflush(stdout);
  return ns == count && nc == count ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) { return DoMain(argc, argv); }
