#include "dds/watchdog.h"

#include <spdlog/spdlog.h>

namespace stork::dds {

StalenessWatchdog::StalenessWatchdog(std::string name, WatchdogLimits limits)
    : name_(std::move(name)), limits_(limits) {}

void StalenessWatchdog::OnSample(std::uint64_t tick, std::int64_t sent_ns, std::int64_t now_ns,
                                 std::uint64_t consumer_tick) {
  const std::int64_t age = now_ns - sent_ns;
  ++stats_.samples;
  stats_.last_age_ns = age;
  if (age > stats_.max_age_ns) stats_.max_age_ns = age;
  stats_.mean_age_ns += (static_cast<double>(age) - stats_.mean_age_ns) /
                        static_cast<double>(stats_.samples);
  if (age > limits_.max_age_ns) {
    ++stats_.late;
    MaybeLog(now_ns, "late sample");
  }
  if (consumer_tick > tick && consumer_tick - tick > limits_.max_tick_lag) {
    ++stats_.stale;
    MaybeLog(now_ns, "stale sample");
  }
  if (have_tick_) {
    if (tick <= last_tick_) {
      ++stats_.out_of_order;
    } else {
      stats_.gaps += tick - last_tick_ - 1;
    }
  }
  have_tick_ = true;
  last_tick_ = tick;
  last_receive_ns_ = now_ns;
  in_silence_ = false;
}

void StalenessWatchdog::Arm(std::int64_t now_ns) {
  if (last_receive_ns_ < 0) last_receive_ns_ = now_ns;
}

bool StalenessWatchdog::CheckSilence(std::int64_t now_ns) {
  if (last_receive_ns_ < 0) return false;
  if (now_ns - last_receive_ns_ <= limits_.max_silence_ns) return false;
  if (!in_silence_) {
    in_silence_ = true;
    ++stats_.silences;
    MaybeLog(now_ns, "stream silent");
  }
  return true;
}

void StalenessWatchdog::MaybeLog(std::int64_t now_ns, const char* what) {
  if (last_log_ns_ >= 0 && now_ns - last_log_ns_ < 1'000'000'000LL) return;
  last_log_ns_ = now_ns;
  spdlog::warn("{}: {} (age {:.0f} us; {})", name_, what, stats_.last_age_ns / 1e3, Summary());
}

std::string StalenessWatchdog::Summary() const {
  return fmt::format("{}: {} samples, late {} (max age {:.0f} us, mean {:.0f} us), stale {}, gaps {}, "
                     "out of order {}, silences {}",
                     name_, stats_.samples, stats_.late, stats_.max_age_ns / 1e3,
                     stats_.mean_age_ns / 1e3, stats_.stale, stats_.gaps, stats_.out_of_order,
                     stats_.silences);
}

}  // namespace stork::dds
