// Test helper for test_bag: publishes SensorData and JointCommand with known content (a function
// of the tick) at a fixed rate over stork_dds's lockstep (reliable, keep-all) profiles, after the
// given number of readers matched, then waits for acknowledgments and prints what it sent.

#include <chrono>
#include <cstdio>
#include <thread>

#include <CLI/CLI.hpp>

#include "dds/participant.h"
#include "dds/writer.h"
#include "log/log.h"

namespace {

int DoMain(int argc, char** argv) {
  CLI::App app{"bag_test_publisher"};
  int count = 2000;
  double rate = 1000.0;
  int readers = 1;
  app.add_option("--count", count)->check(CLI::PositiveNumber);
  app.add_option("--rate", rate)->check(CLI::PositiveNumber);
  app.add_option("--wait-readers", readers)->check(CLI::NonNegativeNumber);
  CLI11_PARSE(app, argc, argv);
  stork::log::Init("bag_test_publisher", "warn");

  stork::dds::Participant participant(stork::dds::ParticipantOptions{});
  stork::dds::Writer<stork::msg::SensorData> sensor(participant);
  stork::dds::Writer<stork::msg::JointCommand> command(participant);
  if (readers > 0 && (!sensor.WaitMatched(readers, std::chrono::seconds(20)) ||
                      !command.WaitMatched(readers, std::chrono::seconds(20)))) {
    std::fprintf(stderr, "bag_test_publisher: readers did not match\n");
    return 3;
  }
  const auto period = std::chrono::duration_cast<std::chrono::steady_clock::duration>(
      std::chrono::duration<double>(1.0 / rate));
  auto next = std::chrono::steady_clock::now();
  int failures = 0;
  for (int k = 0; k < count; ++k) {
    stork::msg::SensorData s;
    s.header().tick(static_cast<unsigned long long>(k));
    s.header().stamp_ns(static_cast<long long>(k) * 1'000'000);
    for (int i = 0; i < 10; ++i) {
      s.joint_position()[i] = k * 0.001 + i;
      s.joint_velocity()[i] = -k * 0.01 - i;
      s.joint_torque()[i] = 0.5 * i;
    }
    s.imu().orientation().w(1.0);
    s.imu().linear_acceleration().z(9.81);
    s.foot_wrench()[0].force().z(100.0 + k);
    stork::msg::JointCommand c;
    c.header().tick(static_cast<unsigned long long>(k));
    c.header().stamp_ns(static_cast<long long>(k) * 1'000'000);
    for (int i = 0; i < 10; ++i) c.torque()[i] = -k - 0.5 * i;
    failures += sensor.Write(s) ? 0 : 1;
    failures += command.Write(c) ? 0 : 1;
    next += period;
    std::this_thread::sleep_until(next);
  }
  sensor.get()->wait_for_acknowledgments(eprosima::fastrtps::Duration_t(10, 0));
  command.get()->wait_for_acknowledgments(eprosima::fastrtps::Duration_t(10, 0));
  std::printf("sent stork/sensor_data %d\nsent stork/joint_command %d\nfailures %d\n", count, count,
              failures);
  std::fflush(stdout);
  return failures == 0 ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) { return DoMain(argc, argv); }
