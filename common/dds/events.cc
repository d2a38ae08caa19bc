#include "dds/events.h"

#include <spdlog/spdlog.h>

#include "dds/clock.h"

namespace fdds = eprosima::fastdds::dds;

namespace stork::dds {

EventMonitor::EventMonitor(std::string what) : what_(std::move(what)) {}

EventCounts EventMonitor::counts() const {
  EventCounts c;
  c.deadline_missed = deadline_missed_.load();
  c.liveliness_lost = liveliness_lost_.load();
  c.incompatible_qos = incompatible_qos_.load();
  c.samples_lost = samples_lost_.load();
  c.samples_rejected = samples_rejected_.load();
  std::lock_guard<std::mutex> lock(match_mutex_);
  c.matched = matched_;
  return c;
}

bool EventMonitor::WaitMatched(int count, std::chrono::milliseconds timeout) const {
  std::unique_lock<std::mutex> lock(match_mutex_);
  return match_cv_.wait_for(lock, timeout, [&] { return matched_ >= count; });
}

void EventMonitor::RateLimitedWarn(std::atomic<std::int64_t>& last_ns, const char* event,
                                   std::uint64_t total) {
  const std::int64_t now = SteadyNowNs();
  std::int64_t last = last_ns.load();
  if (last >= 0 && now - last < 1'000'000'000LL) return;
  if (!last_ns.compare_exchange_strong(last, now)) return;
  spdlog::warn("{}: {} ({} so far)", what_, event, total);
}

void EventMonitor::CountDeadline(std::uint64_t total) {
  deadline_missed_.store(total);
  RateLimitedWarn(last_deadline_log_ns_, "deadline missed", total);
}

void EventMonitor::CountLiveliness() {
  const auto total = ++liveliness_lost_;
  RateLimitedWarn(last_liveliness_log_ns_, "liveliness lost", total);
}

void EventMonitor::CountIncompatibleQos(std::uint32_t policy_id) {
  const auto total = ++incompatible_qos_;
  spdlog::error("{}: peer with incompatible QoS (policy id {}, {} so far)", what_, policy_id, total);
}

void EventMonitor::CountLost(std::uint64_t total) {
  samples_lost_.store(total);
  RateLimitedWarn(last_lost_log_ns_, "samples lost", total);
}

void EventMonitor::CountRejected(std::uint64_t total) {
  samples_rejected_.store(total);
  RateLimitedWarn(last_lost_log_ns_, "samples rejected", total);
}

void EventMonitor::SetMatched(int current) {
  {
    std::lock_guard<std::mutex> lock(match_mutex_);
    matched_ = current;
  }
  match_cv_.notify_all();
  spdlog::debug("{}: {} matched", what_, current);
}

fdds::StatusMask WriterEvents::Mask() {
  return fdds::StatusMask::publication_matched() << fdds::StatusMask::offered_deadline_missed()
                                                 << fdds::StatusMask::offered_incompatible_qos()
                                                 << fdds::StatusMask::liveliness_lost();
}

void WriterEvents::on_publication_matched(fdds::DataWriter*,
                                          const fdds::PublicationMatchedStatus& s) {
  SetMatched(s.current_count);
}

void WriterEvents::on_offered_deadline_missed(fdds::DataWriter*,
                                              const fdds::OfferedDeadlineMissedStatus& s) {
  CountDeadline(static_cast<std::uint64_t>(s.total_count));
}

void WriterEvents::on_offered_incompatible_qos(fdds::DataWriter*,
                                               const fdds::OfferedIncompatibleQosStatus& s) {
  CountIncompatibleQos(s.last_policy_id);
}

void WriterEvents::on_liveliness_lost(fdds::DataWriter*, const fdds::LivelinessLostStatus&) {
  CountLiveliness();
}

ReaderEvents::ReaderEvents(std::string what, bool signal_data, DataHook* hook)
    : EventMonitor(std::move(what)), signal_data_(signal_data), hook_(hook) {}

fdds::StatusMask ReaderEvents::Mask() const {
  fdds::StatusMask m = fdds::StatusMask::subscription_matched()
                       << fdds::StatusMask::requested_deadline_missed()
                       << fdds::StatusMask::liveliness_changed() << fdds::StatusMask::sample_lost()
                       << fdds::StatusMask::sample_rejected()
                       << fdds::StatusMask::requested_incompatible_qos();
  if (signal_data_) m << fdds::StatusMask::data_available();
  return m;
}

void ReaderEvents::on_data_available(fdds::DataReader* reader) {
  if (hook_ != nullptr) hook_->OnData(reader);
  {
    std::lock_guard<std::mutex> lock(data_mutex_);
    ++data_seq_;
  }
  data_cv_.notify_one();  // after unlocking: the woken thread does not block on data_mutex_
}

bool ReaderEvents::WaitForData(std::chrono::nanoseconds timeout) {
  std::unique_lock<std::mutex> lock(data_mutex_);
  const bool got = data_cv_.wait_for(lock, timeout, [&] { return data_seq_ != data_seen_; });
  data_seen_ = data_seq_;
  return got;
}

void ReaderEvents::on_subscription_matched(fdds::DataReader*,
                                           const fdds::SubscriptionMatchedStatus& s) {
  SetMatched(s.current_count);
}

void ReaderEvents::on_requested_deadline_missed(fdds::DataReader*,
                                                const fdds::RequestedDeadlineMissedStatus& s) {
  CountDeadline(static_cast<std::uint64_t>(s.total_count));
}

void ReaderEvents::on_liveliness_changed(fdds::DataReader*,
                                         const fdds::LivelinessChangedStatus& s) {
  if (s.not_alive_count_change > 0) CountLiveliness();
}

void ReaderEvents::on_sample_lost(fdds::DataReader*, const fdds::SampleLostStatus& s) {
  CountLost(static_cast<std::uint64_t>(s.total_count));
}

void ReaderEvents::on_sample_rejected(fdds::DataReader*, const fdds::SampleRejectedStatus& s) {
  CountRejected(static_cast<std::uint64_t>(s.total_count));
}

void ReaderEvents::on_requested_incompatible_qos(fdds::DataReader*,
                                                 const fdds::RequestedIncompatibleQosStatus& s) {
  CountIncompatibleQos(s.last_policy_id);
}

}  // namespace stork::dds
