// stork-planner: the TP-MPC swing-foot planner (docs/planner.md). A thin shell: flags, config, DDS
// wiring around stork::planner::SwingPlanner, one SwingPlan per RobotState (header.tick = the
// RobotState's tick), and an exit summary.

#include <signal.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>

#include <CLI/CLI.hpp>
#include <spdlog/spdlog.h>

#include "config/config.h"
#include "dds/participant.h"
#include "dds/reader.h"
#include "dds/writer.h"
#include "log/log.h"
#include "rt/realtime.h"
#include "planner_config.h"
#include "planner_conversions.h"
#include "stand_reference.h"
#include "swing_planner.h"

namespace {

namespace fs = std::filesystem;
using stork::planner::StancePhase;

std::atomic<bool> g_stop{false};
void OnSignal(int) { g_stop = true; }

constexpr int kExitOk = 0;
constexpr int kExitFailure = 1;
constexpr int kExitUsage = 2;

/// deploy/config/planner.yaml next to the executable's tree (../deploy, ../../deploy, ...), else
/// the source tree's copy.
std::string DefaultConfigPath() {
  std::error_code ec;
  fs::path dir = fs::read_symlink("/proc/self/exe", ec).parent_path();
  for (int up = 0; up < 4 && !ec && !dir.empty(); ++up, dir = dir.parent_path()) {
    if (fs::exists(dir / "deploy/config/planner.yaml")) {
      return (dir / "deploy/config/planner.yaml").string();
    }
  }
  return STORK_DEFAULT_PLANNER_CONFIG;
}

struct Counters {
  std::uint64_t states = 0;
  std::uint64_t rejected = 0;
  std::uint64_t skipped = 0;  // realtime: older states dropped for the newest
  std::uint64_t mpc = 0;      // plans solved by the TP-MPC (hold phase)
  std::uint64_t shifted = 0;
  double max_solve_us = 0.0;
};

int Run(stork::planner::SwingPlanner& planner, stork::dds::Mode mode) {
  const auto& p = planner.config().tpmpc;
  spdlog::info("TP-MPC: {} stance, horizon {} x {} s = {} s, {} variables, {} constraints",
               p.stance == stork::Foot::kLeft ? "left" : "right", p.horizon, p.dt,
               p.horizon * p.dt, planner.tpmpc().num_variables(),
               planner.tpmpc().num_constraints());
  spdlog::info("model: m_b {} kg, m_st {} kg, m_sw {} kg, l = ({}, {}, {}) m, L_leg {} m",
               p.torso_mass, p.stance_leg_mass, p.swing_leg_mass, p.hip_offset.x(),
               p.hip_offset.y(), p.hip_offset.z(), p.leg_length_max);

  stork::dds::ParticipantOptions options;
  options.mode = mode;
  stork::dds::Participant participant(options);
  stork::dds::Reader<stork::msg::RobotState> reader(participant);
  stork::dds::Writer<stork::msg::SwingPlan> writer(participant);
  spdlog::info("{} mode on DDS domain {}", stork::dds::ModeName(mode), participant.domain_id());

  stork::msg::RobotState state_msg;
  stork::msg::SwingPlan plan_msg;
  stork::planner::PlannerInput input;
  stork::dds::RejectionCounter rejections;
  Counters counters;
  StancePhase last_phase = StancePhase::kDoubleSupport;
  while (!g_stop) {
    if (!reader.WaitTake(state_msg, std::chrono::milliseconds(100))) continue;
    if (mode == stork::dds::Mode::kRealtime) {
      counters.skipped += static_cast<std::uint64_t>(reader.TakeLatest(state_msg));
    }
    ++counters.states;
    if (!stork::planner::FromMsg(state_msg, input, rejections)) {
      ++counters.rejected;
      spdlog::warn("tick {}: RobotState rejected ({}); publishing the fallback plan",
                   state_msg.header().tick(), rejections.last_field);
    }
    const stork::planner::SwingPlanResult& plan = planner.Step(input);
    stork::planner::ToMsg(plan, input.state.stamp, plan_msg);
    writer.Write(plan_msg);

    if (planner.phase() == StancePhase::kHold) ++counters.mpc;
    if (plan.shifted) ++counters.shifted;
    counters.max_solve_us = std::max(counters.max_solve_us, plan.solve_time_us);
    if (planner.phase() != last_phase) {
      spdlog::info("tick {}: phase {} -> {}", state_msg.header().tick(),
                   stork::planner::ToString(last_phase), stork::planner::ToString(planner.phase()));
      last_phase = planner.phase();
    }
  }
  spdlog::info("stopped: {} states ({} rejected, {} skipped), {} TP-MPC plans, {} shifted, "
               "max solve {:.1f} us",
               counters.states, counters.rejected, counters.skipped, counters.mpc,
               counters.shifted, counters.max_solve_us);
  return kExitOk;
}

int DoMain(int argc, char** argv) {
  CLI::App app{"stork-planner: TP-MPC swing-foot planner (paper section 2), RobotState -> SwingPlan"};
  std::string config_path = DefaultConfigPath();
  std::string mode_name = "lockstep";
  std::string log_level = "info";
  std::string log_file;
  app.add_option("--config", config_path, "planner config (YAML)")->capture_default_str();
  app.add_option("--mode", mode_name, "timing mode")
      ->check(CLI::IsMember({"lockstep", "realtime"}))
      ->capture_default_str();
  app.add_option("--log-level", log_level, "trace|debug|info|warn|error")
      ->check(CLI::IsMember({"trace", "debug", "info", "warn", "error", "off"}))
      ->capture_default_str();
  app.add_option("--log-file", log_file, "append the log to this file too");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? kExitOk : kExitUsage;
  }

  stork::log::Init("stork-planner", log_level, log_file);
  stork::rt::PrepareRealtimeProcess();  // SCHED_FIFO (deploy/stork up): memory locked
  signal(SIGINT, OnSignal);
  signal(SIGTERM, OnSignal);
  // A bad config or URDF refuses the start (exit 2); a failure while running is exit 1.
  std::unique_ptr<stork::planner::SwingPlanner> planner;
  try {
    planner = std::make_unique<stork::planner::SwingPlanner>(
        stork::planner::LoadPlannerConfigWithStand(config_path));
  } catch (const std::exception& e) {
    spdlog::error("{}", e.what());
    return kExitUsage;
  }
  spdlog::info("config {}", config_path);
  try {
    return Run(*planner, stork::dds::ParseMode(mode_name));
  } catch (const std::exception& e) {
    spdlog::error("{}", e.what());
    return kExitFailure;
  }
}

}  // namespace

int main(int argc, char** argv) { return DoMain(argc, argv); }
