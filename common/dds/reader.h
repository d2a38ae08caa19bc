#pragma once
// Typed DataReader created from a named XML profile, with a wait-for-sample that sleeps (never
// spins) and hands the sample to the caller's thread. Listeners never process data.

#include <chrono>
#include <cstdint>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include <fastdds/dds/core/condition/WaitSet.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/ReadCondition.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>

#include "dds/delivery_thread.h"
#include "dds/events.h"
#include "dds/participant.h"

namespace stork::dds {

/// How Reader::WaitTake sleeps until a sample arrives (docs/dds.md has the measured differences).
enum class ReaderWake {
  kAuto,       ///< kNewestHandOff for realtime streams/monitors, kCondition otherwise
  kWaitSet,    ///< a DDS WaitSet on a ReadCondition (unread samples); the caller takes the sample
  kCondition,  ///< a condition variable notified from on_data_available; the caller takes the sample
  /// Fast DDS's delivery thread copies the newest sample into a one-slot mailbox, then wakes the
  /// caller, which never touches the DDS reader (no lock hand-off with the delivery thread).
  /// Newest-only: intermediate samples are dropped, so only for KEEP_LAST 1 semantics (realtime).
  kNewestHandOff,
};

/// Receives messages of type Msg. Use from one thread. Destroy before its Participant.
template <typename Msg>
class Reader : private DataHook {
 public:
  /// Creates the reader on `topic` from `profile` (default: ReaderProfile(participant mode, the
  /// message's flow, participant memory)); `delivery` (default: DefaultDeliveryThread()) is applied to the thread Fast
  /// DDS creates with a data-sharing reader (delivery_thread.h). Create readers in one thread at a
  /// time (the new thread is found as the one that appeared during creation). Throws
  /// std::runtime_error if the profile is unknown or creation fails.
  explicit Reader(Participant& participant, const std::string& topic = MsgTraits<Msg>::kTopic,
                  std::optional<std::string> profile = std::nullopt,
                  ReaderWake wake = ReaderWake::kAuto,
                  std::optional<DeliveryThread> delivery = std::nullopt)
      : subscriber_(participant.subscriber()),
        wake_(Resolve(wake, participant.mode())),
        events_(topic + " reader", wake_ != ReaderWake::kWaitSet,
                wake_ == ReaderWake::kNewestHandOff ? this : nullptr) {
    namespace fdds = eprosima::fastdds::dds;
    const std::string name =
        profile.value_or(ReaderProfile(participant.mode(), MsgTraits<Msg>::kFlow, participant.memory()));
    fdds::Topic* dds_topic = participant.GetTopic<Msg>(topic);
    const std::vector<int> threads_before = ProcessThreadIds();
    reader_ = subscriber_->create_datareader_with_profile(dds_topic, name, &events_, events_.Mask());
    if (reader_ == nullptr) {
      throw std::runtime_error("cannot create DataReader on " + topic + " from profile " + name);
    }
    delivery_threads_changed_ = ApplyDeliveryThreadPolicy(delivery.value_or(DefaultDeliveryThread()),
                                                          threads_before, ProcessThreadIds());
    unread_ = reader_->create_readcondition(fdds::NOT_READ_SAMPLE_STATE, fdds::ANY_VIEW_STATE,
                                            fdds::ANY_INSTANCE_STATE);
    if (unread_ == nullptr) throw std::runtime_error("cannot create ReadCondition on " + topic);
    waitset_.attach_condition(*unread_);
  }
  ~Reader() override {
    waitset_.detach_condition(*unread_);
    reader_->delete_readcondition(unread_);
    subscriber_->delete_datareader(reader_);
  }
  Reader(const Reader&) = delete;
  Reader& operator=(const Reader&) = delete;

  /// Takes the oldest unread sample (newest-hand-off: the newest one) into `out`; false (out
  /// unchanged) if there is none.
  bool Take(Msg& out) {
    if (wake_ == ReaderWake::kNewestHandOff) {
      std::lock_guard<std::mutex> lock(mailbox_mutex_);
      if (!mailbox_full_) return false;
      out = mailbox_;
      mailbox_full_ = false;
      return true;
    }
    return TakeFromDds(out);
  }

  /// Takes the next sample, sleeping up to `timeout` for one to arrive; false on timeout.
  bool WaitTake(Msg& out, std::chrono::nanoseconds timeout) {
    if (Take(out)) return true;
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    for (;;) {
      const auto left = deadline - std::chrono::steady_clock::now();
      if (left <= std::chrono::nanoseconds::zero()) return Take(out);
      const auto ns = std::chrono::duration_cast<std::chrono::nanoseconds>(left).count();
      if (wake_ == ReaderWake::kWaitSet) {
        eprosima::fastdds::dds::ConditionSeq active;
        waitset_.wait(active, eprosima::fastrtps::Duration_t(static_cast<std::int32_t>(ns / 1'000'000'000),
                                                             static_cast<std::uint32_t>(ns % 1'000'000'000)));
      } else {
        events_.WaitForData(std::chrono::nanoseconds(ns));
      }
      if (Take(out)) return true;
    }
  }

  /// Drains every unread sample and keeps the newest in `out`; returns how many were taken
  /// (0: out unchanged). Realtime consumers use this (zero-order hold on the newest data).
  int TakeLatest(Msg& out) {
    int n = 0;
    while (Take(out)) ++n;
    return n;
  }

  /// Waits until `count` writers are matched; true if they are.
  bool WaitMatched(int count, std::chrono::milliseconds timeout) const {
    return events_.WaitMatched(count, timeout);
  }
  EventCounts events() const { return events_.counts(); }
  ReaderWake wake() const { return wake_; }
  /// How many threads created with this reader were given the DeliveryThread policy.
  int delivery_threads_changed() const { return delivery_threads_changed_; }
  eprosima::fastdds::dds::DataReader* get() const { return reader_; }

 private:
  static ReaderWake Resolve(ReaderWake wake, Mode mode) {
    if (wake != ReaderWake::kAuto) return wake;
    // Only the per-tick flows may drop all but the newest sample; every event and report counts.
    constexpr Flow kFlow = MsgTraits<Msg>::kFlow;
    const bool per_tick = kFlow == Flow::kStream || kFlow == Flow::kMonitor;
    const bool newest_only = mode == Mode::kRealtime && per_tick;
    return newest_only ? ReaderWake::kNewestHandOff : ReaderWake::kCondition;
  }

  bool TakeFromDds(Msg& out) { return TakeFromDds(reader_, out); }
  bool TakeFromDds(eprosima::fastdds::dds::DataReader* reader, Msg& out) {
    eprosima::fastdds::dds::SampleInfo info;
    while (reader->take_next_sample(&scratch_, &info) ==
           eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK) {
      if (info.valid_data) {
        out = scratch_;
        return true;
      }
    }
    return false;
  }

  /// Fast DDS's delivery thread (DataHook): newest sample into the mailbox. The reading thread
  /// only ever locks mailbox_mutex_, never the DDS reader, so the lock order cannot invert. Takes
  /// from the reader Fast DDS passes, not reader_: a sample can arrive while
  /// create_datareader_with_profile is still running (reader_ still null; seen with a transport
  /// reader that matched an already-publishing writer: a segfault in take_next_sample).
  void OnData(eprosima::fastdds::dds::DataReader* reader) override {
    std::lock_guard<std::mutex> lock(mailbox_mutex_);
    while (TakeFromDds(reader, mailbox_)) mailbox_full_ = true;
  }

  eprosima::fastdds::dds::Subscriber* subscriber_;
  ReaderWake wake_;
  ReaderEvents events_;
  eprosima::fastdds::dds::DataReader* reader_ = nullptr;
  int delivery_threads_changed_ = 0;
  eprosima::fastdds::dds::ReadCondition* unread_ = nullptr;
  eprosima::fastdds::dds::WaitSet waitset_;
  Msg scratch_;  // used by the delivery thread (hand-off) or the reading thread (others), never both
  std::mutex mailbox_mutex_;
  Msg mailbox_;
  bool mailbox_full_ = false;
};

}  // namespace stork::dds
