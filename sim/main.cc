// stork-sim: the Simbody simulator process. A thin shell: flags, config, DDS wiring, the lockstep
// or realtime tick loop around stork::sim::Simulator (sim/simulator.h), and an exit summary.
// Topics and the timing protocol: docs/dds.md.

#include <signal.h>
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include <CLI/CLI.hpp>
#include <spdlog/spdlog.h>

#include "config/config.h"
#include "dds/clock.h"
#include "dds/conversions.h"
#include "dds/participant.h"
#include "dds/reader.h"
#include "dds/watchdog.h"
#include "dds/writer.h"
#include "log/cli.h"
#include "log/log.h"
#include "rt/realtime.h"
#include "sim/safe_mode.h"
#include "sim/sim_conversions.h"
#include "sim/simulator.h"

namespace {

namespace fs = std::filesystem;
using stork::dds::Mode;

std::atomic<bool> g_stop{false};
void OnSignal(int) { g_stop = true; }

constexpr int kExitOk = 0;
constexpr int kExitFailure = 1;  // a failure of the simulator process itself
constexpr int kExitUsage = 2;

/// Most disturbance requests --wait-disturbances can wait for: a request writer keeps its last 16
/// (stork_event_writer, KEEP_LAST 16) and the simulator schedules at most 16 (kMaxScheduled).
constexpr int kMaxWaitDisturbances = 16;

/// Settings of the process shell (not of the physics): timing protocol and start-up. Defaults
/// here; overridden by --runtime-config FILE, then by flags.
struct RuntimeConfig {
  Mode mode = Mode::kLockstep;
  double duration = 0.0;                ///< simulated seconds, 0 = until SIGINT/SIGTERM
  double command_timeout = 1.0;         ///< lockstep: wait for the tick's command at most this [s]
  bool strict = false;                  ///< lockstep: a missing command ends the run (exit 1)
  double startup_timeout = 30.0;        ///< wait this long for the peers (and requests) before tick 0 [s]
  int wait_ground_truth_readers = 0;    ///< lockstep: also wait for this many GroundTruth readers
  int wait_sensor_readers = 1;          ///< wait for this many SensorData readers before tick 0
  /// Before tick 0, also wait until this many disturbance requests (distinct ids) were taken:
  /// a script that writes its requests before starting the simulator makes them land on their
  /// start_time even if discovery of its writer is slower than the first ticks. At most
  /// kMaxWaitDisturbances: a writer's history (KEEP_LAST 16) and the schedule hold 16.
  int wait_disturbances = 0;
  int realtime_max_age_ticks = stork::sim::kDefaultCommandHoldTicks;  ///< realtime: oldest command tick still applied (ZOH) [ticks]
  int realtime_warmup_ticks = 100;      ///< realtime: first ticks run lockstep-like (see Warmup) [ticks]
  std::string qos_file;                 ///< empty: the default search (common/dds/qos.h)
  /// realtime safe mode when no usable command arrives (docs/realtime.md "Safe mode").
  stork::sim::SafeMode safe_mode = stork::sim::SafeMode::kFeedforwardHold;
  /// feedforward_hold: ticks over which its PD gains rise from 0 (sim/safe_mode.h) [ticks]
  int safe_mode_ramp_ticks = stork::sim::kDefaultSafeModeRampTicks;
};

void LoadRuntimeConfig(const std::string& path, RuntimeConfig& rt) {
  auto root = stork::config::Section::LoadFile(path);
  root.RejectUnknownKeys({"command_timeout", "strict", "startup_timeout", "wait_ground_truth_readers",
                          "wait_sensor_readers", "wait_disturbances", "realtime_max_age_ticks",
                          "realtime_warmup_ticks", "qos_file", "safe_mode", "safe_mode_ramp_ticks"});
  root.Get("command_timeout", rt.command_timeout, stork::config::Positive());
  root.Get("strict", rt.strict);
  root.Get("startup_timeout", rt.startup_timeout, stork::config::Positive());
  root.Get("wait_ground_truth_readers", rt.wait_ground_truth_readers, stork::config::InRange(0, 64));
  root.Get("wait_sensor_readers", rt.wait_sensor_readers, stork::config::InRange(1, 64));
  root.Get("wait_disturbances", rt.wait_disturbances, stork::config::InRange(0, kMaxWaitDisturbances));
  root.Get("realtime_max_age_ticks", rt.realtime_max_age_ticks, stork::config::InRange(0, 1000));
  root.Get("realtime_warmup_ticks", rt.realtime_warmup_ticks, stork::config::InRange(1, 100000));
  root.Get("qos_file", rt.qos_file);
  std::string safe = stork::sim::ToString(rt.safe_mode);
  root.Get("safe_mode", safe);
  rt.safe_mode = stork::sim::ParseSafeMode(safe, path);
  root.Get("safe_mode_ramp_ticks", rt.safe_mode_ramp_ticks, stork::config::InRange(0, 100000));
  if (!rt.qos_file.empty()) rt.qos_file = root.ResolvePath(rt.qos_file);
}

/// deploy/config/sim.yaml next to the executable's tree (../deploy, ../../deploy, ...), else the
/// source tree's copy; empty if none exists.
std::string DefaultSimConfigPath() {
  std::error_code ec;
  fs::path dir = fs::read_symlink("/proc/self/exe", ec).parent_path();
  for (int up = 0; up < 4 && !ec && !dir.empty(); ++up, dir = dir.parent_path()) {
    if (fs::exists(dir / "deploy/config/sim.yaml")) return (dir / "deploy/config/sim.yaml").string();
  }
  const fs::path src = fs::path(STORK_SOURCE_DIR) / "deploy/config/sim.yaml";
  return fs::exists(src) ? src.string() : std::string();
}

/// Counters of the shell, printed at exit.
struct ShellCounters {
  std::uint64_t command_timeouts = 0;   ///< lockstep: no command for the tick within the timeout
  std::uint64_t late_commands = 0;      ///< lockstep: a command for an earlier tick (discarded)
  std::uint64_t future_commands = 0;    ///< lockstep: a command for a later tick (discarded)
  std::uint64_t missing_ticks = 0;      ///< realtime: ticks with no applicable command (safe mode)
  std::uint64_t safe_episodes = 0;      ///< realtime: times the safe mode began after a command
  std::uint64_t max_safe_detect_ticks = 0;  ///< realtime: largest last-command-to-safe-mode gap [ticks]
  std::uint64_t unusable_commands = 0;  ///< realtime: commands too old (or future) when taken
  std::uint64_t rejected_logged = 0;    ///< realtime: core rejections (first 10 logged)
  std::uint64_t resyncs = 0;            ///< realtime: clock slips (a tick ended > 1 slot late)
  std::uint64_t slipped_ns = 0;         ///< realtime: wall time the slips left out of simulated time
  std::uint64_t warmup_timeouts = 0;    ///< realtime: warm-up ticks without their command
  std::uint64_t held_ticks = 0;         ///< realtime: ticks that re-applied the newest command (ZOH)
  std::uint64_t overruns = 0;           ///< realtime: ticks that ended after their wall-clock slot
  /// realtime: ticks whose applied command was computed from SensorData more than
  /// kStaleCommandTicks ticks old, or that had none (fallback), after the first command arrived
  std::uint64_t stale_command_ticks = 0;
  std::uint64_t max_command_age = 0;    ///< realtime: largest age of an applied command [ticks]
  std::uint64_t disturbances = 0;       ///< requests received (each id once)
  std::uint64_t disturbance_rejects = 0;
  std::uint64_t disturbance_repeats = 0;  ///< requests with an id already taken (ignored)
};

/// DDS endpoints of the simulator. Members are destroyed before the participant.
struct SimNode {
  explicit SimNode(const stork::dds::ParticipantOptions& o)
      : participant(o),
        sensor(participant),
        truth(participant),
        command(participant),
        disturbance(participant),
        report(participant) {}
  stork::dds::Participant participant;
  stork::dds::Writer<stork::msg::SensorData> sensor;
  stork::dds::Writer<stork::msg::GroundTruth> truth;
  stork::dds::Reader<stork::msg::JointCommand> command;
  stork::dds::Reader<stork::msg::Disturbance> disturbance;
  stork::dds::Writer<stork::msg::DisturbanceReport> report;
};

class SimProcess {
 public:
  SimProcess(const stork::sim::SimConfig& config, const RuntimeConfig& rt)
      : rt_(rt),
        sim_(config),
        node_(Options(rt)),
        command_watch_("stork/joint_command", WatchLimits(rt)),
        safe_gains_(SafeGains(config, rt)) {}

  int Run() {
    if (!WaitForPeers()) return kExitFailure;
    const std::uint64_t max_ticks =
        rt_.duration > 0 ? static_cast<std::uint64_t>(rt_.duration / sim_.config().control_period + 0.5) : 0;
    spdlog::info("running {} on DDS domain {} ({})", stork::dds::ModeName(rt_.mode),
                 node_.participant.domain_id(),
                 max_ticks ? fmt::format("{} ticks", max_ticks) : std::string("until SIGINT/SIGTERM"));
    int rc = kExitOk;
    try {
      rc = rt_.mode == Mode::kLockstep ? RunLockstep(max_ticks) : RunRealtime(max_ticks);
    } catch (const std::exception& e) {
      spdlog::error("simulation stopped at tick {}: {}", sim_.tick(), e.what());
      rc = kExitFailure;
    }
    // The final samples reach every reliable reader before the process (and its UDP repairs) ends.
    const auto ack = std::chrono::milliseconds(2000);
    const bool acked = node_.sensor.WaitAcknowledged(ack) && node_.truth.WaitAcknowledged(ack) &&
                       node_.report.WaitAcknowledged(ack);
    if (!acked) spdlog::warn("not every reader acknowledged the last samples within {} ms", ack.count());
    PrintSummary(rc);
    return rc;
  }

 private:
  static stork::dds::ParticipantOptions Options(const RuntimeConfig& rt) {
    stork::dds::ParticipantOptions o;
    o.mode = rt.mode;
    o.qos_file = rt.qos_file;
    // No shared memory with any peer (UDPv4 only, no data-sharing; the `_udp` profiles): a peer
    // SIGKILLed inside one of Fast DDS's interprocess mutexes (its JointCommand writer notifying
    // this process's reader) would otherwise make a Fast DDS thread of this process throw after
    // 1 s and abort it (docs/realtime.md, "A killed peer and shared memory").
    o.memory = stork::dds::Memory::kIsolated;
    return o;
  }

  /// The safe mode's gains: sim.yaml's (SafeModeGainsOf) with the runtime config's ramp.
  static stork::sim::SafeModeGains SafeGains(const stork::sim::SimConfig& config, const RuntimeConfig& rt) {
    stork::sim::SafeModeGains g = stork::sim::SafeModeGainsOf(config);
    g.ramp_ticks = rt.safe_mode_ramp_ticks;
    return g;
  }

  static stork::dds::WatchdogLimits WatchLimits(const RuntimeConfig& rt) {
    stork::dds::WatchdogLimits l;
    l.max_age_ns = rt.mode == Mode::kLockstep ? 20'000'000 : 2'000'000;  // lockstep: only wall-clock slowness
    l.max_silence_ns = rt.mode == Mode::kLockstep ? static_cast<std::int64_t>(rt.command_timeout * 1e9)
                                                  : 5'000'000;
    l.max_tick_lag = rt.mode == Mode::kLockstep ? 0 : 1;
    return l;
  }

  /// A commander must be there before tick 0: in lockstep every tick would time out, in realtime
  /// the robot would start on the damping fallback. With wait_disturbances, the requests too: they
  /// are taken (and scheduled, or started if due at t = 0) as tick 0 would take them.
  bool WaitForPeers() {
    const auto until = std::chrono::steady_clock::now() +
                       std::chrono::milliseconds(static_cast<long>(rt_.startup_timeout * 1e3));
    spdlog::info("{}: waiting for a JointCommand writer, {} SensorData reader(s){}{}",
                 stork::dds::ModeName(rt_.mode), rt_.wait_sensor_readers,
                 rt_.wait_ground_truth_readers > 0
                     ? fmt::format(", {} GroundTruth reader(s)", rt_.wait_ground_truth_readers)
                     : std::string(),
                 rt_.wait_disturbances > 0 ? fmt::format(", {} disturbance request(s)", rt_.wait_disturbances)
                                           : std::string());
    while (!g_stop) {
      if (rt_.wait_disturbances > 0) ServiceDisturbances();
      const bool ok = node_.command.events().matched >= 1 &&
                      node_.sensor.events().matched >= rt_.wait_sensor_readers &&
                      node_.truth.events().matched >= rt_.wait_ground_truth_readers &&
                      counters_.disturbances >= static_cast<std::uint64_t>(rt_.wait_disturbances);
      if (ok) return true;
      if (std::chrono::steady_clock::now() > until) {
        spdlog::error("{}: not every peer was there within {} s (command writers {}, sensor readers {} "
                      "of {}, ground-truth readers {} of {}{})",
                      stork::dds::ModeName(rt_.mode), rt_.startup_timeout, node_.command.events().matched,
                      node_.sensor.events().matched, rt_.wait_sensor_readers, node_.truth.events().matched,
                      rt_.wait_ground_truth_readers,
                      rt_.wait_disturbances > 0 ? fmt::format(", disturbance requests {} of {}",
                                                              counters_.disturbances, rt_.wait_disturbances)
                                                : std::string());
        return false;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    return false;
  }

  void Publish() {
    stork::dds::ToMsg(sim_.Sense(), sensor_msg_);
    stork::sim::ToMsg(sim_.Truth(), truth_msg_);
    node_.sensor.Write(sensor_msg_);
    sensor_sent_ns_[sensor_msg_.header().tick() % kSentRing] = sensor_msg_.header().sent_ns();
    node_.truth.Write(truth_msg_);
  }

  /// Sensor-to-torque latency of a command that arrived at `arrival_ns`: from the sent_ns of the
  /// SensorData of the command's tick (if still in the ring) [ns].
  void RecordLatency(const stork::msg::JointCommand& cmd, std::int64_t arrival_ns) {
    const std::uint64_t ct = cmd.header().tick();
    if (ct > sim_.tick() || sim_.tick() - ct >= kSentRing) return;
    const std::int64_t ns = arrival_ns - sensor_sent_ns_[ct % kSentRing];
    if (latency_ns_.size() < kMaxLatencySamples) latency_ns_.push_back(ns);
    // Per-minute histogram (10 us bins, the last one open): no allocation, no sort in the loop.
    const std::size_t bin = static_cast<std::size_t>(std::clamp<std::int64_t>(ns / 10'000, 0, kBins - 1));
    ++minute_hist_[bin];
    ++minute_samples_;
  }

  /// Realtime, once a simulated minute: that minute's sensor-to-torque p50/p99/max (from the
  /// histogram, to 10 us), stale ticks and overruns, one log line (deploy/stork soak reads it).
  void MinuteReport() {
    const auto pct = [&](double p) {
      const auto want = static_cast<std::uint64_t>(p * static_cast<double>(minute_samples_));
      std::uint64_t n = 0;
      for (std::size_t b = 0; b < kBins; ++b) {
        n += minute_hist_[b];
        if (n > want) return 10.0 * static_cast<double>(b + 1);
      }
      return 10.0 * kBins;
    };
    double max_us = 0.0;
    for (std::size_t b = kBins; b-- > 0;) {
      if (minute_hist_[b] > 0) {
        max_us = 10.0 * static_cast<double>(b + 1);
        break;
      }
    }
    ++minutes_;
    spdlog::info("minute {}: sensor-to-torque us p50 {:.0f} p99 {:.0f} max {:.0f} ({} samples); stale "
                 "command ticks {}; overruns {}",
                 minutes_, pct(0.5), pct(0.99), max_us, minute_samples_,
                 counters_.stale_command_ticks - minute_stale0_, counters_.overruns - minute_overruns0_);
    minute_hist_.fill(0);
    minute_samples_ = 0;
    minute_stale0_ = counters_.stale_command_ticks;
    minute_overruns0_ = counters_.overruns;
  }

  /// Percentile p (0..1) of the recorded latencies [us] (sorts a copy; exit summary only).
  double LatencyPercentileUs(double p) const {
    if (latency_ns_.empty()) return 0.0;
    std::vector<std::int64_t> v = latency_ns_;
    std::sort(v.begin(), v.end());
    const auto k = std::min(v.size() - 1, static_cast<std::size_t>(p * static_cast<double>(v.size())));
    return 1e-3 * static_cast<double>(v[k]);
  }

  void PublishReport(const stork::sim::DisturbanceOutcome& outcome) {
    stork::sim::ToMsg(outcome, report_msg_);
    report_msg_.header().tick(sim_.tick());
    report_msg_.header().stamp_ns(static_cast<std::int64_t>(sim_.time() * 1e9 + 0.5));
    node_.report.Write(report_msg_);
  }

  /// Disturbance requests -> the core; reports REJECTED at once, ACCEPTED when the request's
  /// start_time is reached (at once for start_time <= now), DONE when finished. Scheduling by
  /// simulation time makes a lockstep run's disturbance land on the same tick every time.
  void ServiceDisturbances() {
    while (node_.disturbance.Take(disturbance_msg_)) {
      if (SeenBefore(disturbance_msg_.id())) {
        // A transient-local writer re-sends its history when it matches again (e.g. after a
        // lease expiry): the same request must not hit the robot twice.
        ++counters_.disturbance_repeats;
        spdlog::info("disturbance {} received again; ignored", disturbance_msg_.id());
        continue;
      }
      ++counters_.disturbances;
      if (!(disturbance_msg_.start_time() > sim_.time() + 0.5 * sim_.config().control_period)) {
        StartDisturbance(disturbance_msg_);
      } else if (scheduled_.size() < kMaxScheduled) {
        spdlog::info("disturbance {} scheduled for t={:.3f} s", disturbance_msg_.id(),
                     disturbance_msg_.start_time());
        scheduled_.push_back(disturbance_msg_);
      } else {
        stork::sim::DisturbanceOutcome outcome;
        outcome.id = disturbance_msg_.id();
        outcome.state = stork::sim::DisturbanceState::kRejected;
        outcome.message = "too many scheduled disturbances";
        ++counters_.disturbance_rejects;
        PublishReport(outcome);
      }
    }
    for (std::size_t i = 0; i < scheduled_.size();) {
      if (scheduled_[i].start_time() <= sim_.time() + 0.5 * sim_.config().control_period) {
        StartDisturbance(scheduled_[i]);
        scheduled_.erase(scheduled_.begin() + static_cast<std::ptrdiff_t>(i));
      } else {
        ++i;
      }
    }
  }

  /// Whether `id` is among the last kRecentIds request ids taken; records it if not.
  bool SeenBefore(std::uint32_t id) {
    const std::size_t n = std::min(recent_count_, kRecentIds);
    if (std::find(recent_ids_.begin(), recent_ids_.begin() + static_cast<std::ptrdiff_t>(n), id) !=
        recent_ids_.begin() + static_cast<std::ptrdiff_t>(n)) {
      return true;
    }
    recent_ids_[recent_count_ % kRecentIds] = id;
    ++recent_count_;
    return false;
  }

  void StartDisturbance(const stork::msg::Disturbance& msg) {
    std::string error;
    const auto request = stork::sim::FromMsg(msg, error, disturbance_rejections_);
    stork::sim::DisturbanceOutcome outcome;
    if (!std::isfinite(msg.start_time()) || msg.start_time() < 0.0) {
      outcome.id = msg.id();
      outcome.state = stork::sim::DisturbanceState::kRejected;
      outcome.message = "start_time must be finite and >= 0";
    } else if (!request) {
      outcome.id = msg.id();
      outcome.state = stork::sim::DisturbanceState::kRejected;
      outcome.message = error;
    } else if (const auto* ball = std::get_if<stork::sim::BallSpec>(&*request)) {
      outcome = sim_.StartBall(*ball);
    } else {
      outcome = sim_.StartPush(std::get<stork::sim::PushSpec>(*request));
    }
    if (outcome.state == stork::sim::DisturbanceState::kRejected) {
      ++counters_.disturbance_rejects;
      spdlog::warn("disturbance {} rejected: {}", outcome.id, outcome.message);
    } else {
      spdlog::info("disturbance {} accepted at t={:.3f} s", outcome.id, sim_.time());
    }
    PublishReport(outcome);
  }

  void FinishTick() {
    if (!verdict_logged_ && !sim_.verdict().alive) {  // once, as it happens: runs and tests read it
      verdict_logged_ = true;
      spdlog::warn("tick {}: survival verdict {}; stale command ticks so far {}, in the last {} ticks {}",
                   sim_.tick(), sim_.verdict().Describe(), counters_.stale_command_ticks, kRecentTicks,
                   recent_stale_count_);
    }
    if (auto done = sim_.TakeFinishedDisturbance()) {
      spdlog::info("disturbance {} done: impulse {:.3f} N s, {}", done->id, done->impulse_norm,
                   done->message);
      PublishReport(*done);
    }
  }

  void Apply(const stork::msg::JointCommand& cmd, std::uint64_t tick) {
    const auto r = sim_.ApplyCommand(tick, cmd.torque().data(), cmd.torque().size());
    if (r.accepted()) {
      RememberApplied();
    } else {
      spdlog::warn("tick {}: command for tick {} rejected: {}", sim_.tick(), cmd.header().tick(), r.message);
    }
  }

  /// After an accepted command: its torques as the simulator applies them (clipped to the URDF
  /// limits), the feedforward of the next safe-mode episode.
  void RememberApplied() {
    applied_tau_ = sim_.applied_torque();
    have_applied_tau_ = true;
  }

  int RunLockstep(std::uint64_t max_ticks) {
    const auto timeout = std::chrono::nanoseconds(static_cast<std::int64_t>(rt_.command_timeout * 1e9));
    while (!g_stop && (max_ticks == 0 || sim_.tick() < max_ticks)) {
      const std::uint64_t k = sim_.tick();
      ServiceDisturbances();
      Publish();
      // Wait for the command of tick k, in slices so SIGTERM is noticed.
      bool applied = false;
      const auto until = std::chrono::steady_clock::now() + timeout;
      while (!applied && !g_stop) {
        const auto left = until - std::chrono::steady_clock::now();
        if (left <= std::chrono::nanoseconds::zero()) break;
        if (!node_.command.WaitTake(command_msg_, std::min<std::chrono::nanoseconds>(left, std::chrono::milliseconds(100)))) {
          continue;
        }
        const std::uint64_t ct = command_msg_.header().tick();
        const std::int64_t arrival = stork::dds::SteadyNowNs();
        command_watch_.OnSample(ct, command_msg_.header().sent_ns(), arrival, k);
        if (ct == k) RecordLatency(command_msg_, arrival);
        if (ct < k) {
          ++counters_.late_commands;
          spdlog::warn("tick {}: discarded a late command for tick {}", k, ct);
        } else if (ct > k) {
          ++counters_.future_commands;
          spdlog::warn("tick {}: discarded a command for future tick {}", k, ct);
        } else {
          Apply(command_msg_, k);
          applied = true;
        }
      }
      if (g_stop) break;
      if (!applied) {
        ++counters_.command_timeouts;
        spdlog::error("tick {}: no JointCommand within {:.3f} s ({} timeouts so far){}", k,
                      rt_.command_timeout, counters_.command_timeouts,
                      rt_.strict ? "; strict: stopping" : "; damping fallback for this tick");
        if (rt_.strict) return kExitFailure;
        sim_.ApplyFallback();
      }
      sim_.Step();
      FinishTick();
    }
    Publish();  // the final state, so readers see the last tick's truth
    return kExitOk;
  }

  /// Realtime start: tick 0 is published and its command awaited (bounded by the start-up
  /// timeout) before the slot clock starts, so the first slots do not run on the safe mode while
  /// the services take their first, slowest ticks. False if stopped or no command came.
  bool AwaitFirstCommand() {
    Publish();  // tick 0
    const auto until = std::chrono::steady_clock::now() +
                       std::chrono::milliseconds(static_cast<long>(rt_.startup_timeout * 1e3));
    while (!g_stop && std::chrono::steady_clock::now() < until) {
      if (!node_.command.WaitTake(command_msg_, std::chrono::milliseconds(100))) {
        Publish();  // again: a reader may have matched only now (VOLATILE: the first was lost)
        continue;
      }
      if (command_msg_.header().tick() != 0) continue;
      Apply(command_msg_, 0);
      sim_.Step();
      FinishTick();
      Publish();
      return Warmup();
    }
    if (!g_stop) spdlog::error("realtime: no JointCommand for tick 0 within {} s", rt_.startup_timeout);
    return false;
  }

  /// Warm-up: the first realtime_warmup_ticks ticks each wait for their own command (bounded by
  /// command_timeout; the safe mode if none), as in lockstep, so the realtime clock starts with
  /// every process past its first, slowest ticks (first solves, page faults, late discovery).
  /// These ticks are counted in neither the stale ticks nor the latency figures.
  bool Warmup() {
    const auto timeout = std::chrono::nanoseconds(static_cast<std::int64_t>(rt_.command_timeout * 1e9));
    while (!g_stop && sim_.tick() < static_cast<std::uint64_t>(rt_.realtime_warmup_ticks)) {
      const std::uint64_t k = sim_.tick();
      ServiceDisturbances();
      bool applied = false;
      const auto until = std::chrono::steady_clock::now() + timeout;
      while (!applied && !g_stop && std::chrono::steady_clock::now() < until) {
        if (!node_.command.WaitTake(command_msg_, std::chrono::milliseconds(10))) continue;
        if (command_msg_.header().tick() == k) {
          Apply(command_msg_, k);
          hold_ = command_msg_;  // the realtime loop starts by holding the last warm-up command
          have_warm_hold_ = true;
          applied = true;
        }
      }
      if (!applied) {
        ++counters_.warmup_timeouts;
        sim_.ApplyFallback();
      }
      sim_.Step();
      FinishTick();
      Publish();
    }
    spdlog::info("realtime clock starts at tick {} ({} warm-up ticks without their command)",
                 sim_.tick(), counters_.warmup_timeouts);
    return !g_stop;
  }

  /// Safe-mode torque of this tick: a PD hold of the joint angles measured when the safe mode
  /// began (sim.yaml stance kp/kd, the gains that settle the robot), with the last applied
  /// command's torques on top (feedforward_hold), or joint damping. The simulator clamps the sum
  /// to the URDF effort limits.
  void ApplySafeMode(std::uint64_t k) {
    using stork::sim::SafeMode;
    if (rt_.safe_mode == SafeMode::kDamping) {
      sim_.ApplyFallback();  // the core's damping, on the true joint rates
      return;
    }
    const stork::SensorSample& s = sim_.Sense();
    const stork::JointVector tau =
        stork::sim::SafeModeTorque(rt_.safe_mode, safe_gains_, safe_q_, s.joint_position, s.joint_velocity,
                                   have_applied_tau_ ? &applied_tau_ : nullptr, k - safe_start_tick_);
    const auto r = sim_.ApplyCommand(k, tau.data(), stork::kNumJoints);
    if (!r.accepted()) sim_.ApplyFallback();
  }

  const char* SafeModeDescription() const {
    using stork::sim::SafeMode;
    switch (rt_.safe_mode) {
      case SafeMode::kFeedforwardHold: return "PD hold of the current joint angles + the last command's torques";
      case SafeMode::kHold: return "PD hold of the current joint angles";
      case SafeMode::kDamping: return "joint damping";
    }
    return "?";
  }

  /// Realtime: 1 kHz slots on absolute CLOCK_MONOTONIC deadlines. Slot k: take the newest command
  /// (zero-order hold of the last one up to realtime_max_age_ticks old), else the safe mode; step;
  /// publish the sensors of tick k + 1; then sleep on the command reader until the next slot, so
  /// commands are timed when they arrive (sensor-to-torque latency).
  int RunRealtime(std::uint64_t max_ticks) {
    const std::int64_t period_ns = static_cast<std::int64_t>(sim_.config().control_period * 1e9 + 0.5);
    const std::uint64_t max_age = static_cast<std::uint64_t>(rt_.realtime_max_age_ticks);
    latency_ns_.reserve(std::min<std::size_t>(max_ticks > 0 ? max_ticks + 1 : 600'000, kMaxLatencySamples));
    // Pre-fault the record (write every page once, keep the capacity): the run then neither takes
    // page faults in its ticks nor grows its RSS as the record fills (the soak's < 1 MB bound).
    latency_ns_.resize(latency_ns_.capacity());
    latency_ns_.clear();
    if (!AwaitFirstCommand()) return g_stop ? kExitOk : kExitFailure;
    std::int64_t slot = stork::dds::SteadyNowNs();
    bool have_hold = have_warm_hold_;
    bool in_safe = false;
    std::uint64_t hold_tick = have_hold ? hold_.header().tick() : 0;
    std::int64_t hold_arrival_ns = 0;
    int last_writers = node_.command.events().matched;
    command_watch_.Arm(slot);
    while (!g_stop && (max_ticks == 0 || sim_.tick() < max_ticks)) {
      const std::uint64_t k = sim_.tick();
      ServiceDisturbances();
      // Newest command: one taken while waiting for this slot, or a newer one.
      std::int64_t now = stork::dds::SteadyNowNs();
      bool fresh = false;
      if (node_.command.TakeLatest(command_msg_) > 0) {
        RecordLatency(command_msg_, now);  // arrived during the overrun or the wake margin: an upper bound
        fresh = true;
      } else if (have_pending_) {
        command_msg_ = pending_;
        fresh = true;
      }
      have_pending_ = false;
      if (fresh) {
        const std::uint64_t ct = command_msg_.header().tick();
        command_watch_.OnSample(ct, command_msg_.header().sent_ns(), now, k);
        // Only a command newer than the one held replaces it (an older one would be rejected).
        if (ct <= k && k - ct <= max_age && (!have_hold || ct > hold_tick)) {
          hold_ = command_msg_;
          hold_tick = ct;
          hold_arrival_ns = now;
          have_hold = true;
        } else if (ct > k || k - ct > max_age) {
          ++counters_.unusable_commands;
        }
      }
      const bool usable = have_hold && k - hold_tick <= max_age;
      bool applied = false;
      if (usable) {
        const auto r = sim_.ApplyCommand(hold_tick, hold_.torque().data(), hold_.torque().size());
        applied = r.accepted();
        if (!applied && ++counters_.rejected_logged <= 10) {
          spdlog::warn("tick {}: command for tick {} rejected: {}", k, hold_tick, r.message);
        }
        if (applied && hold_tick != k) ++counters_.held_ticks;
        if (applied) RememberApplied();
      }
      if (applied && in_safe) {
        in_safe = false;
        spdlog::info("safe mode ended at tick {}: commands resumed (command of tick {})", k, hold_tick);
      }
      if (!applied) {
        if (!in_safe && have_hold) {
          // The commander went silent (or sends unusable commands): the safe mode, reported.
          in_safe = true;
          ++counters_.safe_episodes;
          safe_q_ = sim_.Sense().joint_position;
          safe_start_tick_ = k;
          const std::uint64_t lag = k - hold_tick;
          counters_.max_safe_detect_ticks = std::max(counters_.max_safe_detect_ticks, lag);
          spdlog::warn("safe mode at tick {} ({}): last command of tick {} ({} ticks ago, arrived "
                       "{:.1f} ms ago)",
                       k, SafeModeDescription(),
                       hold_tick, lag, 1e-6 * static_cast<double>(now - hold_arrival_ns));
        } else if (!in_safe) {
          in_safe = true;  // no command yet (cannot happen after AwaitFirstCommand)
          safe_q_ = sim_.Sense().joint_position;
          safe_start_tick_ = k;
        }
        ++counters_.missing_ticks;
        ApplySafeMode(k);
      }
      // Age of the applied command; after the first command, a safe-mode tick counts as stale.
      bool stale = false;
      if (have_hold) {
        const std::uint64_t age = k >= hold_tick ? k - hold_tick : 0;
        if (applied) counters_.max_command_age = std::max(counters_.max_command_age, age);
        stale = !applied || age > kStaleCommandTicks;
        if (stale) ++counters_.stale_command_ticks;
      }
      // The stale ticks of the last kRecentTicks (the survival-failure line reports them).
      std::uint8_t& slot_stale = recent_stale_[k % kRecentTicks];
      recent_stale_count_ += static_cast<int>(stale) - static_cast<int>(slot_stale);
      slot_stale = stale ? 1 : 0;
      if (in_safe) command_watch_.CheckSilence(now);
      const int writers = node_.command.events().matched;
      if (writers != last_writers) {
        spdlog::warn("tick {}: JointCommand writers matched {} -> {} (DDS discovery / liveliness)", k,
                     last_writers, writers);
        last_writers = writers;
      }
      sim_.Step();
      FinishTick();
      Publish();
      if (sim_.tick() % kTicksPerMinute == 0) MinuteReport();
      // Absolute-time sleep to the next 1 ms slot. A tick that ends more than one period after
      // the next slot was itself held up (on the development VM: its vCPU not run by the
      // hypervisor for 1-7 ms, docs/realtime.md "Interference"): the clock slips to now instead
      // of catching up the missed slots back to back, which would give the controllers ~0.2 ms
      // per tick and make their commands stale for no fault of theirs. Simulated time then lags
      // the wall clock by the slip, counted and reported.
      slot += period_ns;
      const std::int64_t after = stork::dds::SteadyNowNs();
      if (after > slot) {
        ++counters_.overruns;
        if (after - slot > period_ns) {
          ++counters_.resyncs;
          counters_.slipped_ns += static_cast<std::uint64_t>(after - slot);
          slot = after;
        }
        continue;
      }
      // Until shortly before the slot, sleep on the command reader, so a command's arrival time
      // is measured when it arrives (sensor-to-torque latency); the newest one is kept.
      for (;;) {
        const std::int64_t left = slot - kWakeMarginNs - stork::dds::SteadyNowNs();
        if (left <= 0 || g_stop) break;
        if (node_.command.WaitTake(scratch_cmd_, std::chrono::nanoseconds(left))) {
          RecordLatency(scratch_cmd_, stork::dds::SteadyNowNs());
          pending_ = scratch_cmd_;
          have_pending_ = true;
        }
      }
      timespec ts{};
      ts.tv_sec = slot / 1'000'000'000LL;
      ts.tv_nsec = slot % 1'000'000'000LL;
      while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR && !g_stop) {
      }
    }
    return kExitOk;
  }

  void PrintSummary(int rc) {
    const auto& truth = sim_.Truth();
    const auto& c = counters_;
    std::printf("stork-sim summary (%s)\n", stork::dds::ModeName(rt_.mode));
    std::printf("  ticks                 %llu (%.3f s simulated)\n",
                static_cast<unsigned long long>(sim_.tick()), sim_.time());
    std::printf("  rejected commands     %u\n", truth.rejected_commands);
    std::printf("  clipped commands      %u\n", truth.clipped_commands);
    std::printf("  fallback ticks        %u\n", truth.fallback_ticks);
    if (rt_.mode == Mode::kLockstep) {
      std::printf("  command timeouts      %llu\n", static_cast<unsigned long long>(c.command_timeouts));
      std::printf("  late/future commands  %llu/%llu\n", static_cast<unsigned long long>(c.late_commands),
                  static_cast<unsigned long long>(c.future_commands));
    } else {
      std::printf("  missing/held ticks    %llu/%llu\n", static_cast<unsigned long long>(c.missing_ticks),
                  static_cast<unsigned long long>(c.held_ticks));
      std::printf("  safe mode             %llu episodes, %llu ticks (%s), detected at most %llu ticks "
                  "after the last command\n",
                  static_cast<unsigned long long>(c.safe_episodes),
                  static_cast<unsigned long long>(c.missing_ticks),
                  stork::sim::ToString(rt_.safe_mode),
                  static_cast<unsigned long long>(c.max_safe_detect_ticks));
      std::printf("  unusable commands     %llu (older than %d ticks or from the future when taken)\n",
                  static_cast<unsigned long long>(c.unusable_commands), rt_.realtime_max_age_ticks);
      std::printf("  warm-up               %d ticks before the realtime clock (%llu without their command)\n",
                  rt_.realtime_warmup_ticks, static_cast<unsigned long long>(c.warmup_timeouts));
      std::printf("  overruns              %llu (clock slipped %llu times, %.1f ms in all: simulated time "
                  "behind the wall clock)\n",
                  static_cast<unsigned long long>(c.overruns), static_cast<unsigned long long>(c.resyncs),
                  1e-6 * static_cast<double>(c.slipped_ns));
      std::printf("  stale command ticks   %llu (applied command > %d ticks old or none; max age %llu)\n",
                  static_cast<unsigned long long>(c.stale_command_ticks), static_cast<int>(kStaleCommandTicks),
                  static_cast<unsigned long long>(c.max_command_age));
    }
    std::printf("  disturbances          %llu (rejected %llu, repeated ids ignored %llu)\n",
                static_cast<unsigned long long>(c.disturbances),
                static_cast<unsigned long long>(c.disturbance_rejects),
                static_cast<unsigned long long>(c.disturbance_repeats));
    std::printf("  command stream        %s\n", command_watch_.Summary().c_str());
    std::printf("  sensor-to-torque us   p50 %.1f p90 %.1f p99 %.1f p99.9 %.1f max %.1f (%zu samples)\n",
                LatencyPercentileUs(0.5), LatencyPercentileUs(0.9), LatencyPercentileUs(0.99),
                LatencyPercentileUs(0.999), LatencyPercentileUs(1.0), latency_ns_.size());
    const auto ce = node_.command.events();
    std::printf("  DDS events            deadline missed %llu, liveliness lost %llu, samples lost %llu, "
                "write failures %llu\n",
                static_cast<unsigned long long>(ce.deadline_missed),
                static_cast<unsigned long long>(ce.liveliness_lost),
                static_cast<unsigned long long>(ce.samples_lost),
                static_cast<unsigned long long>(node_.sensor.write_failures() + node_.truth.write_failures()));
    std::printf("  verdict               %s\n", sim_.verdict().Describe().c_str());
    // Whether the robot is standing at the end, whatever the verdict's first failure was.
    std::printf("  final state           torso tilt %.3f rad, CoM height %.3f m, %s\n", truth.torso_tilt,
                truth.com_position.z(),
                truth.torso_tilt < sim_.config().survival.torso_tilt_limit && truth.com_position.z() > 0.4
                    ? "standing"
                    : "fallen");
    std::printf("  exit                  %d\n", rc);
    std::fflush(stdout);
  }

  RuntimeConfig rt_;
  stork::sim::Simulator sim_;
  SimNode node_;
  stork::dds::StalenessWatchdog command_watch_;
  const stork::sim::SafeModeGains safe_gains_;  ///< the realtime safe mode's gains (sim.yaml + ramp)
  ShellCounters counters_;
  stork::dds::RejectionCounter disturbance_rejections_;
  stork::msg::SensorData sensor_msg_;
  stork::msg::GroundTruth truth_msg_;
  stork::msg::JointCommand command_msg_;
  stork::msg::JointCommand hold_;
  stork::msg::JointCommand pending_;      ///< realtime: newest command taken while waiting
  stork::msg::JointCommand scratch_cmd_;
  bool have_pending_ = false;
  bool have_warm_hold_ = false;  ///< realtime: hold_ is the last warm-up command
  static constexpr std::uint64_t kStaleCommandTicks = 2;  ///< issue 4: no applied command older
  static constexpr std::int64_t kWakeMarginNs = 50'000;   ///< stop waiting this long before a slot
  static constexpr std::uint64_t kSentRing = 256;         ///< SensorData sent_ns kept per tick
  static constexpr std::size_t kMaxLatencySamples = 4'000'000;
  std::array<std::int64_t, kSentRing> sensor_sent_ns_{};
  static constexpr std::int64_t kBins = 2000;  ///< per-minute latency histogram: 10 us bins to 20 ms
  static constexpr std::uint64_t kTicksPerMinute = 60'000;
  std::array<std::uint64_t, kBins> minute_hist_{};
  bool verdict_logged_ = false;  ///< the survival verdict's first failure has been logged
  static constexpr std::uint64_t kRecentTicks = 500;  ///< window of recent_stale_ [ticks]
  std::array<std::uint8_t, kRecentTicks> recent_stale_{};  ///< realtime: tick k % 500 was stale
  int recent_stale_count_ = 0;                            ///< ones in recent_stale_
  std::uint64_t minute_samples_ = 0, minute_stale0_ = 0, minute_overruns0_ = 0, minutes_ = 0;
  stork::JointVector safe_q_ = stork::JointVector::Zero();  ///< PD-hold target of the safe mode
  std::uint64_t safe_start_tick_ = 0;  ///< first tick of the current safe-mode episode
  stork::JointVector applied_tau_ = stork::JointVector::Zero();  ///< last applied command, clipped [N m]
  bool have_applied_tau_ = false;
  std::vector<std::int64_t> latency_ns_;  ///< sensor-to-torque latencies [ns]
  stork::msg::Disturbance disturbance_msg_;
  stork::msg::DisturbanceReport report_msg_;
  static constexpr std::size_t kMaxScheduled = 16;
  static_assert(static_cast<std::size_t>(kMaxWaitDisturbances) <= kMaxScheduled,
                "every request --wait-disturbances waits for can be scheduled");
  static constexpr std::size_t kRecentIds = 64;
  std::array<std::uint32_t, kRecentIds> recent_ids_{};  ///< ring of the last request ids taken
  std::size_t recent_count_ = 0;
  std::vector<stork::msg::Disturbance> scheduled_;  ///< requests waiting for their start_time
};

int DoMain(int argc, char** argv) {
  CLI::App app{"stork-sim: the Simbody simulator of the Stork biped, over DDS (docs/dds.md)"};
  std::string config_path, runtime_path, mode = "lockstep", log_level = "info", log_file;
  RuntimeConfig rt;
  std::optional<double> duration, command_timeout;
  std::optional<int> wait_truth, wait_sensor, wait_disturbances;
  std::optional<double> startup_timeout;
  bool strict = false;
  std::optional<std::string> safe_mode;
  app.add_option("--config", config_path,
                 "simulator config (default: deploy/config/sim.yaml next to the executable's tree, "
                 "else in the source tree)");
  app.add_option("--runtime-config", runtime_path,
                 "process settings YAML: command_timeout, strict, startup_timeout, "
                 "wait_ground_truth_readers, wait_sensor_readers, wait_disturbances, "
                 "realtime_max_age_ticks, realtime_warmup_ticks, "
                 "qos_file, safe_mode, safe_mode_ramp_ticks");
  app.add_option("--mode", mode, "timing mode")->check(CLI::IsMember({"lockstep", "realtime"}));
  app.add_option("--duration", duration, "simulated seconds to run, 0 = until SIGINT/SIGTERM")
      ->check(stork::cli::NonNegative());
  app.add_option("--command-timeout", command_timeout, "lockstep: seconds to wait for a tick's command")
      ->check(stork::cli::Positive());
  app.add_flag("--strict", strict, "lockstep: a missing command ends the run with exit code 1");
  app.add_option("--wait-ground-truth-readers", wait_truth,
                 "wait for this many GroundTruth readers before tick 0")
      ->check(CLI::Range(0, 64));
  app.add_option("--wait-sensor-readers", wait_sensor,
                 "wait for this many SensorData readers before tick 0 (default 1)")
      ->check(CLI::Range(1, 64));
  app.add_option("--wait-disturbances", wait_disturbances,
                 "wait until this many disturbance requests (distinct ids, 0-16) were received before "
                 "tick 0, so requests written before the simulator started land on their start_time "
                 "(default 0)")
      ->check(CLI::Range(0, kMaxWaitDisturbances));
  app.add_option("--startup-timeout", startup_timeout,
                 "seconds to wait for a commander (and the readers and requests waited for) before tick 0")
      ->check(stork::cli::Positive());
  app.add_option("--safe-mode", safe_mode,
                 "realtime: torque when no usable command arrives: feedforward_hold (PD hold of "
                 "the joint angles at its start plus the last applied command's torques, default), "
                 "hold (the PD hold alone) or damping")
      ->check(CLI::IsMember({"feedforward_hold", "hold", "damping"}));
  app.add_option("--log-level", log_level, "trace, debug, info, warn, error")
      ->check(CLI::IsMember({"trace", "debug", "info", "warn", "error", "off"}));
  app.add_option("--log-file", log_file, "also log to this file");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    return rc == 0 ? kExitOk : kExitUsage;
  }

  stork::log::Init("stork-sim", log_level, log_file);
  stork::rt::PrepareRealtimeProcess();  // SCHED_FIFO (deploy/stork up): memory locked
  stork::sim::SimConfig config;
  try {
    if (!runtime_path.empty()) LoadRuntimeConfig(runtime_path, rt);
    rt.mode = stork::dds::ParseMode(mode);
    if (duration) rt.duration = *duration;
    if (command_timeout) rt.command_timeout = *command_timeout;
    if (strict) rt.strict = true;
    if (wait_truth) rt.wait_ground_truth_readers = *wait_truth;
    if (wait_sensor) rt.wait_sensor_readers = *wait_sensor;
    if (wait_disturbances) rt.wait_disturbances = *wait_disturbances;
    if (startup_timeout) rt.startup_timeout = *startup_timeout;
    if (safe_mode) rt.safe_mode = stork::sim::ParseSafeMode(*safe_mode, "--safe-mode");
    if (config_path.empty()) config_path = DefaultSimConfigPath();
    if (config_path.empty()) {
      spdlog::warn("no deploy/config/sim.yaml found; using built-in defaults with {}", STORK_URDF);
      config = stork::sim::DefaultSimConfig(STORK_URDF);
    } else {
      config = stork::sim::LoadSimConfig(config_path);
    }
  } catch (const std::exception& e) {
    spdlog::error("{}", e.what());
    return kExitUsage;
  }
  // Realtime commands are computed from the previous tick's sensors: allow a few ticks of age
  // (the core's default of 0 is the lockstep rule).
  if (rt.mode == Mode::kRealtime && config.command.max_age_ticks < rt.realtime_max_age_ticks) {
    config.command.max_age_ticks = rt.realtime_max_age_ticks;
  }
  spdlog::info("config {}", config.source);

  signal(SIGINT, OnSignal);
  signal(SIGTERM, OnSignal);
  // A URDF the simulator cannot build (or DDS set-up failing) refuses the start: exit 2.
  std::unique_ptr<SimProcess> process;
  try {
    process = std::make_unique<SimProcess>(config, rt);
  } catch (const std::exception& e) {
    spdlog::error("{}", e.what());
    return kExitUsage;
  }
  try {
    return process->Run();
  } catch (const std::exception& e) {
    spdlog::error("{}", e.what());
    return kExitFailure;
  }
}

}  // namespace

int main(int argc, char** argv) { return DoMain(argc, argv); }
