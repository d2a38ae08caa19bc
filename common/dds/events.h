#pragma once
// DDS status events of one endpoint (deadline missed, liveliness, matching, lost samples, QoS
// mismatch), counted and logged rate-limited. Data never goes through these listeners: readers take
// samples in their own thread through a WaitSet (reader.h); the listeners' masks exclude data.

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <mutex>
#include <string>

#include <fastdds/dds/core/status/StatusMask.hpp>
#include <fastdds/dds/publisher/DataWriterListener.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>

namespace stork::dds {

/// Totals since the endpoint was created.
struct EventCounts {
  std::uint64_t deadline_missed = 0;   ///< offered (writer) or requested (reader) deadline missed
  std::uint64_t liveliness_lost = 0;   ///< writer: own liveliness lost; reader: a writer went not-alive
  std::uint64_t incompatible_qos = 0;  ///< a peer with incompatible QoS was found
  std::uint64_t samples_lost = 0;      ///< reader: samples known lost (best effort gaps, overflows)
  std::uint64_t samples_rejected = 0;  ///< reader: samples rejected for lack of resources
  int matched = 0;                     ///< current number of matched peers
};

/// Shared counting/logging/matching logic of the two listeners.
class EventMonitor {
 public:
  /// `what` names the endpoint in log lines, e.g. "stork/sensor_data writer".
  explicit EventMonitor(std::string what);

  EventCounts counts() const;
  /// Blocks until at least `count` peers are matched or `timeout` passes; true if matched.
  bool WaitMatched(int count, std::chrono::milliseconds timeout) const;

 protected:
  void CountDeadline(std::uint64_t total);
  void CountLiveliness();
  void CountIncompatibleQos(std::uint32_t policy_id);
  void CountLost(std::uint64_t total);
  void CountRejected(std::uint64_t total);
  void SetMatched(int current);

 private:
  /// Logs at most once per second per event kind (the first occurrence always).
  void RateLimitedWarn(std::atomic<std::int64_t>& last_ns, const char* event, std::uint64_t total);

  std::string what_;
  std::atomic<std::uint64_t> deadline_missed_{0};
  std::atomic<std::uint64_t> liveliness_lost_{0};
  std::atomic<std::uint64_t> incompatible_qos_{0};
  std::atomic<std::uint64_t> samples_lost_{0};
  std::atomic<std::uint64_t> samples_rejected_{0};
  std::atomic<std::int64_t> last_deadline_log_ns_{-1};
  std::atomic<std::int64_t> last_liveliness_log_ns_{-1};
  std::atomic<std::int64_t> last_lost_log_ns_{-1};
  mutable std::mutex match_mutex_;
  mutable std::condition_variable match_cv_;
  int matched_ = 0;
};

/// Listener for a DataWriter: offered deadline, liveliness lost, matching, incompatible QoS.
class WriterEvents : public eprosima::fastdds::dds::DataWriterListener, public EventMonitor {
 public:
  using EventMonitor::EventMonitor;
  /// The statuses this listener handles (pass with the listener at creation).
  static eprosima::fastdds::dds::StatusMask Mask();

  void on_publication_matched(eprosima::fastdds::dds::DataWriter* writer,
                              const eprosima::fastdds::dds::PublicationMatchedStatus& s) override;
  void on_offered_deadline_missed(
      eprosima::fastdds::dds::DataWriter* writer,
      const eprosima::fastdds::dds::OfferedDeadlineMissedStatus& s) override;
  void on_offered_incompatible_qos(
      eprosima::fastdds::dds::DataWriter* writer,
      const eprosima::fastdds::dds::OfferedIncompatibleQosStatus& s) override;
  void on_liveliness_lost(eprosima::fastdds::dds::DataWriter* writer,
                          const eprosima::fastdds::dds::LivelinessLostStatus& s) override;
};

/// Called by ReaderEvents::on_data_available in Fast DDS's delivery thread before the waiting
/// thread is woken (Reader's newest-sample hand-off).
class DataHook {
 public:
  virtual ~DataHook() = default;
  virtual void OnData(eprosima::fastdds::dds::DataReader* reader) = 0;
};

/// Listener for a DataReader: requested deadline, liveliness changes, matching, lost/rejected
/// samples, incompatible QoS. With `signal_data`, on_data_available only wakes a thread waiting in
/// WaitForData() (the data itself is taken by that thread); otherwise data is masked out.
class ReaderEvents : public eprosima::fastdds::dds::DataReaderListener, public EventMonitor {
 public:
  /// `hook` (optional, not owned) runs on each on_data_available before the wake-up.
  ReaderEvents(std::string what, bool signal_data, DataHook* hook = nullptr);
  eprosima::fastdds::dds::StatusMask Mask() const;

  /// Sleeps until on_data_available was called after the previous WaitForData returned (or
  /// `timeout`); true if it was. Only with signal_data.
  bool WaitForData(std::chrono::nanoseconds timeout);

  void on_data_available(eprosima::fastdds::dds::DataReader* reader) override;

  void on_subscription_matched(eprosima::fastdds::dds::DataReader* reader,
                               const eprosima::fastdds::dds::SubscriptionMatchedStatus& s) override;
  void on_requested_deadline_missed(
      eprosima::fastdds::dds::DataReader* reader,
      const eprosima::fastdds::dds::RequestedDeadlineMissedStatus& s) override;
  void on_liveliness_changed(eprosima::fastdds::dds::DataReader* reader,
                             const eprosima::fastdds::dds::LivelinessChangedStatus& s) override;
  void on_sample_lost(eprosima::fastdds::dds::DataReader* reader,
                      const eprosima::fastdds::dds::SampleLostStatus& s) override;
  void on_sample_rejected(eprosima::fastdds::dds::DataReader* reader,
                          const eprosima::fastdds::dds::SampleRejectedStatus& s) override;
  void on_requested_incompatible_qos(
      eprosima::fastdds::dds::DataReader* reader,
      const eprosima::fastdds::dds::RequestedIncompatibleQosStatus& s) override;

 private:
  bool signal_data_;
  DataHook* hook_;
  std::mutex data_mutex_;
  std::condition_variable data_cv_;
  std::uint64_t data_seq_ = 0;   // on_data_available calls
  std::uint64_t data_seen_ = 0;  // value at the last WaitForData return
};

}  // namespace stork::dds
