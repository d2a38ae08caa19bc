// stork-wbc: the whole-body controller process (docs/wbc.md, docs/stack.md). A thin shell: flags,
// config, DDS wiring around stork::wbc::WholeBodyController, one JointCommand (header.tick = the
// RobotState's tick) and one WbcDiagnostics per RobotState, and an exit summary.
//
// Lockstep: RobotState k is answered with the SwingPlan of tick k (tpmpc: waited for, bounded by
// --plan-timeout; wbc-only reads no plan), exactly as the in-process loop (services/loop) wires the
// cores. Realtime: the newest RobotState and the newest SwingPlan. A rejected RobotState, or in
// realtime one older than --stale-ms on receipt, gives the core's safe damping torque.
//
// Start-up: the first usable RobotState decides where the stand sequence begins
// (WholeBodyController::Resume): a restarted process finds the robot on one foot and resumes in the
// hold; otherwise the full sequence from double support.
// The JointCommand writer, which stork-sim waits for before tick 0, is only created once
// the RobotState writer (and, with tpmpc, the SwingPlan writer) has matched, plus a settle time, so
// the simulator cannot start before this process can hear tick 0.

#include <signal.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <thread>

#include <CLI/CLI.hpp>
#include <spdlog/spdlog.h>

#include "config/config.h"
#include "dds/clock.h"
#include "dds/conversions.h"
#include "dds/participant.h"
#include "dds/reader.h"
#include "dds/watchdog.h"
#include "dds/writer.h"
#include "swing_plan_sampling.h"
#include "log/cli.h"
#include "log/log.h"
#include "rt/realtime.h"
#include "wbc_config.h"
#include "wbc_conversions.h"
#include "whole_body_controller.h"

namespace {

namespace fs = std::filesystem;
namespace wbc = stork::wbc;
using stork::dds::Mode;

std::atomic<bool> g_stop{false};
void OnSignal(int) { g_stop = true; }

constexpr int kExitOk = 0;
constexpr int kExitFailure = 1;
constexpr int kExitUsage = 2;
constexpr auto kPoll = std::chrono::milliseconds(100);  // wake-up period to notice SIGTERM

/// deploy/config/wbc.yaml from the working directory, else next to the executable's tree
/// (../deploy, ../../deploy, ...), else the source tree's copy.
std::string DefaultConfigPath() {
  const fs::path rel = "deploy/config/wbc.yaml";
  if (fs::exists(rel)) return rel.string();
  std::error_code ec;
  fs::path dir = fs::read_symlink("/proc/self/exe", ec).parent_path();
  for (int up = 0; up < 4 && !ec && !dir.empty(); ++up, dir = dir.parent_path()) {
    if (fs::exists(dir / rel)) return (dir / rel).string();
  }
  return STORK_DEFAULT_WBC_CONFIG;
}

/// Settings of the shell (not of the controller).
struct ShellOptions {
  Mode mode = Mode::kLockstep;
  double plan_timeout = 1.0;     ///< lockstep, tpmpc: wait this long for the tick's SwingPlan [s]
  double stale_ms = 3.0;         ///< realtime: a RobotState older than this on receipt is stale [ms]
  double startup_timeout = 30.0; ///< wait this long for the input writers before announcing [s]
  double settle = 0.25;          ///< after the inputs matched, before creating the command writer [s]
  /// realtime, tpmpc: a newest SwingPlan older than this many ticks means the planner is gone:
  /// the wbc-only (hold) reference until a fresh plan arrives [ticks]
  int plan_max_age_ticks = 10;
};

struct Counters {
  std::uint64_t states = 0;          ///< RobotState received
  std::uint64_t skipped = 0;         ///< realtime: older states dropped for the newest
  std::uint64_t rejected = 0;        ///< RobotState rejected by the conversion (safe mode)
  std::uint64_t stale = 0;           ///< realtime: state too old on receipt (safe mode)
  std::uint64_t safe = 0;            ///< ticks the core answered in safe mode
  std::uint64_t level1_failures = 0;
  std::uint64_t plans = 0;           ///< SwingPlans received
  std::uint64_t plan_missing = 0;    ///< lockstep: no SwingPlan for the tick within the timeout
  std::uint64_t plan_discarded = 0;  ///< lockstep: SwingPlan of an earlier tick discarded
  std::uint64_t plan_rejected = 0;   ///< SwingPlan rejected by the conversion
  std::uint64_t plan_lost = 0;       ///< realtime: episodes of no fresh SwingPlan (wbc-only reference)
  std::uint64_t plan_lost_ticks = 0; ///< realtime: ticks on the wbc-only reference for that reason
  std::uint64_t state_silences = 0;  ///< realtime: episodes without RobotState (nothing commanded)
  std::uint64_t published = 0;
  std::uint64_t first_tick = 0, last_tick = 0;
  double max_solve_us = 0.0;
};

class WbcProcess {
 public:
  WbcProcess(const wbc::WbcConfig& config, const ShellOptions& shell)
      : shell_(shell),
        controller_(config),
        participant_(Options(shell.mode)),
        state_reader_(participant_),
        diagnostics_(participant_),
        state_watch_("stork/robot_state", WatchLimits(shell)) {
    if (config.scheme == wbc::Scheme::kTpmpc) {
      plan_reader_ = std::make_unique<stork::dds::Reader<stork::msg::SwingPlan>>(participant_);
    }
  }

  int Run() {
    spdlog::info("WBC ({}, {}) on DDS domain {}", wbc::ToString(controller_.config().scheme),
                 stork::dds::ModeName(shell_.mode), participant_.domain_id());
    if (!Announce()) return g_stop ? kExitOk : kExitFailure;
    // Realtime: short waits, so a silent estimator is noticed (and reported) within a few ms.
    const auto wait = shell_.mode == Mode::kRealtime ? std::chrono::milliseconds(2) : kPoll;
    bool silent = false;
    while (!g_stop) {
      // Lockstep, tpmpc: the SwingPlan of tick k follows RobotState k (the planner works on it),
      // so wait for the plan first and take the state after it, already here: this thread then
      // wakes once per tick instead of twice (docs/dds.md "Lockstep cost"). No plan within the
      // poll: on to the state as before (SwingFor waits out the rest of plan_timeout, counted
      // from here, and reports it).
      if (shell_.mode == Mode::kLockstep && plan_reader_ && !plan_pending_) {
        plan_wait_start_ = std::chrono::steady_clock::now();
        plan_pending_ = plan_reader_->WaitTake(plan_msg_, kPoll);
      }
      if (!state_reader_.WaitTake(state_msg_, wait)) {
        const std::int64_t now = stork::dds::SteadyNowNs();
        if (state_watch_.CheckSilence(now) && !silent && counters_.states > 0) {
          silent = true;
          ++counters_.state_silences;
          spdlog::warn("no RobotState for more than {:.0f} ms after tick {}: not commanding on stale "
                       "state (the simulator's safe mode takes over)",
                       1e-6 * static_cast<double>(state_watch_.limits().max_silence_ns), counters_.last_tick);
        }
        continue;
      }
      if (silent) {
        silent = false;
        spdlog::info("RobotState back at tick {}", state_msg_.header().tick());
      }
      if (shell_.mode == Mode::kRealtime) {
        counters_.skipped += static_cast<std::uint64_t>(state_reader_.TakeLatest(state_msg_));
      }
      Tick();
    }
    PrintSummary();
    return kExitOk;
  }

 private:
  static stork::dds::ParticipantOptions Options(Mode mode) {
    stork::dds::ParticipantOptions o;
    o.mode = mode;
    return o;
  }

  static stork::dds::WatchdogLimits WatchLimits(const ShellOptions& s) {
    stork::dds::WatchdogLimits l;
    l.max_age_ns = s.mode == Mode::kLockstep ? 20'000'000 : static_cast<std::int64_t>(s.stale_ms * 1e6);
    l.max_silence_ns = s.mode == Mode::kLockstep ? 1'000'000'000 : 5'000'000;
    return l;
  }

  /// Waits for the input writers (RobotState; SwingPlan with tpmpc), settles, then creates the
  /// JointCommand writer: stork-sim waits for it before tick 0. False if stopped or timed out.
  bool Announce() {
    const auto until = std::chrono::steady_clock::now() +
                       std::chrono::milliseconds(static_cast<long>(shell_.startup_timeout * 1e3));
    spdlog::info("waiting for a RobotState writer{}", plan_reader_ ? " and a SwingPlan writer" : "");
    while (!g_stop) {
      const bool ok = state_reader_.events().matched >= 1 &&
                      (!plan_reader_ || plan_reader_->events().matched >= 1);
      if (ok) break;
      if (std::chrono::steady_clock::now() > until) {
        spdlog::error("no RobotState{} writer matched within {} s (RobotState writers {}, SwingPlan "
                      "writers {})",
                      plan_reader_ ? "/SwingPlan" : "", shell_.startup_timeout,
                      state_reader_.events().matched,
                      plan_reader_ ? plan_reader_->events().matched : 0);
        return false;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    if (g_stop) return false;
    // The writers' side of the match completes independently of ours; give it time.
    std::this_thread::sleep_for(std::chrono::milliseconds(static_cast<long>(shell_.settle * 1e3)));
    command_ = std::make_unique<stork::dds::Writer<stork::msg::JointCommand>>(participant_);
    spdlog::info("inputs matched; JointCommand writer up");
    return true;
  }

  /// The swing reference for state tick k: lockstep, the SwingPlan of tick k; realtime, the
  /// newest one, sampled (k - plan tick) control periods further in.
  const wbc::SwingReference* SwingFor(std::uint64_t k) {
    if (!plan_reader_) return nullptr;
    const double lookahead = controller_.config().plan_lookahead;
    if (shell_.mode == Mode::kRealtime) {
      if (plan_reader_->TakeLatest(plan_msg_) > 0) {
        ++counters_.plans;
        Convert();
      }
      if (!have_plan_ || !plan_.valid || plan_tick_ > k) return nullptr;
      // The planner gone (or far behind): the wbc-only reference, reported once per episode.
      const bool lost = k - plan_tick_ > static_cast<std::uint64_t>(shell_.plan_max_age_ticks);
      if (lost != plan_lost_) {
        plan_lost_ = lost;
        if (lost) {
          ++counters_.plan_lost;
          spdlog::warn("tick {}: newest SwingPlan is of tick {} ({} ticks old): planner lost, "
                       "wbc-only reference", k, plan_tick_, k - plan_tick_);
        } else {
          spdlog::info("tick {}: SwingPlan of tick {} again: planner back, tpmpc reference", k, plan_tick_);
        }
      }
      if (lost) {
        ++counters_.plan_lost_ticks;
        return nullptr;
      }
      const double age = static_cast<double>(k - plan_tick_) * controller_.config().control_period;
      reference_ = stork::wbc::SampleSwingPlan(plan_, lookahead + age);
      return &reference_;
    }
    // Lockstep: every SwingPlan arrives, in order; the one of tick k follows RobotState k.
    const auto start = plan_wait_start_.value_or(std::chrono::steady_clock::now());
    plan_wait_start_.reset();
    const auto until = start + std::chrono::nanoseconds(static_cast<std::int64_t>(shell_.plan_timeout * 1e9));
    while (!(have_plan_ && plan_tick_ >= k) && !g_stop) {
      if (!plan_pending_) {  // else: taken in Run() before this tick's state
        const auto left = until - std::chrono::steady_clock::now();
        if (left <= std::chrono::nanoseconds::zero()) break;
        if (!plan_reader_->WaitTake(plan_msg_, std::min<std::chrono::nanoseconds>(left, kPoll))) continue;
      }
      plan_pending_ = false;
      ++counters_.plans;
      if (plan_msg_.header().tick() < k) {
        ++counters_.plan_discarded;
        spdlog::warn("tick {}: discarded a SwingPlan of tick {}", k, plan_msg_.header().tick());
        continue;
      }
      Convert();
    }
    if (!have_plan_ || plan_tick_ != k) {
      ++counters_.plan_missing;
      if (counters_.plan_missing == 1 || counters_.plan_missing % 1000 == 0) {
        spdlog::error("tick {}: no SwingPlan for this tick within {:.3f} s ({} so far); no swing "
                      "reference", k, shell_.plan_timeout, counters_.plan_missing);
      }
      return nullptr;
    }
    if (!plan_.valid) return nullptr;
    reference_ = stork::wbc::SampleSwingPlan(plan_, lookahead);
    return &reference_;
  }

  void Convert() {
    plan_tick_ = plan_msg_.header().tick();
    have_plan_ = true;
    if (!wbc::FromMsg(plan_msg_, plan_, plan_rejections_)) {
      ++counters_.plan_rejected;
      spdlog::warn("tick {}: SwingPlan rejected ({})", plan_tick_, plan_rejections_.last_field);
    }
  }

  void Tick() {
    const std::uint64_t k = state_msg_.header().tick();
    const std::int64_t now = stork::dds::SteadyNowNs();
    if (counters_.states++ == 0) counters_.first_tick = k;
    counters_.last_tick = k;
    state_watch_.OnSample(k, state_msg_.header().sent_ns(), now, k);
    bool stale = false;
    if (wbc::FromMsg(state_msg_, scratch_, state_rejections_)) {
      state_ = scratch_;
      have_state_ = true;
    } else {
      ++counters_.rejected;
      stale = true;
      spdlog::warn("tick {}: RobotState rejected ({}); safe mode", k, state_rejections_.last_field);
      state_.stamp = stork::dds::FromMsg(state_msg_.header());  // answer this tick, damping only
    }
    if (shell_.mode == Mode::kRealtime &&
        now - state_msg_.header().sent_ns() > state_watch_.limits().max_age_ns) {
      ++counters_.stale;
      stale = true;
    }
    if (!start_decided_ && have_state_ && !stale) Start(k);
    const wbc::SwingReference* swing = SwingFor(k);
    const wbc::WbcOutput& out = controller_.Step(state_, swing, stale || !have_state_);
    stork::dds::ToMsg(out.command, command_msg_);
    if (command_->Write(command_msg_)) ++counters_.published;
    wbc::ToMsg(out, diagnostics_msg_);
    diagnostics_.Write(diagnostics_msg_);
    if (out.safe_mode) ++counters_.safe;
    if (out.level1_failed) ++counters_.level1_failures;
    counters_.max_solve_us = std::max(counters_.max_solve_us, out.solve_time_us);
    if (out.phase != last_phase_) {
      spdlog::info("tick {}: phase {} -> {}", k, wbc::ToString(last_phase_), wbc::ToString(out.phase));
      last_phase_ = out.phase;
    }
  }

  /// The first usable RobotState: where the robot is in the stand sequence (this process may be a
  /// restart with the robot on one foot, held by the simulator's safe mode): the core's Resume.
  void Start(std::uint64_t k) {
    start_decided_ = true;
    const std::array<bool, stork::kNumFeet> contact{
        {state_msg_.foot_contact()[0], state_msg_.foot_contact()[1]}};
    const wbc::ResumeDecision d = controller_.Resume(state_, &contact);
    const auto& a = d.assessment;
    spdlog::info("tick {}: start in {} ({}; swing sole {:.3f} m above the stance sole, contacts "
                 "left {} right {})",
                 k, d.phase == wbc::StandPhase::kHold ? "the one-foot hold (resumed)" : "double support",
                 a.reason, a.swing_clearance, contact[0] ? "loaded" : "free",
                 contact[1] ? "loaded" : "free");
    last_phase_ = d.phase;
  }

  void PrintSummary() const {
    const auto& c = counters_;
    const auto u = [](std::uint64_t v) { return static_cast<unsigned long long>(v); };
    std::printf("stork-wbc summary (%s, %s)\n", wbc::ToString(controller_.config().scheme),
                stork::dds::ModeName(shell_.mode));
    std::printf("  RobotState received   %llu, ticks %llu..%llu (realtime: %llu older ones skipped)\n",
                u(c.states), u(c.first_tick), u(c.last_tick), u(c.skipped));
    std::printf("  JointCommand written  %llu (safe mode %llu: rejected state %llu, stale %llu; "
                "level-1 failures %llu)\n",
                u(c.published), u(c.safe), u(c.rejected), u(c.stale), u(c.level1_failures));
    if (plan_reader_) {
      std::printf("  SwingPlan received    %llu (missing for a tick %llu, discarded %llu, rejected %llu)\n",
                  u(c.plans), u(c.plan_missing), u(c.plan_discarded), u(c.plan_rejected));
      if (shell_.mode == Mode::kRealtime) {
        std::printf("  planner lost          %llu episodes, %llu ticks on the wbc-only reference "
                    "(plan older than %d ticks)\n",
                    u(c.plan_lost), u(c.plan_lost_ticks), shell_.plan_max_age_ticks);
      }
    }
    std::printf("  max solve             %.1f us\n", c.max_solve_us);
    if (shell_.mode == Mode::kRealtime) {
      std::printf("  RobotState silences   %llu (no command written meanwhile)\n", u(c.state_silences));
    }
    std::printf("  %s\n", state_watch_.Summary().c_str());
    std::fflush(stdout);
  }

  ShellOptions shell_;
  wbc::WholeBodyController controller_;
  stork::dds::Participant participant_;
  stork::dds::Reader<stork::msg::RobotState> state_reader_;
  std::unique_ptr<stork::dds::Reader<stork::msg::SwingPlan>> plan_reader_;
  std::unique_ptr<stork::dds::Writer<stork::msg::JointCommand>> command_;
  stork::dds::Writer<stork::msg::WbcDiagnostics> diagnostics_;
  stork::dds::StalenessWatchdog state_watch_;

  stork::msg::RobotState state_msg_;
  stork::msg::SwingPlan plan_msg_;
  stork::msg::JointCommand command_msg_;
  stork::msg::WbcDiagnostics diagnostics_msg_;
  stork::FloatingBaseState state_, scratch_;
  bool have_state_ = false;
  bool start_decided_ = false;
  stork::planner::SwingPlanResult plan_;
  std::uint64_t plan_tick_ = 0;
  bool have_plan_ = false;
  bool plan_pending_ = false;  ///< lockstep: plan_msg_ holds a SwingPlan taken but not yet used
  /// lockstep: when Run() began waiting for this tick's plan (plan_timeout counts from it)
  std::optional<std::chrono::steady_clock::time_point> plan_wait_start_;
  bool plan_lost_ = false;
  wbc::SwingReference reference_;
  wbc::StandPhase last_phase_ = wbc::StandPhase::kDoubleSupport;
  stork::dds::RejectionCounter state_rejections_, plan_rejections_;
  Counters counters_;
};

int DoMain(int argc, char** argv) {
  CLI::App app{"stork-wbc: the three-level hierarchical whole-body controller (paper section 3), "
               "RobotState + SwingPlan -> JointCommand, over DDS (docs/stack.md)"};
  std::string config_path, mode = "lockstep", log_level = "info", log_file;
  std::optional<std::string> scheme;
  ShellOptions shell;
  app.add_option("--config", config_path, "WBC config (default deploy/config/wbc.yaml)");
  app.add_option("--mode", mode, "timing mode")->check(CLI::IsMember({"lockstep", "realtime"}));
  app.add_option("--scheme", scheme, "tpmpc: swing reference from stork-planner; wbc-only: the "
                 "hold reference (default: the config's)")
      ->check(CLI::IsMember({"tpmpc", "wbc-only"}));
  app.add_option("--plan-timeout", shell.plan_timeout,
                 "lockstep, tpmpc: seconds to wait for the tick's SwingPlan")
      ->check(stork::cli::Positive())->capture_default_str();
  app.add_option("--stale-ms", shell.stale_ms,
                 "realtime: a RobotState older than this on receipt gives the safe torque [ms]")
      ->check(stork::cli::Positive())->capture_default_str();
  app.add_option("--plan-max-age", shell.plan_max_age_ticks,
                 "realtime, tpmpc: a newest SwingPlan older than this many ticks means the planner "
                 "is gone: the wbc-only reference meanwhile")
      ->check(CLI::Range(1, 1000))->capture_default_str();
  app.add_option("--startup-timeout", shell.startup_timeout,
                 "seconds to wait for the RobotState/SwingPlan writers")
      ->check(stork::cli::Positive())->capture_default_str();
  app.add_option("--log-level", log_level, "trace, debug, info, warn, error")
      ->check(CLI::IsMember({"trace", "debug", "info", "warn", "error", "off"}));
  app.add_option("--log-file", log_file, "also log to this file");
  if (const auto rc = stork::cli::Parse(app, argc, argv)) return *rc;

  stork::log::Init("stork-wbc", log_level, log_file);
  stork::rt::PrepareRealtimeProcess();  // SCHED_FIFO (deploy/stork up): memory locked
  wbc::WbcConfig config;
  try {
    if (config_path.empty()) config_path = DefaultConfigPath();
    config = wbc::LoadWbcConfig(config_path);
    if (scheme) config.scheme = wbc::ParseScheme(*scheme);
    shell.mode = stork::dds::ParseMode(mode);
    // Loads the URDF named by the config: a bad robot model is bad input (exit 2), found before
    // any DDS entity exists. Start-up only; the process builds its own controller below.
    const wbc::WholeBodyController model_check(config);
  } catch (const std::exception& e) {
    spdlog::error("{}", e.what());
    return kExitUsage;
  }
  spdlog::info("config {}", config_path);
  signal(SIGINT, OnSignal);
  signal(SIGTERM, OnSignal);
  try {
    WbcProcess process(config, shell);
    return process.Run();
  } catch (const std::exception& e) {
    spdlog::error("{}", e.what());
    return kExitFailure;
  }
}

}  // namespace

int main(int argc, char** argv) { return DoMain(argc, argv); }
