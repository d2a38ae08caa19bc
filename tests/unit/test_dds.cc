// Unit tests of common/dds: QoS profiles, typed wait-for-sample, watchdog, conversions.

#include <sched.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdlib>
#include <limits>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include <catch2/catch.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>
#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>

#include "dds/clock.h"
#include "dds/conversions.h"
#include "dds/delivery_thread.h"
#include "dds/participant.h"
#include "dds/qos.h"
#include "dds/reader.h"
#include "dds/watchdog.h"
#include "dds/writer.h"

namespace fdds = eprosima::fastdds::dds;
using eprosima::fastrtps::types::ReturnCode_t;
using namespace std::chrono_literals;

namespace {

const std::string kQosFile = std::string(STORK_SOURCE_DIR) + "/deploy/qos/stork_qos.xml";

// A domain of its own per test process, so parallel ctest runs do not see each other.
void IsolateDomain() {
  static const bool done = [] {
    const std::string id = std::to_string(100 + getpid() % 100);
    setenv("STORK_DOMAIN_ID", id.c_str(), 1);
    return true;
  }();
  (void)done;
}

stork::dds::ParticipantOptions Options(stork::dds::Mode mode) {
  IsolateDomain();
  stork::dds::ParticipantOptions o;
  o.mode = mode;
  o.qos_file = kQosFile;
  return o;
}

}  // namespace

TEST_CASE("the QoS file loads and holds every profile the code names", "[unit][dds]") {
  stork::dds::LoadQosProfiles(kQosFile);
  stork::dds::LoadQosProfiles(kQosFile);  // second load is a no-op, not an error
  stork::dds::Participant p(Options(stork::dds::Mode::kLockstep));
  for (const auto& name : stork::dds::AllProfileNames()) {
    INFO(name);
    if (name.find("participant") != std::string::npos) {
      fdds::DomainParticipantQos qos;
      CHECK(fdds::DomainParticipantFactory::get_instance()->get_participant_qos_from_profile(
                name, qos) == ReturnCode_t::RETCODE_OK);
    } else if (name.find("writer") != std::string::npos) {
      fdds::DataWriterQos qos;
      CHECK(p.publisher()->get_datawriter_qos_from_profile(name, qos) == ReturnCode_t::RETCODE_OK);
    } else {
      fdds::DataReaderQos qos;
      CHECK(p.subscriber()->get_datareader_qos_from_profile(name, qos) == ReturnCode_t::RETCODE_OK);
    }
  }
  SECTION("realtime streams: best-effort newest-only readers; writers reliable for the recorder, never blocking") {
    fdds::DataWriterQos w;
    REQUIRE(p.publisher()->get_datawriter_qos_from_profile(
                stork::dds::WriterProfile(stork::dds::Mode::kRealtime, stork::dds::Flow::kStream),
                w) == ReturnCode_t::RETCODE_OK);
    CHECK(w.reliability().kind == fdds::RELIABLE_RELIABILITY_QOS);
    CHECK(w.history().kind == fdds::KEEP_LAST_HISTORY_QOS);  // KEEP_LAST: a write never waits for acks
    CHECK(w.history().depth == 64);
    fdds::DataReaderQos sr;
    REQUIRE(p.subscriber()->get_datareader_qos_from_profile(
                stork::dds::ReaderProfile(stork::dds::Mode::kRealtime, stork::dds::Flow::kStream),
                sr) == ReturnCode_t::RETCODE_OK);
    CHECK(sr.reliability().kind == fdds::BEST_EFFORT_RELIABILITY_QOS);
    CHECK(sr.history().kind == fdds::KEEP_LAST_HISTORY_QOS);
    CHECK(sr.history().depth == 1);
    CHECK(w.data_sharing().kind() == fdds::AUTO);
    CHECK(w.publish_mode().kind == fdds::SYNCHRONOUS_PUBLISH_MODE);
    CHECK(w.deadline().period == eprosima::fastrtps::c_TimeInfinite);  // watchdog instead
    fdds::DataReaderQos m;
    REQUIRE(p.subscriber()->get_datareader_qos_from_profile(
                stork::dds::ReaderProfile(stork::dds::Mode::kRealtime, stork::dds::Flow::kMonitor),
                m) == ReturnCode_t::RETCODE_OK);
    CHECK(m.deadline().period.to_ns() >= 5'000'000);  // >= 5 ms: coarse alarm only
    CHECK(m.reliability().kind == fdds::BEST_EFFORT_RELIABILITY_QOS);
  }
  SECTION("lockstep streams deliver every sample") {
    fdds::DataReaderQos r;
    REQUIRE(p.subscriber()->get_datareader_qos_from_profile(
                stork::dds::ReaderProfile(stork::dds::Mode::kLockstep, stork::dds::Flow::kStream),
                r) == ReturnCode_t::RETCODE_OK);
    CHECK(r.reliability().kind == fdds::RELIABLE_RELIABILITY_QOS);
    CHECK(r.history().kind == fdds::KEEP_ALL_HISTORY_QOS);
    // No per-sample timer work (a deadline re-arm, a liveliness assertion): the simulator's per-tick
    // command timeout and the services' input watchdogs see a stalled stream instead.
    fdds::DataWriterQos w;
    REQUIRE(p.publisher()->get_datawriter_qos_from_profile(
                stork::dds::WriterProfile(stork::dds::Mode::kLockstep, stork::dds::Flow::kStream),
                w) == ReturnCode_t::RETCODE_OK);
    CHECK(w.deadline().period == eprosima::fastrtps::c_TimeInfinite);
    CHECK(w.liveliness().lease_duration == eprosima::fastrtps::c_TimeInfinite);
    CHECK(r.deadline().period == eprosima::fastrtps::c_TimeInfinite);
    CHECK(r.liveliness().lease_duration == eprosima::fastrtps::c_TimeInfinite);
    // VOLATILE writers: a transient-local history made a lockstep tick slower (docs/dds.md).
    CHECK(w.durability().kind == fdds::VOLATILE_DURABILITY_QOS);
  }
  SECTION("isolated profiles: each shared one again with UDPv4 only and no data-sharing") {
    using stork::dds::Flow;
    using stork::dds::Memory;
    using stork::dds::Mode;
    for (const Mode m : {Mode::kLockstep, Mode::kRealtime}) {
      fdds::DomainParticipantQos pq;
      REQUIRE(fdds::DomainParticipantFactory::get_instance()->get_participant_qos_from_profile(
                  stork::dds::ParticipantProfile(m, Memory::kIsolated), pq) == ReturnCode_t::RETCODE_OK);
      CHECK_FALSE(pq.transport().use_builtin_transports);
      REQUIRE(pq.transport().user_transports.size() == 1);
      CHECK(std::dynamic_pointer_cast<eprosima::fastdds::rtps::UDPv4TransportDescriptor>(
                pq.transport().user_transports.front()) != nullptr);
      fdds::DomainParticipantQos shared;
      REQUIRE(fdds::DomainParticipantFactory::get_instance()->get_participant_qos_from_profile(
                  stork::dds::ParticipantProfile(m), shared) == ReturnCode_t::RETCODE_OK);
      CHECK(shared.transport().use_builtin_transports);
      CHECK(pq.wire_protocol().builtin.discovery_config.leaseDuration ==
            shared.wire_protocol().builtin.discovery_config.leaseDuration);
      for (const Flow f : {Flow::kStream, Flow::kMonitor, Flow::kEvent, Flow::kReport}) {
        INFO(stork::dds::WriterProfile(m, f, Memory::kIsolated));
        fdds::DataWriterQos w, ws;
        REQUIRE(p.publisher()->get_datawriter_qos_from_profile(
                    stork::dds::WriterProfile(m, f, Memory::kIsolated), w) == ReturnCode_t::RETCODE_OK);
        REQUIRE(p.publisher()->get_datawriter_qos_from_profile(stork::dds::WriterProfile(m, f), ws) ==
                ReturnCode_t::RETCODE_OK);
        CHECK(w.data_sharing().kind() == fdds::OFF);
        CHECK(ws.data_sharing().kind() == fdds::AUTO);
        // Otherwise the same QoS.
        CHECK(w.reliability().kind == ws.reliability().kind);
        CHECK(w.history().kind == ws.history().kind);
        CHECK(w.history().depth == ws.history().depth);
        CHECK(w.durability().kind == ws.durability().kind);
        CHECK(w.publish_mode().kind == ws.publish_mode().kind);
        CHECK(w.deadline().period == ws.deadline().period);
        CHECK(w.liveliness().lease_duration == ws.liveliness().lease_duration);
        fdds::DataReaderQos r, rs;
        REQUIRE(p.subscriber()->get_datareader_qos_from_profile(
                    stork::dds::ReaderProfile(m, f, Memory::kIsolated), r) == ReturnCode_t::RETCODE_OK);
        REQUIRE(p.subscriber()->get_datareader_qos_from_profile(stork::dds::ReaderProfile(m, f), rs) ==
                ReturnCode_t::RETCODE_OK);
        CHECK(r.data_sharing().kind() == fdds::OFF);
        CHECK(r.reliability().kind == rs.reliability().kind);
        CHECK(r.history().depth == rs.history().depth);
        CHECK(r.durability().kind == rs.durability().kind);
        CHECK(r.deadline().period == rs.deadline().period);
        CHECK(r.liveliness().lease_duration == rs.liveliness().lease_duration);
      }
    }
  }
  SECTION("an unknown profile name is refused") {
    CHECK_THROWS(stork::dds::Writer<stork::msg::SensorData>(p, "stork/test_unknown",
                                                            std::string("no_such_profile")));
  }
}

TEST_CASE("mode and domain id parsing", "[unit][dds]") {
  CHECK(stork::dds::ParseMode("lockstep") == stork::dds::Mode::kLockstep);
  CHECK(stork::dds::ParseMode("realtime") == stork::dds::Mode::kRealtime);
  CHECK_THROWS_AS(stork::dds::ParseMode("fast"), std::invalid_argument);
  const char* saved = std::getenv("STORK_DOMAIN_ID");
  const std::string saved_value = saved ? saved : "";
  unsetenv("STORK_DOMAIN_ID");
  CHECK(stork::dds::ResolveDomainId() == 0);
  CHECK(stork::dds::ResolveDomainId(7) == 7);
  setenv("STORK_DOMAIN_ID", "42", 1);
  CHECK(stork::dds::ResolveDomainId(7) == 42);
  setenv("STORK_DOMAIN_ID", "x1", 1);
  CHECK_THROWS_AS(stork::dds::ResolveDomainId(), std::invalid_argument);
  setenv("STORK_DOMAIN_ID", "300", 1);
  CHECK_THROWS_AS(stork::dds::ResolveDomainId(), std::invalid_argument);
  if (saved) {
    setenv("STORK_DOMAIN_ID", saved_value.c_str(), 1);
  } else {
    unsetenv("STORK_DOMAIN_ID");
  }
}

TEST_CASE("wait-for-sample times out when nothing is published and returns a published sample",
          "[unit][dds]") {
  for (auto mode : {stork::dds::Mode::kLockstep, stork::dds::Mode::kRealtime})
  for (auto wake : {stork::dds::ReaderWake::kAuto, stork::dds::ReaderWake::kCondition,
                    stork::dds::ReaderWake::kWaitSet, stork::dds::ReaderWake::kNewestHandOff}) {
    const std::string wake_name = std::to_string(static_cast<int>(wake));
    INFO(stork::dds::ModeName(mode) << ", wake " << wake_name);
    stork::dds::Participant pub_side(Options(mode));
    stork::dds::Participant sub_side(Options(mode));
    const std::string topic = std::string("stork/test_wait_") + stork::dds::ModeName(mode) + "_" + wake_name;
    stork::dds::Reader<stork::msg::SensorData> reader(sub_side, topic, std::nullopt, wake);
    if (wake == stork::dds::ReaderWake::kAuto) {
      CHECK(reader.wake() == (mode == stork::dds::Mode::kRealtime ? stork::dds::ReaderWake::kNewestHandOff
                                                                   : stork::dds::ReaderWake::kCondition));
    }
    stork::msg::SensorData got;

    // Nothing published: the wait sleeps for the timeout, then gives up.
    const auto t0 = std::chrono::steady_clock::now();
    CHECK_FALSE(reader.WaitTake(got, 50ms));
    const auto waited = std::chrono::steady_clock::now() - t0;
    CHECK(waited >= 49ms);
    CHECK(waited < 250ms);

    stork::dds::Writer<stork::msg::SensorData> writer(pub_side, topic);
    REQUIRE(writer.WaitMatched(1, 5000ms));
    REQUIRE(reader.WaitMatched(1, 5000ms));
    stork::msg::SensorData sent;
    sent.header().tick(1234);
    sent.header().stamp_ns(1'234'000'000);
    sent.joint_position()[3] = 0.75;
    sent.imu().orientation().w(1.0);
    const std::int64_t before = stork::dds::SteadyNowNs();
    REQUIRE(writer.Write(sent));
    CHECK(sent.header().sent_ns() >= before);
    REQUIRE(reader.WaitTake(got, 2000ms));
    CHECK(got.header().tick() == 1234u);
    CHECK(got.header().sent_ns() == sent.header().sent_ns());
    CHECK(got.joint_position()[3] == 0.75);
    CHECK_FALSE(reader.Take(got));  // taken once only

    // Newest-wins draining for realtime consumers.
    for (std::uint64_t k = 0; k < 3; ++k) {
      sent.header().tick(k);
      REQUIRE(writer.Write(sent));
    }
    std::this_thread::sleep_for(50ms);
    const int n = reader.TakeLatest(got);
    CHECK(n >= 1);
    CHECK(got.header().tick() == 2u);
  }
}

TEST_CASE("realtime readers keep only the newest sample of per-tick flows, never of events or reports",
          "[unit][dds]") {
  stork::dds::Participant side(Options(stork::dds::Mode::kRealtime));
  stork::dds::Reader<stork::msg::SensorData> stream(side, "stork/test_wake_stream");
  stork::dds::Reader<stork::msg::GroundTruth> monitor(side, "stork/test_wake_monitor");
  stork::dds::Reader<stork::msg::Disturbance> event(side, "stork/test_wake_event");
  stork::dds::Reader<stork::msg::DisturbanceReport> report(side, "stork/test_wake_report");
  CHECK(stream.wake() == stork::dds::ReaderWake::kNewestHandOff);
  CHECK(monitor.wake() == stork::dds::ReaderWake::kNewestHandOff);
  CHECK(event.wake() == stork::dds::ReaderWake::kCondition);
  CHECK(report.wake() == stork::dds::ReaderWake::kCondition);
}

TEST_CASE("delivery-thread policy: on request, new threads of a SCHED_OTHER creator get SCHED_BATCH",
          "[unit][dds]") {
  using stork::dds::DeliveryThread;
  REQUIRE(sched_getscheduler(0) == SCHED_OTHER);
  // A thread of our own that appears between two snapshots, as Fast DDS's listener does.
  std::mutex m;
  std::condition_variable cv;
  bool quit = false;
  int tid = 0;
  const auto before = stork::dds::ProcessThreadIds();
  std::thread t([&] {
    {
      std::lock_guard<std::mutex> lock(m);
      tid = static_cast<int>(syscall(SYS_gettid));
    }
    cv.notify_all();
    std::unique_lock<std::mutex> lock(m);
    cv.wait(lock, [&] { return quit; });
  });
  {
    std::unique_lock<std::mutex> lock(m);
    cv.wait(lock, [&] { return tid != 0; });
  }
  const auto after = stork::dds::ProcessThreadIds();
  CHECK(std::find(before.begin(), before.end(), tid) == before.end());
  REQUIRE(std::find(after.begin(), after.end(), tid) != after.end());
  CHECK(stork::dds::ApplyDeliveryThreadPolicy(DeliveryThread::kInherit, before, after) == 0);
  CHECK(stork::dds::ThreadSchedulingPolicy(tid) == SCHED_OTHER);
  CHECK(stork::dds::ApplyDeliveryThreadPolicy(DeliveryThread::kNoWakeupPreemption, before, after) == 1);
  CHECK(stork::dds::ThreadSchedulingPolicy(tid) == SCHED_BATCH);
  CHECK(stork::dds::ThreadSchedulingPolicy(static_cast<int>(syscall(SYS_gettid))) == SCHED_OTHER);
  // Threads that existed before are never touched, and a thread set already is left alone.
  CHECK(stork::dds::ApplyDeliveryThreadPolicy(DeliveryThread::kNoWakeupPreemption, after, after) == 0);
  CHECK(stork::dds::ApplyDeliveryThreadPolicy(DeliveryThread::kNoWakeupPreemption, before, after) == 0);
  // The default and its override.
  const char* saved_env = std::getenv("STORK_DDS_DELIVERY_THREAD");
  const std::string saved = saved_env != nullptr ? saved_env : "";
  unsetenv("STORK_DDS_DELIVERY_THREAD");
  CHECK(stork::dds::DefaultDeliveryThread() == DeliveryThread::kInherit);
  setenv("STORK_DDS_DELIVERY_THREAD", "inherit", 1);
  CHECK(stork::dds::DefaultDeliveryThread() == DeliveryThread::kInherit);
  setenv("STORK_DDS_DELIVERY_THREAD", "no-wakeup-preemption", 1);
  CHECK(stork::dds::DefaultDeliveryThread() == DeliveryThread::kNoWakeupPreemption);
  setenv("STORK_DDS_DELIVERY_THREAD", "batch", 1);
  CHECK_THROWS_WITH(stork::dds::DefaultDeliveryThread(), Catch::Contains("STORK_DDS_DELIVERY_THREAD"));
  unsetenv("STORK_DDS_DELIVERY_THREAD");
  if (saved_env != nullptr) setenv("STORK_DDS_DELIVERY_THREAD", saved.c_str(), 1);
  {
    std::lock_guard<std::mutex> lock(m);
    quit = true;
  }
  cv.notify_all();
  t.join();

  // A real data-sharing reader: its delivery thread gets the policy (or keeps ours with kInherit),
  // and samples still arrive.
  stork::dds::Participant p(Options(stork::dds::Mode::kRealtime));
  const std::string topic = "stork/test_delivery_thread";
  auto batch_threads = [](const std::vector<int>& ids) {
    int n = 0;
    for (const int id : ids) n += stork::dds::ThreadSchedulingPolicy(id) == SCHED_BATCH ? 1 : 0;
    return n;
  };
  const int batch_before = batch_threads(stork::dds::ProcessThreadIds());
  stork::dds::Reader<stork::msg::SensorData> inherit(p, topic, std::nullopt, stork::dds::ReaderWake::kAuto,
                                                     DeliveryThread::kInherit);
  CHECK(inherit.delivery_threads_changed() == 0);
  CHECK(batch_threads(stork::dds::ProcessThreadIds()) == batch_before);
  stork::dds::Reader<stork::msg::SensorData> reader(p, topic, std::nullopt, stork::dds::ReaderWake::kAuto,
                                                    DeliveryThread::kNoWakeupPreemption);
  CHECK(reader.delivery_threads_changed() >= 1);
  CHECK(batch_threads(stork::dds::ProcessThreadIds()) == batch_before + reader.delivery_threads_changed());
  stork::dds::Writer<stork::msg::SensorData> writer(p, topic);
  REQUIRE(writer.WaitMatched(2, 5000ms));
  stork::msg::SensorData sent, got;
  sent.header().tick(77);
  sent.imu().orientation().w(1.0);
  REQUIRE(writer.Write(sent));
  REQUIRE(reader.WaitTake(got, 2000ms));
  CHECK(got.header().tick() == 77u);
  REQUIRE(inherit.WaitTake(got, 2000ms));
  CHECK(got.header().tick() == 77u);
}

TEST_CASE("the staleness watchdog counts late, stale, gaps and silences", "[unit][dds]") {
  stork::dds::WatchdogLimits limits;
  limits.max_age_ns = 2'000'000;
  limits.max_silence_ns = 5'000'000;
  limits.max_tick_lag = 1;
  stork::dds::StalenessWatchdog w("test", limits);
  const std::int64_t t = 1'000'000'000;
  w.OnSample(0, t, t + 100'000, 0);
  w.OnSample(1, t + 1'000'000, t + 1'200'000, 1);
  CHECK(w.stats().late == 0);
  w.OnSample(4, t + 2'000'000, t + 5'000'000, 4);  // 3 ms old, ticks 2-3 missing
  CHECK(w.stats().late == 1);
  CHECK(w.stats().gaps == 2);
  w.OnSample(5, t + 5'500'000, t + 5'600'000, 8);  // consumer 3 ticks ahead
  CHECK(w.stats().stale == 1);
  w.OnSample(5, t + 5'600'000, t + 5'700'000, 8);
  CHECK(w.stats().out_of_order == 1);
  CHECK(w.stats().max_age_ns == 3'000'000);
  CHECK_FALSE(w.CheckSilence(t + 9'000'000));
  CHECK(w.CheckSilence(t + 11'000'000));
  CHECK(w.CheckSilence(t + 12'000'000));
  CHECK(w.stats().silences == 1);  // one episode
  w.OnSample(6, t + 12'000'000, t + 12'100'000, 6);
  CHECK_FALSE(w.CheckSilence(t + 13'000'000));
  CHECK(w.stats().samples == 6);
}

TEST_CASE("conversions round-trip and reject non-finite values and non-unit quaternions",
          "[unit][dds]") {
  stork::SensorSample s;
  s.stamp.tick = 77;
  s.stamp.stamp_ns = 77'000'000;
  for (int i = 0; i < stork::kNumJoints; ++i) {
    s.joint_position[i] = 0.1 * i;
    s.joint_velocity[i] = -0.2 * i;
    s.joint_torque[i] = 3.0 * i;
  }
  s.imu_orientation = Eigen::Quaterniond(Eigen::AngleAxisd(0.3, Eigen::Vector3d(1, 2, 3).normalized()));
  s.imu_angular_velocity = {0.1, 0.2, 0.3};
  s.imu_linear_acceleration = {0.0, 0.1, 9.81};
  s.foot_wrench[1].force = {1, 2, 200};
  s.foot_wrench[0].torque = {-1, 0.5, 0.25};

  stork::msg::SensorData m;
  stork::dds::ToMsg(s, m);
  stork::SensorSample back;
  stork::dds::RejectionCounter counter;
  REQUIRE(stork::dds::FromMsg(m, back, counter));
  CHECK(counter.total() == 0);
  CHECK(back.stamp.tick == 77u);
  CHECK(back.stamp.stamp_ns == 77'000'000);
  CHECK(back.joint_position == s.joint_position);
  CHECK(back.joint_velocity == s.joint_velocity);
  CHECK(back.joint_torque == s.joint_torque);
  CHECK(back.imu_orientation.coeffs().isApprox(s.imu_orientation.coeffs(), 1e-15));
  CHECK(back.imu_linear_acceleration == s.imu_linear_acceleration);
  CHECK(back.foot_wrench[1].force == s.foot_wrench[1].force);
  CHECK(back.foot_wrench[0].torque == s.foot_wrench[0].torque);

  SECTION("NaN in a joint field") {
    m.joint_velocity()[4] = std::numeric_limits<double>::quiet_NaN();
    CHECK_FALSE(stork::dds::FromMsg(m, back, counter));
    CHECK(counter.non_finite == 1);
    CHECK(counter.last_field == "joint_velocity[4]");
  }
  SECTION("infinity in a wrench") {
    m.foot_wrench()[0].force().z(std::numeric_limits<double>::infinity());
    CHECK_FALSE(stork::dds::FromMsg(m, back, counter));
    CHECK(counter.non_finite == 1);
  }
  SECTION("non-unit quaternion") {
    m.imu().orientation().w(m.imu().orientation().w() * 1.01);
    CHECK_FALSE(stork::dds::FromMsg(m, back, counter));
    CHECK(counter.non_unit_quaternion == 1);
    CHECK(counter.last_field == "imu.orientation");
  }
  SECTION("zero quaternion") {
    m.imu().orientation().w(0.0);
    m.imu().orientation().x(0.0);
    m.imu().orientation().y(0.0);
    m.imu().orientation().z(0.0);
    CHECK_FALSE(stork::dds::FromMsg(m, back, counter));
    CHECK(counter.non_unit_quaternion == 1);
  }

  SECTION("joint command") {
    stork::TorqueCommand c;
    c.stamp.tick = 5;
    c.torque[2] = -12.5;
    stork::msg::JointCommand cm;
    stork::dds::ToMsg(c, cm);
    stork::TorqueCommand cb;
    stork::dds::RejectionCounter cc;
    REQUIRE(stork::dds::FromMsg(cm, cb, cc));
    CHECK(cb.stamp.tick == 5u);
    CHECK(cb.torque == c.torque);
    cm.torque()[9] = -std::numeric_limits<double>::infinity();
    CHECK_FALSE(stork::dds::FromMsg(cm, cb, cc));
    CHECK(cc.non_finite == 1);
  }

  SECTION("robot state") {
    stork::FloatingBaseState f;
    f.stamp.tick = 9;
    f.base_position = {0.1, -0.2, 0.9};
    f.base_orientation = Eigen::Quaterniond(Eigen::AngleAxisd(-0.2, Eigen::Vector3d::UnitZ()));
    f.base_angular_velocity = {0.3, 0, 0};
    f.joint_position[7] = 1.1;
    stork::msg::RobotState rm;
    stork::dds::ToMsg(f, rm);
    stork::FloatingBaseState fb;
    stork::dds::RejectionCounter rc;
    REQUIRE(stork::dds::FromMsg(rm, fb, rc));
    CHECK(fb.base_position == f.base_position);
    CHECK(fb.base_orientation.coeffs().isApprox(f.base_orientation.coeffs(), 1e-15));
    CHECK(fb.joint_position == f.joint_position);
    rm.base_orientation().x(0.5);
    CHECK_FALSE(stork::dds::FromMsg(rm, fb, rc));
    CHECK(rc.non_unit_quaternion == 1);
  }
}
