// stork-estimator: the floating-base state estimator process. A thin shell: flags, config, DDS
// wiring around stork::estimator::Estimator (estimator.h), and rejection counts at exit.
// Subscribes SensorData (and GroundTruth with --estimator perfect), publishes one RobotState per
// SensorData with header.tick = that SensorData's tick (docs/estimator.md).

#include <signal.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <spdlog/spdlog.h>

#include "dds/clock.h"
#include "dds/conversions.h"
#include "dds/participant.h"
#include "dds/reader.h"
#include "dds/watchdog.h"
#include "dds/writer.h"
#include "estimator.h"
#include "estimator_config.h"
#include "estimator_conversions.h"
#include "log/log.h"
#include "rt/realtime.h"
#include "model/model.h"

namespace {

namespace fs = std::filesystem;
namespace est = stork::estimator;
using stork::dds::Mode;

std::atomic<bool> g_stop{false};
void OnSignal(int) { g_stop = true; }

constexpr int kExitOk = 0;
constexpr int kExitFailure = 1;
constexpr int kExitUsage = 2;
constexpr auto kPoll = std::chrono::milliseconds(100);  // wake-up period to notice SIGINT
constexpr auto kTruthTimeout = std::chrono::seconds(1);  // perfect, lockstep: wait for the tick's truth

/// deploy/config/estimator.yaml from the working directory, else next to the executable's tree
/// (../deploy, ../../deploy, ...), else the source tree's copy.
std::string DefaultConfigPath() {
  const fs::path rel = "deploy/config/estimator.yaml";
  if (fs::exists(rel)) return rel.string();
  std::error_code ec;
  fs::path dir = fs::read_symlink("/proc/self/exe", ec).parent_path();
  for (int up = 0; up < 4 && !ec && !dir.empty(); ++up, dir = dir.parent_path()) {
    if (fs::exists(dir / rel)) return (dir / rel).string();
  }
  return STORK_DEFAULT_ESTIMATOR_CONFIG;
}

struct Counters {
  std::uint64_t samples = 0;          ///< SensorData received
  std::uint64_t published = 0;        ///< RobotState written
  std::uint64_t skipped = 0;          ///< realtime: older samples dropped for the newest
  std::uint64_t held = 0;             ///< published the previous estimate (sample rejected)
  std::uint64_t not_published = 0;    ///< no valid estimate yet
  std::uint64_t truth_missing = 0;    ///< perfect: no ground truth for the sample's tick
  std::uint64_t first_tick = 0;       ///< of the first SensorData received
  std::uint64_t last_tick = 0;        ///< of the last one
};

class EstimatorProcess {
 public:
  EstimatorProcess(const est::EstimatorFileConfig& config, Mode mode, bool perfect)
      : mode_(mode),
        perfect_(perfect),
        model_(stork::dyn::LoadUrdfModel(
            config.urdf_path,
            std::vector<std::string>(stork::kJointNames.begin(), stork::kJointNames.end()))),
        estimator_(config.estimator, model_),
        participant_(Options(mode, config.qos_file)),
        sensor_(participant_),
        state_(participant_),
        sensor_watch_("stork/sensor_data", WatchLimits(mode)) {
    if (perfect_) truth_ = std::make_unique<stork::dds::Reader<stork::msg::GroundTruth>>(participant_);
  }

  int Run() {
    spdlog::info("estimating ({}, {}) on DDS domain {}", est::ToString(Kind()),
                 stork::dds::ModeName(mode_), participant_.domain_id());
    while (!g_stop) {
      if (!sensor_.WaitTake(sensor_msg_, kPoll)) {
        sensor_watch_.CheckSilence(stork::dds::SteadyNowNs());
        continue;
      }
      if (mode_ == Mode::kRealtime) {
        const int newer = sensor_.TakeLatest(sensor_msg_);  // newest sample wins
        counters_.skipped += static_cast<std::uint64_t>(newer);
      }
      const std::uint64_t tick = sensor_msg_.header().tick();
      if (counters_.samples++ == 0) counters_.first_tick = tick;
      counters_.last_tick = tick;
      sensor_watch_.OnSample(tick, sensor_msg_.header().sent_ns(), stork::dds::SteadyNowNs(), tick);
      Process();
      Publish(tick, sensor_msg_.header().stamp_ns());
    }
    PrintSummary();
    return kExitOk;
  }

 private:
  static stork::dds::ParticipantOptions Options(Mode mode, const std::string& qos_file) {
    stork::dds::ParticipantOptions o;
    o.mode = mode;
    o.qos_file = qos_file;
    return o;
  }

  static stork::dds::WatchdogLimits WatchLimits(Mode mode) {
    stork::dds::WatchdogLimits l;
    // Lockstep runs as fast as the slowest process: only report real stalls there.
    l.max_age_ns = mode == Mode::kLockstep ? 20'000'000 : 2'000'000;
    l.max_silence_ns = mode == Mode::kLockstep ? 1'000'000'000 : 5'000'000;
    return l;
  }

  est::EstimatorMode Kind() const {
    return perfect_ ? est::EstimatorMode::kPerfect : est::EstimatorMode::kKalmanFilter;
  }

  /// Runs the core on the received sample (or keeps the previous estimate if it is rejected).
  void Process() {
    if (!stork::dds::FromMsg(sensor_msg_, sample_, sensor_rejections_)) {
      ++counters_.held;
      spdlog::warn("tick {}: SensorData rejected ({}); keeping the previous estimate",
                   sensor_msg_.header().tick(), sensor_rejections_.last_field);
      return;
    }
    if (!perfect_) {
      estimator_.Update(sample_);
      return;
    }
    if (!TruthFor(sample_.stamp.tick)) {
      ++counters_.truth_missing;
      ++counters_.held;
      if (counters_.truth_missing == 1 || counters_.truth_missing % 1000 == 0) {
        spdlog::warn("tick {}: no GroundTruth for this tick ({} so far); keeping the previous estimate",
                     sample_.stamp.tick, counters_.truth_missing);
      }
      return;
    }
    estimator_.UpdatePerfect(truth_state_, sample_);
  }

  /// Brings truth_state_ to the sample's tick. Lockstep: waits for exactly that tick. Realtime:
  /// the newest truth, if it is not older than the sample.
  bool TruthFor(std::uint64_t tick) {
    if (mode_ == Mode::kRealtime) {
      while (truth_->Take(truth_msg_)) ConvertTruth();
      return have_truth_ && truth_state_.stamp.tick >= tick;
    }
    const auto until = std::chrono::steady_clock::now() + kTruthTimeout;
    while (!(have_truth_ && truth_state_.stamp.tick >= tick) && !g_stop) {
      const auto left = until - std::chrono::steady_clock::now();
      if (left <= std::chrono::nanoseconds::zero()) break;
      if (truth_->WaitTake(truth_msg_, std::min<std::chrono::nanoseconds>(left, kPoll))) ConvertTruth();
    }
    return have_truth_ && truth_state_.stamp.tick == tick;
  }

  void ConvertTruth() {
    if (est::FromMsg(truth_msg_, truth_scratch_, truth_rejections_)) {
      truth_state_ = truth_scratch_;
      have_truth_ = true;
    }
  }

  void Publish(std::uint64_t tick, std::int64_t stamp_ns) {
    const est::RobotStateEstimate& e = estimator_.estimate();
    if (!e.valid) {
      ++counters_.not_published;
      if (counters_.not_published == 1) spdlog::warn("tick {}: no valid estimate yet; not publishing", tick);
      return;
    }
    est::ToMsg(e, state_msg_);
    state_msg_.header().tick(tick);  // always the SensorData's tick, also for a held estimate
    state_msg_.header().stamp_ns(stamp_ns);
    if (state_.Write(state_msg_)) ++counters_.published;
  }

  void PrintSummary() const {
    const est::EstimatorStats& s = estimator_.stats();
    const auto& c = counters_;
    std::printf("stork-estimator summary (%s, %s)\n", est::ToString(Kind()), stork::dds::ModeName(mode_));
    std::printf("  samples received      %llu, ticks %llu..%llu (realtime: %llu older ones skipped)\n",
                static_cast<unsigned long long>(c.samples), static_cast<unsigned long long>(c.first_tick),
                static_cast<unsigned long long>(c.last_tick), static_cast<unsigned long long>(c.skipped));
    std::printf("  RobotState published  %llu (previous estimate held %llu, none yet %llu)\n",
                static_cast<unsigned long long>(c.published), static_cast<unsigned long long>(c.held),
                static_cast<unsigned long long>(c.not_published));
    std::printf("  SensorData rejected   %llu (non-finite %llu, non-unit quaternion %llu)%s%s\n",
                static_cast<unsigned long long>(sensor_rejections_.total()),
                static_cast<unsigned long long>(sensor_rejections_.non_finite),
                static_cast<unsigned long long>(sensor_rejections_.non_unit_quaternion),
                sensor_rejections_.last_field.empty() ? "" : ", last: ",
                sensor_rejections_.last_field.c_str());
    std::printf("  core rejected         %llu (non-finite %llu, non-unit quaternion %llu), irregular periods %llu\n",
                static_cast<unsigned long long>(s.rejected()),
                static_cast<unsigned long long>(s.rejected_non_finite),
                static_cast<unsigned long long>(s.rejected_non_unit_quaternion),
                static_cast<unsigned long long>(s.bad_period));
    if (perfect_) {
      std::printf("  GroundTruth rejected  %llu, missing for a tick %llu\n",
                  static_cast<unsigned long long>(truth_rejections_.total()),
                  static_cast<unsigned long long>(c.truth_missing));
    }
    std::printf("  %s\n", sensor_watch_.Summary().c_str());
    std::fflush(stdout);
    spdlog::info("rejected samples: SensorData {} (DDS conversion), core {}, GroundTruth {}",
                 sensor_rejections_.total(), s.rejected(), truth_rejections_.total());
  }

  Mode mode_;
  bool perfect_;
  stork::dyn::Model model_;
  est::Estimator estimator_;
  stork::dds::Participant participant_;
  stork::dds::Reader<stork::msg::SensorData> sensor_;
  stork::dds::Writer<stork::msg::RobotState> state_;
  std::unique_ptr<stork::dds::Reader<stork::msg::GroundTruth>> truth_;
  stork::dds::StalenessWatchdog sensor_watch_;

  stork::msg::SensorData sensor_msg_;
  stork::msg::GroundTruth truth_msg_;
  stork::msg::RobotState state_msg_;
  stork::SensorSample sample_;
  stork::FloatingBaseState truth_state_;
  stork::FloatingBaseState truth_scratch_;
  bool have_truth_ = false;
  stork::dds::RejectionCounter sensor_rejections_;
  stork::dds::RejectionCounter truth_rejections_;
  Counters counters_;
};

int DoMain(int argc, char** argv) {
  CLI::App app{"stork-estimator: floating-base state from IMU, encoders and foot F/T sensors, over DDS "
               "(docs/estimator.md)"};
  std::string config_path;
  std::string mode = "lockstep";
  std::string kind = "kf";
  std::string log_level = "info";
  std::string log_file;
  app.add_option("--config", config_path,
                 "estimator config (default deploy/config/estimator.yaml)");
  app.add_option("--mode", mode, "timing mode")->check(CLI::IsMember({"lockstep", "realtime"}));
  app.add_option("--estimator", kind, "kf: Kalman filter; perfect: forward GroundTruth (ablation only)")
      ->check(CLI::IsMember({"kf", "perfect"}));
  app.add_option("--log-level", log_level, "trace, debug, info, warn, error")
      ->check(CLI::IsMember({"trace", "debug", "info", "warn", "error", "off"}));
  app.add_option("--log-file", log_file, "also log to this file");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    return rc == 0 ? kExitOk : kExitUsage;
  }

  // A bad config or URDF refuses the start (exit 2); a failure while running is exit 1.
  std::unique_ptr<EstimatorProcess> process;
  try {
    stork::log::Init("stork-estimator", log_level, log_file);
    stork::rt::PrepareRealtimeProcess();  // SCHED_FIFO (deploy/stork up): memory locked
    if (config_path.empty()) config_path = DefaultConfigPath();
    const est::EstimatorFileConfig config = est::LoadEstimatorConfig(config_path);
    spdlog::info("config {}", config_path);
    process = std::make_unique<EstimatorProcess>(config, stork::dds::ParseMode(mode), kind == "perfect");
  } catch (const std::exception& e) {
    spdlog::error("{}", e.what());
    return kExitUsage;
  }
  try {
    signal(SIGINT, OnSignal);
    signal(SIGTERM, OnSignal);
    return process->Run();
  } catch (const std::exception& e) {
    spdlog::error("{}", e.what());
    return kExitFailure;
  }
}

}  // namespace

int main(int argc, char** argv) { return DoMain(argc, argv); }
