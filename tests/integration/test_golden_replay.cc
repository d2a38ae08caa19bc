// Golden replay (docs/experiments.md): a committed MCAP recording (tests/data/golden/) holds the
// SensorData and JointCommand streams of a short closed-loop run (simulator core -> estimator (KF)
// -> TP-MPC -> WBC, the in-process loop's tick order). The test replays the recorded SensorData
// through fresh estimator, planner and WBC cores with the committed configs, tick by tick, and
// requires every produced JointCommand to equal the recorded one bit for bit. Any change of
// controller behaviour (code, configs, compiler flags that change floating-point results) fails it.
//
// The recording is made by this binary on purpose:
//   test_golden_replay --refresh [--duration S] [--out FILE]     (or: deploy/stork golden refresh)
// It runs the simulator core and feeds the controllers exactly what the replay feeds them: the
// SensorSample serialised to CDR (fastddsgen's SensorDataPubSubType) and deserialised again, so
// recording and replay share one code path (ControllerStack below).
#define CATCH_CONFIG_RUNNER
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include <fastdds/rtps/common/SerializedPayload.h>
#include <joint_commandPubSubTypes.h>
#include <sensor_dataPubSubTypes.h>

#include "dds/conversions.h"
#include "estimator.h"
#include "estimator_config.h"
#include "idl.h"
#include "in_process_loop.h"
#include "mcap_reader.h"
#include "mcap_writer.h"
#include "planner_config.h"
#include "sim/simulator.h"
#include "swing_planner.h"
#include "whole_body_controller.h"

namespace {

using namespace stork;

const std::string kConfigDir = std::string(STORK_SOURCE_DIR) + "/deploy/config";
const std::string kGoldenFile = std::string(STORK_SOURCE_DIR) + "/tests/data/golden/tpmpc_kf.mcap";
constexpr const char* kSensorTopic = "stork/sensor_data";
constexpr const char* kCommandTopic = "stork/joint_command";

std::string Join(const std::string& dir, const std::string& file) { return dir + "/" + file; }

/// Estimator (KF) -> planner -> WBC, constructed exactly as stork::loop::InProcessLoop does.
class ControllerStack {
 public:
  ControllerStack(const std::string& dir, wbc::Scheme scheme) {
    estimator::EstimatorFileConfig est = estimator::LoadEstimatorConfig(Join(dir, "estimator.yaml"));
    model_ = dyn::LoadUrdfModel(est.urdf_path, {kJointNames.begin(), kJointNames.end()});
    estimator_ = std::make_unique<estimator::Estimator>(est.estimator, model_);
    wbc::WbcConfig wcfg;
    if (std::ifstream(Join(dir, "wbc.yaml")).good()) {
      wcfg = wbc::LoadWbcConfig(Join(dir, "wbc.yaml"));
    } else {
      wcfg = wbc::DefaultWbcConfig(sim::LoadSimConfig(Join(dir, "sim.yaml")).urdf_path);
    }
    wcfg.scheme = scheme;
    wbc_ = std::make_unique<wbc::WholeBodyController>(wcfg);
    if (scheme == wbc::Scheme::kTpmpc) {
      planner::PlannerConfig pcfg = planner::LoadPlannerConfig(Join(dir, "planner.yaml"));
      const double side = wcfg.stand.stance == Foot::kLeft ? 1.0 : -1.0;
      pcfg.tpmpc.stance = wcfg.stand.stance;
      pcfg.reference.sole_centre_in_foot =
          Eigen::Vector3d(wcfg.contact.sole_centre_x + wcfg.stand.com_offset.x(),
                          -side * wcfg.stand.com_offset.y(), -wcfg.contact.sole_depth);
      pcfg.reference.com_height = wcfg.stand.com_offset.z();
      planner_ = std::make_unique<planner::SwingPlanner>(pcfg);
    }
    estimator_->Reset();
    wbc_->Reset();
  }

  /// One tick: SensorData k -> JointCommand k (header.sent_ns = 0, so the output is deterministic).
  msg::JointCommand Step(const msg::SensorData& in) {
    SensorSample sample;
    if (!dds::FromMsg(in, sample, rejections_)) {
      throw std::runtime_error("recorded SensorData rejected: " + rejections_.last_field);
    }
    const estimator::RobotStateEstimate& est = estimator_->Update(sample);
    const planner::SwingPlanResult* plan = nullptr;
    wbc::SwingReference ref;
    if (planner_) {
      planner::PlannerInput pin;
      pin.state = est.state;
      pin.foot_contact = est.foot_contact;
      pin.com_position = est.com_position;
      plan = &planner_->Step(pin);
      if (plan->valid) {
        ref = loop::SampleSwingPlan(*plan, wbc_->config().plan_lookahead);
      } else {
        plan = nullptr;
      }
    }
    const wbc::WbcOutput& out = wbc_->Step(est.state, plan ? &ref : nullptr, !est.valid);
    msg::JointCommand cmd;
    dds::ToMsg(out.command, cmd);
    cmd.header().sent_ns(0);
    return cmd;
  }

 private:
  dyn::Model model_;
  std::unique_ptr<estimator::Estimator> estimator_;
  std::unique_ptr<planner::SwingPlanner> planner_;
  std::unique_ptr<wbc::WholeBodyController> wbc_;
  dds::RejectionCounter rejections_;
};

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

/// Records `duration` s of the tpmpc + KF closed loop into `path`. Returns ticks recorded.
std::uint64_t Refresh(const std::string& path, double duration) {
  const sim::SimConfig scfg = sim::LoadSimConfig(Join(kConfigDir, "sim.yaml"));
  sim::Simulator simulator(scfg);
  simulator.Reset();
  ControllerStack stack(kConfigDir, wbc::Scheme::kTpmpc);

  bag::McapWriterOptions wopt;
  wopt.library = "stork test_golden_replay --refresh";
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

  const auto n = static_cast<std::uint64_t>(std::llround(duration / scfg.control_period));
  std::uint64_t k = 0;
  for (; k < n; ++k) {
    msg::SensorData sd;
    dds::ToMsg(simulator.Sense(), sd);
    sd.header().sent_ns(0);
    const bag::Bytes sd_bytes = Serialize<msg::SensorDataPubSubType>(sd);
    // What the replay will see: the bytes, deserialised.
    const msg::JointCommand cmd =
        stack.Step(Deserialize<msg::SensorDataPubSubType, msg::SensorData>(sd_bytes));
    const bag::Bytes cmd_bytes = Serialize<msg::JointCommandPubSubType>(cmd);
    const auto stamp = static_cast<std::uint64_t>(sd.header().stamp_ns());
    writer.Write(c_sensor, static_cast<std::uint32_t>(k), stamp, stamp, sd_bytes.data(),
                 sd_bytes.size());
    writer.Write(c_cmd, static_cast<std::uint32_t>(k), stamp, stamp, cmd_bytes.data(),
                 cmd_bytes.size());
    TorqueCommand tc;
    dds::RejectionCounter rc;
    if (!dds::FromMsg(cmd, tc, rc)) throw std::runtime_error("controller produced a bad command");
    simulator.ApplyCommand(tc);
    try {
      simulator.Step();
    } catch (const std::exception& e) {  // a fall that breaks the integrator ends the recording
      std::fprintf(stderr, "refresh: simulator stopped at tick %llu: %s\n",
                   static_cast<unsigned long long>(k), e.what());
      ++k;
      break;
    }
  }
  bag::Metadata meta;
  meta.name = "stork.golden";
  meta.metadata = {{"scheme", "tpmpc"}, {"estimator", "kf"}, {"source", "in-process sim core"},
                   {"ticks", std::to_string(k)}, {"verdict", simulator.verdict().Describe()}};
  writer.AddMetadata(meta);
  writer.Close();
  std::printf("refresh: wrote %llu ticks (%.3f s) to %s (%llu bytes); verdict: %s\n",
              static_cast<unsigned long long>(k), static_cast<double>(k) * scfg.control_period,
              path.c_str(), static_cast<unsigned long long>(writer.file_size()),
              simulator.verdict().Describe().c_str());
  return k;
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
  REQUIRE(sensors.size() >= 500);
  REQUIRE(commands.size() == sensors.size());

  ControllerStack stack(kConfigDir, wbc::Scheme::kTpmpc);
  std::size_t mismatches = 0;
  std::size_t first_mismatch = sensors.size();
  double max_diff = 0.0;
  for (std::size_t k = 0; k < sensors.size(); ++k) {
    const auto sd = Deserialize<msg::SensorDataPubSubType, msg::SensorData>(sensors[k]);
    const msg::JointCommand produced = stack.Step(sd);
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
}

int main(int argc, char** argv) {
  // --refresh [--duration S] [--out FILE]: rewrite the recording; anything else goes to Catch.
  bool refresh = false;
  double duration = 1.2;  // ~470 B per tick (noisy doubles barely compress): ~560 KB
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
