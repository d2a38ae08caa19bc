#pragma once
// Typed DataWriter created from a named XML profile. Write() stamps header.sent_ns.

#include <atomic>
#include <chrono>
#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>

#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <spdlog/spdlog.h>

#include "dds/clock.h"
#include "dds/events.h"
#include "dds/participant.h"

namespace stork::dds {

/// Publishes messages of type Msg (any IDL type with a `header`). Destroy before its Participant.
template <typename Msg>
class Writer {
 public:
  /// Creates the writer on `topic` from `profile` (default: WriterProfile(participant mode, the
  /// message's flow, participant memory)). Throws std::runtime_error if the profile is unknown or creation fails.
  explicit Writer(Participant& participant, const std::string& topic = MsgTraits<Msg>::kTopic,
                  std::optional<std::string> profile = std::nullopt)
      : publisher_(participant.publisher()), events_(topic + " writer") {
    const std::string name =
        profile.value_or(WriterProfile(participant.mode(), MsgTraits<Msg>::kFlow, participant.memory()));
    writer_ = publisher_->create_datawriter_with_profile(participant.GetTopic<Msg>(topic), name,
                                                         &events_, WriterEvents::Mask());
    if (writer_ == nullptr) {
      throw std::runtime_error("cannot create DataWriter on " + topic + " from profile " + name);
    }
  }
  ~Writer() { publisher_->delete_datawriter(writer_); }
  Writer(const Writer&) = delete;
  Writer& operator=(const Writer&) = delete;

  /// Sets msg.header().sent_ns() to SteadyNowNs() and publishes. Returns false (and counts) if
  /// DDS refused the sample, e.g. a reliable reader kept the history full past max_blocking_time.
  bool Write(Msg& msg) {
    msg.header().sent_ns(SteadyNowNs());
    if (writer_->write(&msg)) return true;  // write(void*) returns bool in Fast DDS 2.9
    const auto n = ++write_failures_;
    if (n == 1 || n % 1000 == 0) {
      spdlog::warn("{}: write failed ({} so far)", writer_->get_topic()->get_name(), n);
    }
    return false;
  }

  /// Waits until `count` readers are matched; true if they are.
  bool WaitMatched(int count, std::chrono::milliseconds timeout) const {
    return events_.WaitMatched(count, timeout);
  }
  /// Waits until every matched reliable reader acknowledged every sample written (immediately
  /// true for a best-effort writer); false on timeout. Call before exiting, so the last samples
  /// are not lost with the process (over UDP a repair needs the writer alive).
  bool WaitAcknowledged(std::chrono::milliseconds timeout) const {
    const auto ns = std::chrono::duration_cast<std::chrono::nanoseconds>(timeout).count();
    return writer_->wait_for_acknowledgments(eprosima::fastrtps::Duration_t(
               static_cast<std::int32_t>(ns / 1'000'000'000),
               static_cast<std::uint32_t>(ns % 1'000'000'000))) == eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK;
  }
  EventCounts events() const { return events_.counts(); }
  std::uint64_t write_failures() const { return write_failures_.load(); }
  eprosima::fastdds::dds::DataWriter* get() const { return writer_; }

 private:
  eprosima::fastdds::dds::Publisher* publisher_;
  WriterEvents events_;
  eprosima::fastdds::dds::DataWriter* writer_ = nullptr;
  std::atomic<std::uint64_t> write_failures_{0};
};

}  // namespace stork::dds
