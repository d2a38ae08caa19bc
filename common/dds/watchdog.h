#pragma once
// Application-level staleness watchdog for one stream. DDS deadlines in Fast DDS 2.9.1 only work in
// whole milliseconds and fire early, so per-tick timing is measured here from the message header
// stamps: age = receive time - header.sent_ns (same CLOCK_MONOTONIC on one machine), tick lag =
// consumer's tick - header.tick, and silences (no sample for longer than the limit).

#include <cstdint>
#include <string>

namespace stork::dds {

/// Limits of one watchdog.
struct WatchdogLimits {
  std::int64_t max_age_ns = 2'000'000;      ///< a sample older than this on receipt is "late" [ns]
  std::int64_t max_silence_ns = 5'000'000;  ///< no sample for longer than this is a "silence" [ns]
  std::uint64_t max_tick_lag = 1;           ///< consumer tick - sample tick above this is "stale" [-]
};

/// Totals since construction.
struct WatchdogStats {
  std::uint64_t samples = 0;        ///< samples observed
  std::uint64_t late = 0;           ///< age > max_age_ns
  std::uint64_t stale = 0;          ///< tick lag > max_tick_lag
  std::uint64_t gaps = 0;           ///< ticks skipped between consecutive samples (sum)
  std::uint64_t out_of_order = 0;   ///< sample tick <= previous sample tick
  std::uint64_t silences = 0;       ///< silence episodes (counted once each)
  std::int64_t max_age_ns = 0;      ///< largest age seen [ns]
  std::int64_t last_age_ns = 0;     ///< age of the last sample [ns]
  double mean_age_ns = 0.0;         ///< running mean of ages [ns]
};

/// Not thread-safe: call from the thread that consumes the stream.
class StalenessWatchdog {
 public:
  /// `name` appears in log lines (e.g. "stork/joint_command").
  StalenessWatchdog(std::string name, WatchdogLimits limits);

  /// Records a sample with header (tick, sent_ns) received at now_ns; `consumer_tick` is the tick
  /// the consumer is at (pass the sample's tick if there is no such notion). Logs late/stale
  /// samples rate-limited (at most once a second).
  void OnSample(std::uint64_t tick, std::int64_t sent_ns, std::int64_t now_ns,
                std::uint64_t consumer_tick);
  /// Call periodically; true while the stream has been silent for longer than max_silence_ns
  /// (after at least one sample, or since `Arm(now)`). Counts each silence episode once.
  bool CheckSilence(std::int64_t now_ns);
  /// Starts the silence clock without a sample (e.g. when the consumer starts waiting).
  void Arm(std::int64_t now_ns);

  const WatchdogStats& stats() const { return stats_; }
  const WatchdogLimits& limits() const { return limits_; }
  /// One line: "name: N samples, late L (max age A us), stale S, gaps G, silences X".
  std::string Summary() const;

 private:
  void MaybeLog(std::int64_t now_ns, const char* what);

  std::string name_;
  WatchdogLimits limits_;
  WatchdogStats stats_;
  bool have_tick_ = false;
  std::uint64_t last_tick_ = 0;
  std::int64_t last_receive_ns_ = -1;
  bool in_silence_ = false;
  std::int64_t last_log_ns_ = -1;
};

}  // namespace stork::dds
