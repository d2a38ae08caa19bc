// Golden replay (docs/experiments.md): a committed MCAP recording (tests/data/golden/) holds the
// SensorData and JointCommand streams of a short closed-loop run (simulator core -> estimator (KF)
// -> TP-MPC -> WBC, the in-process loop's tick order). The test replays the recorded SensorData
// through fresh estimator, planner and WBC cores with the committed configs, tick by tick, and
// requires every produced JointCommand to equal the recorded one bit for bit. Any change of
// controller behaviour (code, configs, compiler flags that change floating-point results) fails it.
//
// The recording is made by this binary on purpose:
//   test_golden_replay --refresh [--duration S] [--out FILE]     (or: deploy/stork golden refresh)
// It runs stork::loop::InProcessLoop (simulator core + the loop's ControllerStack) and, through
// the loop's sensor hook, feeds the controllers exactly what the replay feeds them: the
// SensorSample serialised to CDR (fastddsgen's SensorDataPubSubType) and deserialised again, so
// recording and replay share one tick (stork::loop::ControllerStack).
#define CATCH_CONFIG_RUNNER
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include <fastdds/rtps/common/SerializedPayload.h>
#include <joint_commandPubSubTypes.h>
#include <sensor_dataPubSubTypes.h>

#include "dds/conversions.h"
#include "idl.h"
#include "controller_stack.h"
#include "in_process_loop.h"
#include "mcap_reader.h"
#include "mcap_writer.h"

namespace {

using namespace stork;

const std::string kConfigDir = std::string(STORK_SOURCE_DIR) + "/deploy/config";
const std::string kGoldenFile = std::string(STORK_SOURCE_DIR) + "/tests/data/golden/tpmpc_kf.mcap";
constexpr const char* kSensorTopic = "stork/sensor_data";
constexpr const char* kCommandTopic = "stork/joint_command";

template <class PubSub, class Msg>
bag::Bytes Serialize(const Msg& m) {
  PubSub type;
  eprosima::fastrtps::rtps::SerializedPayload_t payload(type.m_typeSize);
  Msg copy = m;
  if (!type.serialize(&copy, &payload)) throw std::runtime_error("CDR serialisation failed");
  return bag::Bytes(payload.data, payload.data + payload.length);
}

template <class PubSub, class Msg>
Msg Deserialize(const bag::Bytes& bytes) {
  PubSub type;
  eprosima::fastrtps::rtps::SerializedPayload_t payload(static_cast<std::uint32_t>(bytes.size()));
  std::memcpy(payload.data, bytes.data(), bytes.size());
  payload.length = static_cast<std::uint32_t>(bytes.size());
  Msg m;
  if (!type.deserialize(&payload, &m)) throw std::runtime_error("CDR deserialisation failed");
  return m;
}

/// SensorData k -> JointCommand k through the loop's ControllerStack (the KF), as the replay
/// sees it: header.sent_ns = 0, so the output is deterministic.
msg::JointCommand ReplayTick(loop::ControllerStack& stack, const msg::SensorData& in,
                             bool* in_hold = nullptr) {
  SensorSample sample;
  dds::RejectionCounter rejections;
  if (!dds::FromMsg(in, sample, rejections)) {
    throw std::runtime_error("recorded SensorData rejected: " + rejections.last_field);
  }
  const wbc::WbcOutput& out = stack.Step(sample);
  if (in_hold != nullptr) *in_hold = out.phase == wbc::StandPhase::kHold;
  msg::JointCommand cmd;
  dds::ToMsg(out.command, cmd);
  cmd.header().sent_ns(0);
  return cmd;
}

/// Records `duration` s of the tpmpc + KF closed loop (stork::loop::InProcessLoop) into `path`.
/// Each tick's SensorSample goes through its CDR serialisation before the estimator sees it, so
/// the controllers get exactly what the replay feeds them. Returns ticks recorded.
std::uint64_t Refresh(const std::string& path, double duration) {
  bag::McapWriterOptions wopt;
  wopt.library = "stork test_golden_replay --refresh";
  wopt.zstd_level = 19;  // a committed file: smallest over fastest
  bag::McapWriter writer(path, wopt);
  const auto& idl = bag::IdlCatalog::Embedded();
  auto text = [](const std::string& s) { return bag::Bytes(s.begin(), s.end()); };
  const std::uint16_t s_sensor = writer.AddSchema(
      "stork::msg::SensorData", "omgidl", text(idl.SelfContained("stork::msg::SensorData")));
  const std::uint16_t s_cmd = writer.AddSchema(
      "stork::msg::JointCommand", "omgidl", text(idl.SelfContained("stork::msg::JointCommand")));
  const std::uint16_t c_sensor =
      writer.AddChannel(kSensorTopic, "cdr", s_sensor, {{"dds_type", "stork::msg::SensorData"}});
  const std::uint16_t c_cmd =
      writer.AddChannel(kCommandTopic, "cdr", s_cmd, {{"dds_type", "stork::msg::JointCommand"}});

  loop::LoopOptions opt;
  opt.config_dir = kConfigDir;
  opt.scheme = wbc::Scheme::kTpmpc;
  opt.kalman_filter = true;
  opt.duration = duration;
  opt.stop_on_failure = false;
  bag::Bytes sd_bytes;
  std::int64_t stamp = 0;
  opt.sensor_hook = [&](SensorSample& sense) {
    msg::SensorData sd;
    dds::ToMsg(sense, sd);
    sd.header().sent_ns(0);
    sd_bytes = Serialize<msg::SensorDataPubSubType>(sd);
    stamp = sd.header().stamp_ns();
    const auto back = Deserialize<msg::SensorDataPubSubType, msg::SensorData>(sd_bytes);
    dds::RejectionCounter rc;
    if (!dds::FromMsg(back, sense, rc)) throw std::runtime_error("SensorData round trip rejected");
  };
  std::uint64_t ticks = 0;
  opt.tick_hook = [&](std::uint64_t k, const SensorSample&, const wbc::WbcOutput& out) {
    msg::JointCommand cmd;
    dds::ToMsg(out.command, cmd);
    cmd.header().sent_ns(0);
    const bag::Bytes cmd_bytes = Serialize<msg::JointCommandPubSubType>(cmd);
    const auto t = static_cast<std::uint64_t>(stamp);
    writer.Write(c_sensor, static_cast<std::uint32_t>(k), t, t, sd_bytes.data(), sd_bytes.size());
    writer.Write(c_cmd, static_cast<std::uint32_t>(k), t, t, cmd_bytes.data(), cmd_bytes.size());
    ticks = k + 1;
  };
  loop::InProcessLoop loop(opt);
  const loop::LoopSummary sum = loop.Run();
  if (!sum.failure_detail.empty()) {  // a fall that breaks the integrator ends the recording
    std::fprintf(stderr, "refresh: simulator stopped at tick %llu: %s\n",
                 static_cast<unsigned long long>(ticks - 1), sum.failure_detail.c_str());
  }
  const std::string verdict = loop.simulator().verdict().Describe();
  const double period = loop.sim_config().control_period;
  bag::Metadata meta;
  meta.name = "stork.golden";
  meta.metadata = {{"scheme", "tpmpc"}, {"estimator", "kf"}, {"source", "in-process sim core"},
                   {"ticks", std::to_string(ticks)}, {"verdict", verdict}};
  writer.AddMetadata(meta);
  writer.Close();
  std::printf("refresh: wrote %llu ticks (%.3f s) to %s (%llu bytes); verdict: %s\n",
              static_cast<unsigned long long>(ticks), static_cast<double>(ticks) * period,
              path.c_str(), static_cast<unsigned long long>(writer.file_size()), verdict.c_str());
  return ticks;
}

}  // namespace

TEST_CASE("golden replay: recorded SensorData reproduce the recorded JointCommands bit for bit",
          "[integration]") {
  REQUIRE(std::ifstream(kGoldenFile).good());
  bag::McapReader reader(kGoldenFile);
  std::optional<std::uint16_t> c_sensor, c_cmd;  // channel ids start at 0
  std::vector<bag::Bytes> sensors, commands;
  bag::ScanVisitor v;
  v.channel = [&](const bag::Channel& c) {
    if (c.topic == kSensorTopic) c_sensor = c.id;
    if (c.topic == kCommandTopic) c_cmd = c.id;
  };
  v.message = [&](const bag::Message& m) {
    if (m.channel_id == c_sensor) sensors.push_back(m.data);
    if (m.channel_id == c_cmd) commands.push_back(m.data);
  };
  reader.Scan(v);
  REQUIRE(c_sensor.has_value());
  REQUIRE(c_cmd.has_value());
  REQUIRE(sensors.size() >= 3000);
  REQUIRE(commands.size() == sensors.size());

  loop::ControllerStack stack(kConfigDir, wbc::Scheme::kTpmpc);
  std::size_t mismatches = 0;
  std::size_t hold_ticks = 0;  // ticks of the WBC's one-foot hold (it tracks the TP-MPC plan)
  std::size_t first_mismatch = sensors.size();
  double max_diff = 0.0;
  for (std::size_t k = 0; k < sensors.size(); ++k) {
    const auto sd = Deserialize<msg::SensorDataPubSubType, msg::SensorData>(sensors[k]);
    bool in_hold = false;
    const msg::JointCommand produced = ReplayTick(stack, sd, &in_hold);
    if (in_hold) ++hold_ticks;
    const auto recorded = Deserialize<msg::JointCommandPubSubType, msg::JointCommand>(commands[k]);
    REQUIRE(produced.header().tick() == recorded.header().tick());
    bool equal = std::memcmp(produced.torque().data(), recorded.torque().data(),
                             sizeof(double) * produced.torque().size()) == 0;
    equal = equal && Serialize<msg::JointCommandPubSubType>(produced) == commands[k];
    if (!equal) {
      ++mismatches;
      if (first_mismatch == sensors.size()) first_mismatch = k;
      for (std::size_t j = 0; j < produced.torque().size(); ++j) {
        max_diff = std::max(max_diff, std::abs(produced.torque()[j] - recorded.torque()[j]));
      }
    }
  }
  INFO("ticks " << sensors.size() << ", mismatching " << mismatches << ", first at tick "
                << first_mismatch << ", max |torque difference| " << max_diff
                << " N m. If the change of controller behaviour is intended, refresh the recording: "
                   "deploy/stork golden refresh (docs/experiments.md)");
  CHECK(mismatches == 0);
  // The recording covers the lift-off into the one-foot stance: the plan and the swing task run.
  CHECK(hold_ticks >= 200);
}

int main(int argc, char** argv) {
  // --refresh [--duration S] [--out FILE]: rewrite the recording; anything else goes to Catch.
  bool refresh = false;
  // Through the lift-off (~1.8 s) into the one-foot hold (from 3.0 s the WBC tracks the TP-MPC
  // plan with the swing task); noisy doubles barely compress: ~440 B per tick at zstd 19.
  double duration = 3.3;
  std::string out = kGoldenFile;
  std::vector<char*> rest{argv[0]};
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--refresh") {
      refresh = true;
    } else if (a == "--duration" && i + 1 < argc) {
      duration = std::stod(argv[++i]);
    } else if (a == "--out" && i + 1 < argc) {
      out = argv[++i];
    } else {
      rest.push_back(argv[i]);
    }
  }
  if (refresh) {
    try {
      return Refresh(out, duration) > 0 ? 0 : 1;
    } catch (const std::exception& e) {
      std::fprintf(stderr, "refresh failed: %s\n", e.what());
      return 1;
    }
  }
  return Catch::Session().run(static_cast<int>(rest.size()), rest.data());
}
