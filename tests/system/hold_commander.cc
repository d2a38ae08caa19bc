// stork-hold-commander (test-only): holds the double-support stance with a joint PD,
// tau = kp (q_stance - q) - kd qd (sim_config.h StanceHoldTorque, the same hold the simulator
// settles with), one JointCommand per SensorData with the sample's tick. Stands in for the balance
// stack in system tests and in `deploy/stork up` until the controllers exist.
//   lockstep: answers every SensorData in order (the simulator waits for each tick's command);
//   realtime: answers the newest SensorData only.

#include <signal.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <string>
#include <thread>

#include <CLI/CLI.hpp>
#include <spdlog/spdlog.h>

#include "dds/conversions.h"
#include "dds/participant.h"
#include "dds/reader.h"
#include "dds/writer.h"
#include "log/log.h"
#include "sim/sim_config.h"

namespace {

std::atomic<bool> g_stop{false};
void OnSignal(int) { g_stop = true; }

std::string DefaultSimConfigPath() {
  namespace fs = std::filesystem;
  std::error_code ec;
  fs::path dir = fs::read_symlink("/proc/self/exe", ec).parent_path();
  for (int up = 0; up < 4 && !ec && !dir.empty(); ++up, dir = dir.parent_path()) {
    if (fs::exists(dir / "deploy/config/sim.yaml")) return (dir / "deploy/config/sim.yaml").string();
  }
  const fs::path src = fs::path(STORK_SOURCE_DIR) / "deploy/config/sim.yaml";
  return fs::exists(src) ? src.string() : std::string();
}

int DoMain(int argc, char** argv) {
  CLI::App app{"stork-hold-commander: joint PD hold of the stance (test-only stand-in controller)"};
  std::string config_path, mode = "lockstep", log_level = "info";
  double duration = 0.0;
  app.add_option("--config", config_path, "simulator config for the stance and PD gains "
                                          "(default: deploy/config/sim.yaml, as stork-sim)");
  app.add_option("--mode", mode, "timing mode")->check(CLI::IsMember({"lockstep", "realtime"}));
  app.add_option("--duration", duration, "wall-clock seconds to run, 0 = until SIGINT/SIGTERM")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--log-level", log_level, "trace, debug, info, warn, error")
      ->check(CLI::IsMember({"trace", "debug", "info", "warn", "error", "off"}));
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  stork::log::Init("stork-hold-commander", log_level);
  signal(SIGINT, OnSignal);
  signal(SIGTERM, OnSignal);

  stork::sim::StanceConfig stance;
  try {
    if (config_path.empty()) config_path = DefaultSimConfigPath();
    if (!config_path.empty()) stance = stork::sim::LoadSimConfig(config_path).stance;
  } catch (const std::exception& e) {
    spdlog::error("{}", e.what());
    return 2;
  }

  stork::dds::ParticipantOptions o;
  o.mode = stork::dds::ParseMode(mode);
  stork::dds::Participant participant(o);
  stork::dds::Reader<stork::msg::SensorData> sensors(participant);
  stork::dds::Writer<stork::msg::JointCommand> commands(participant);

  // A command written before our writer has matched the simulator's reader would be lost.
  while (!g_stop && !commands.WaitMatched(1, std::chrono::milliseconds(100))) {
  }
  spdlog::info("{}: matched; holding the stance (knee {:.3f} rad, kp {}, kd {})", mode, stance.knee,
               stance.kp, stance.kd);

  const auto t_end = std::chrono::steady_clock::now() +
                     std::chrono::milliseconds(static_cast<long>(duration * 1e3));
  stork::msg::SensorData in;
  stork::msg::JointCommand out;
  stork::SensorSample sample;
  stork::TorqueCommand command;
  stork::dds::RejectionCounter rejected;
  std::uint64_t sent = 0;
  while (!g_stop && (duration == 0.0 || std::chrono::steady_clock::now() < t_end)) {
    if (!sensors.WaitTake(in, std::chrono::milliseconds(100))) continue;
    if (o.mode == stork::dds::Mode::kRealtime) sensors.TakeLatest(in);
    if (!stork::dds::FromMsg(in, sample, rejected)) {
      spdlog::warn("tick {}: SensorData rejected ({}), no command", in.header().tick(), rejected.last_field);
      continue;
    }
    command.stamp = sample.stamp;
    command.torque = stork::sim::StanceHoldTorque(stance, sample.joint_position, sample.joint_velocity);
    stork::dds::ToMsg(command, out);
    if (commands.Write(out)) ++sent;
  }
  std::printf("stork-hold-commander: %llu commands sent, %llu sensor samples rejected\n",
              static_cast<unsigned long long>(sent), static_cast<unsigned long long>(rejected.total()));
  return 0;
}

}  // namespace

int main(int argc, char** argv) { return DoMain(argc, argv); }
