// DDS round-trip latency between two processes with Stork's realtime QoS, against a raw UDP socket
// ping-pong on loopback measured in the same run.
//
//   bench_dds [--json FILE] [--samples N] [--levers | --lever NAME] [--threads]
//             [--normal] [--fifo P] [--fifo-echo P] [--cpu-ping C] [--cpu-echo C]
//
// The parent process pings at 1 kHz (absolute-time sleeps) and a child process (this binary,
// fork/exec'd in an echo role) sends every message straight back. The message is a SensorData
// (the largest per-tick message of the control loop). --levers also measures Fast DDS variants,
// one latency lever at a time (docs/dds.md records the figures). By default every process, UDP and
// DDS alike, runs SCHED_FIFO 50 on the last CPU (as the services run under deploy/stork --rt auto);
// --normal runs them SCHED_OTHER, unpinned. --threads prints per-thread CPU time, sleeps (wake-ups)
// and preemptions per round trip of both processes.

#include <arpa/inet.h>
#include <dirent.h>
#include <netinet/in.h>
#include <sched.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include <CLI/CLI.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <spdlog/spdlog.h>

#include "dds/clock.h"
#include "dds/participant.h"
#include "dds/reader.h"
#include "dds/writer.h"
#include "log/log.h"

namespace fdds = eprosima::fastdds::dds;

namespace {

constexpr const char* kPingTopic = "stork/bench_ping";
constexpr const char* kPongTopic = "stork/bench_pong";
std::atomic<bool> g_stop{false};

void OnSignal(int) { g_stop = true; }

// ---- statistics -----------------------------------------------------------------------------

struct Stats {
  double p50 = 0, p90 = 0, p99 = 0, max = 0;
  std::size_t n = 0, lost = 0;
};

Stats Summarise(std::vector<double> us, std::size_t lost) {
  Stats s;
  s.n = us.size();
  s.lost = lost;
  if (us.empty()) return s;
  std::sort(us.begin(), us.end());
  auto pct = [&](double p) {
    const std::size_t i = std::min(us.size() - 1, static_cast<std::size_t>(p * (us.size() - 1) + 0.5));
    return us[i];
  };
  s.p50 = pct(0.50);
  s.p90 = pct(0.90);
  s.p99 = pct(0.99);
  s.max = us.back();
  return s;
}

void SleepUntil(std::int64_t t_ns) {
  timespec ts{};
  ts.tv_sec = t_ns / 1'000'000'000LL;
  ts.tv_nsec = t_ns % 1'000'000'000LL;
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
  }
}

// ---- scheduling and per-thread accounting ---------------------------------------------------

/// Scheduling of one process of the benchmark, applied before any thread is created (Fast DDS's
/// threads inherit the policy and the affinity of the thread that creates them).
struct Scheduling {
  int cpu = -1;   ///< pin every thread of the process to this CPU (-1: no pinning)
  int fifo = 0;   ///< SCHED_FIFO priority (0: the default SCHED_OTHER)
};

void ApplyScheduling(const Scheduling& s) {
  if (s.cpu >= 0) {
    cpu_set_t set;
    CPU_ZERO(&set);
    CPU_SET(s.cpu, &set);
    if (sched_setaffinity(0, sizeof(set), &set) != 0) throw std::runtime_error("cannot pin to CPU " + std::to_string(s.cpu));
  }
  if (s.fifo > 0) {
    sched_param p{};
    p.sched_priority = s.fifo;
    if (sched_setscheduler(0, SCHED_FIFO, &p) != 0) {
      throw std::runtime_error("cannot set SCHED_FIFO " + std::to_string(s.fifo) + " (needs CAP_SYS_NICE)");
    }
  }
}

/// Scheduler figures of one thread from /proc (schedstat: on-CPU and run-queue time; status:
/// context switches). A voluntary switch is a sleep, so it counts the thread's wake-ups.
struct ThreadTimes {
  double run_ns = 0, runq_ns = 0, sleeps = 0, preempted = 0;
};

std::map<int, ThreadTimes> ReadThreads(pid_t pid) {
  std::map<int, ThreadTimes> out;
  const std::string dir = "/proc/" + std::to_string(pid) + "/task";
  DIR* d = opendir(dir.c_str());
  if (d == nullptr) return out;
  while (dirent* e = readdir(d)) {
    if (e->d_name[0] == '.') continue;
    const int tid = std::atoi(e->d_name);
    ThreadTimes t;
    std::ifstream ss(dir + "/" + e->d_name + "/schedstat");
    ss >> t.run_ns >> t.runq_ns;
    std::ifstream st(dir + "/" + e->d_name + "/status");
    std::string key;
    double v = 0;
    while (st >> key) {
      if (key == "voluntary_ctxt_switches:" && st >> v) t.sleeps = v;
      if (key == "nonvoluntary_ctxt_switches:" && st >> v) t.preempted = v;
    }
    out[tid] = t;
  }
  closedir(d);
  return out;
}

/// Per-thread deltas of the pinging and the echoing process over the measured blocks, to count
/// what one round trip costs in wake-ups and CPU time (--threads).
class ThreadAccount {
 public:
  void Begin(pid_t ping, pid_t echo) {
    pids_ = {ping, echo};
    before_ = {ReadThreads(ping), ReadThreads(echo)};
  }
  void End(int round_trips) {
    for (int p = 0; p < 2; ++p) {
      for (const auto& [tid, now] : ReadThreads(pids_[p])) {
        const auto it = before_[p].find(tid);
        if (it == before_[p].end()) continue;
        ThreadTimes& sum = total_[p][tid == pids_[p] ? 0 : tid];
        sum.run_ns += now.run_ns - it->second.run_ns;
        sum.runq_ns += now.runq_ns - it->second.runq_ns;
        sum.sleeps += now.sleeps - it->second.sleeps;
        sum.preempted += now.preempted - it->second.preempted;
      }
    }
    round_trips_ += round_trips;
  }
  /// One line per process and per thread that slept at least once per 20 round trips.
  void Print(const std::string& what) const {
    if (round_trips_ == 0) return;
    const double n = round_trips_;
    std::printf("  %s, per round trip (%d round trips):\n", what.c_str(), round_trips_);
    const char* role[2] = {"ping", "echo"};
    for (int p = 0; p < 2; ++p) {
      ThreadTimes all;
      for (const auto& [tid, t] : total_[p]) {
        all.run_ns += t.run_ns;
        all.sleeps += t.sleeps;
        all.preempted += t.preempted;
        all.runq_ns += t.runq_ns;
      }
      std::printf("    %s process: %6.1f us CPU, %4.2f sleeps, %4.2f preemptions, %5.1f us runnable-waiting\n",
                  role[p], all.run_ns / n / 1e3, all.sleeps / n, all.preempted / n, all.runq_ns / n / 1e3);
      for (const auto& [tid, t] : total_[p]) {
        if (t.sleeps / n < 0.05) continue;
        std::printf("      %-14s %6.1f us CPU, %4.2f sleeps, %4.2f preemptions, %5.1f us runnable-waiting\n",
                    tid == 0 ? "main thread" : ("thread " + std::to_string(tid)).c_str(), t.run_ns / n / 1e3,
                    t.sleeps / n, t.preempted / n, t.runq_ns / n / 1e3);
      }
    }
  }
  /// Sleeps (= wake-ups) per round trip over both processes.
  double WakeUps() const {
    double s = 0;
    for (const auto& m : total_) {
      for (const auto& [tid, t] : m) s += t.sleeps;
    }
    return round_trips_ > 0 ? s / round_trips_ : 0.0;
  }
  /// On-CPU time per round trip over both processes [us].
  double CpuUs() const {
    double s = 0;
    for (const auto& m : total_) {
      for (const auto& [tid, t] : m) s += t.run_ns;
    }
    return round_trips_ > 0 ? s / round_trips_ / 1e3 : 0.0;
  }

 private:
  std::array<pid_t, 2> pids_{};
  std::array<std::map<int, ThreadTimes>, 2> before_;
  std::array<std::map<int, ThreadTimes>, 2> total_;  // tid 0 = the process's main thread
  int round_trips_ = 0;
};

// ---- child processes ------------------------------------------------------------------------

Scheduling g_echo_sched;      // passed to every echo process
bool g_count_threads = false;  // --threads

pid_t SpawnSelf(std::vector<std::string> args) {
  args.insert(args.end(), {"--cpu-echo", std::to_string(g_echo_sched.cpu), "--fifo",
                           std::to_string(g_echo_sched.fifo)});
  std::vector<char*> argv;
  static std::string self = [] {
    char buf[4096];
    const ssize_t n = readlink("/proc/self/exe", buf, sizeof(buf) - 1);
    return n > 0 ? std::string(buf, static_cast<std::size_t>(n)) : std::string("bench_dds");
  }();
  argv.push_back(self.data());
  std::vector<std::string> copy = args;
  for (auto& a : copy) argv.push_back(a.data());
  argv.push_back(nullptr);
  const pid_t pid = fork();
  if (pid < 0) throw std::runtime_error("fork failed");
  if (pid == 0) {
    execv(self.c_str(), argv.data());
    _exit(127);
  }
  return pid;
}

void StopChild(pid_t pid) {
  kill(pid, SIGTERM);
  for (int i = 0; i < 50; ++i) {
    int status = 0;
    if (waitpid(pid, &status, WNOHANG) == pid) return;
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  kill(pid, SIGKILL);
  waitpid(pid, nullptr, 0);
}

// ---- raw UDP --------------------------------------------------------------------------------

int UdpSocket() {
  const int fd = socket(AF_INET, SOCK_DGRAM, 0);
  if (fd < 0) throw std::runtime_error("socket failed");
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  a.sin_port = 0;
  if (bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof(a)) != 0) throw std::runtime_error("bind failed");
  timeval tv{0, 200'000};
  setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof(tv));
  return fd;
}

int UdpEcho(int peer_port, std::size_t size) {
  const int fd = UdpSocket();
  sockaddr_in peer{};
  peer.sin_family = AF_INET;
  peer.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  peer.sin_port = htons(static_cast<std::uint16_t>(peer_port));
  std::vector<char> buf(size);
  sendto(fd, "hello", 5, 0, reinterpret_cast<sockaddr*>(&peer), sizeof(peer));
  while (!g_stop && getppid() != 1) {
    const ssize_t n = recv(fd, buf.data(), buf.size(), 0);
    if (n > 0) sendto(fd, buf.data(), static_cast<std::size_t>(n), 0, reinterpret_cast<sockaddr*>(&peer), sizeof(peer));
  }
  close(fd);
  return 0;
}

/// The pinging side of the raw UDP ping-pong; the echo is a child process.
class UdpPinger {
 public:
  explicit UdpPinger(std::size_t size) : out_(size, 'x'), in_(size) {
    fd_ = UdpSocket();
    sockaddr_in self{};
    socklen_t len = sizeof(self);
    getsockname(fd_, reinterpret_cast<sockaddr*>(&self), &len);
    child_ = SpawnSelf({"--role", "udp-echo", "--port", std::to_string(ntohs(self.sin_port)), "--size",
                        std::to_string(size)});
    socklen_t plen = sizeof(peer_);
    char hello[16];
    bool ok = false;
    for (int i = 0; i < 25 && !ok; ++i) {
      ok = recvfrom(fd_, hello, sizeof(hello), 0, reinterpret_cast<sockaddr*>(&peer_), &plen) == 5;
    }
    if (!ok) {
      StopChild(child_);
      close(fd_);
      throw std::runtime_error("UDP echo process did not start");
    }
  }
  ~UdpPinger() {
    StopChild(child_);
    close(fd_);
  }

  /// `n` round trips at 1 kHz; appends the RTTs [us] of the ones after `skip`.
  void Block(int n, int skip, std::vector<double>& rtt, std::size_t& lost) {
    if (g_count_threads) account_.Begin(getpid(), child_);
    std::int64_t next = stork::dds::SteadyNowNs();
    for (int i = 0; i < n && !g_stop; ++i, ++seq_) {
      next += 1'000'000;
      SleepUntil(next);
      std::memcpy(out_.data(), &seq_, sizeof(seq_));
      const std::int64_t t0 = stork::dds::SteadyNowNs();
      sendto(fd_, out_.data(), out_.size(), 0, reinterpret_cast<sockaddr*>(&peer_), sizeof(peer_));
      int got = -1;
      while (got != seq_) {
        if (recv(fd_, in_.data(), in_.size(), 0) <= 0) break;
        std::memcpy(&got, in_.data(), sizeof(got));
      }
      const std::int64_t t1 = stork::dds::SteadyNowNs();
      if (got != seq_) {
        ++lost;
      } else if (i >= skip) {
        rtt.push_back((t1 - t0) / 1e3);
      }
    }
    if (g_count_threads) account_.End(n);
  }
  const ThreadAccount& account() const { return account_; }
  void ResetAccount() { account_ = ThreadAccount(); }

 private:
  ThreadAccount account_;
  int fd_ = -1;
  pid_t child_ = -1;
  sockaddr_in peer_{};
  std::vector<char> out_, in_;
  int seq_ = 0;
};

// ---- DDS variants ---------------------------------------------------------------------------

/// One configuration of the latency levers. "stork" uses deploy/qos/stork_qos.xml unchanged.
struct Variant {
  std::string name;
  std::string reliability;   // RELIABLE | BEST_EFFORT
  std::string publish_mode;  // ASYNCHRONOUS | SYNCHRONOUS
  std::string data_sharing;  // OFF | AUTOMATIC
  bool waitset = true;       // false: data arrives through a listener (Fast DDS's thread), handed over
  bool fastdds_defaults = false;  // no profile at all: Fast DDS defaults (DATAWRITER/READER_QOS_DEFAULT)
  std::string extra_writer_qos;   // more writer <qos> XML (deadline, liveliness)
  std::string extra_reader_qos;   // more reader <qos> XML
  stork::dds::ReaderWake wake = stork::dds::ReaderWake::kWaitSet;  // how the reading thread sleeps
  // what the reader does with Fast DDS's delivery thread (readers created through dds::Reader; the
  // listener variants' raw readers always inherit)
  // (nullopt: the product's default, DefaultDeliveryThread())
  std::optional<stork::dds::DeliveryThread> delivery = stork::dds::DeliveryThread::kInherit;
};

// The deadline and liveliness settings of stork_realtime_stream_*, to measure their cost.
const std::string kDeadline5ms = "<deadline><period><sec>0</sec><nanosec>5000000</nanosec></period></deadline>";
const std::string kLivelinessW =
    "<liveliness><kind>AUTOMATIC</kind><lease_duration><sec>0</sec><nanosec>100000000</nanosec>"
    "</lease_duration><announcement_period><sec>0</sec><nanosec>25000000</nanosec>"
    "</announcement_period></liveliness>";
const std::string kLivelinessR =
    "<liveliness><kind>AUTOMATIC</kind><lease_duration><sec>0</sec><nanosec>100000000</nanosec>"
    "</lease_duration></liveliness>";

const std::vector<Variant>& LeverVariants() {
  static const std::vector<Variant> v = {
      {"defaults_listener", "", "", "", false, true, "", "", stork::dds::ReaderWake::kWaitSet},
      {"baseline", "RELIABLE", "ASYNCHRONOUS", "OFF", false, false, "", "", stork::dds::ReaderWake::kWaitSet},
      {"baseline+datasharing", "RELIABLE", "ASYNCHRONOUS", "AUTOMATIC", false, false, "", "", stork::dds::ReaderWake::kWaitSet},
      {"baseline+synchronous", "RELIABLE", "SYNCHRONOUS", "OFF", false, false, "", "", stork::dds::ReaderWake::kWaitSet},
      {"baseline+waitset", "RELIABLE", "ASYNCHRONOUS", "OFF", true, false, "", "", stork::dds::ReaderWake::kWaitSet},
      {"baseline+best_effort", "BEST_EFFORT", "ASYNCHRONOUS", "OFF", false, false, "", "", stork::dds::ReaderWake::kWaitSet},
      {"datasharing+synchronous+waitset", "RELIABLE", "SYNCHRONOUS", "AUTOMATIC", true, false, "", "", stork::dds::ReaderWake::kWaitSet},
      {"all_levers", "BEST_EFFORT", "SYNCHRONOUS", "AUTOMATIC", true, false, "", "", stork::dds::ReaderWake::kWaitSet},
      {"all_levers+condition_wake", "BEST_EFFORT", "SYNCHRONOUS", "AUTOMATIC", true, false, "", "", stork::dds::ReaderWake::kCondition},
      {"all_levers+newest_handoff", "BEST_EFFORT", "SYNCHRONOUS", "AUTOMATIC", true, false, "", "", stork::dds::ReaderWake::kNewestHandOff},
      {"all_levers+listener_handoff", "BEST_EFFORT", "SYNCHRONOUS", "AUTOMATIC", false, false, "", "", stork::dds::ReaderWake::kWaitSet},
      {"all_levers-datasharing", "BEST_EFFORT", "SYNCHRONOUS", "OFF", true, false, "", "", stork::dds::ReaderWake::kWaitSet},
      {"all_levers+deadline", "BEST_EFFORT", "SYNCHRONOUS", "AUTOMATIC", true, false, kDeadline5ms, kDeadline5ms, stork::dds::ReaderWake::kWaitSet},
      {"all_levers+liveliness", "BEST_EFFORT", "SYNCHRONOUS", "AUTOMATIC", true, false, kLivelinessW, kLivelinessR, stork::dds::ReaderWake::kWaitSet},
      {"stork_waitset_wake", "", "", "", true, false, "", "", stork::dds::ReaderWake::kWaitSet, std::nullopt},
      {"stork_condition_wake", "", "", "", true, false, "", "", stork::dds::ReaderWake::kCondition, std::nullopt},
      {"stork_batch_delivery", "", "", "", true, false, "", "", stork::dds::ReaderWake::kAuto,
       stork::dds::DeliveryThread::kNoWakeupPreemption},
      {"stork", "", "", "", true, false, "", "", stork::dds::ReaderWake::kAuto, std::nullopt},
  };
  return v;
}

const Variant& FindVariant(const std::string& name) {
  for (const auto& v : LeverVariants()) {
    if (v.name == name) return v;
  }
  throw std::invalid_argument("unknown variant " + name);
}

/// The lever study's profiles live here, not in stork_qos.xml: they exist only to be measured.
void LoadVariantProfiles(const Variant& v) {
  if (v.name.rfind("stork", 0) == 0 || v.fastdds_defaults) return;
  const std::string history = "<depth>1</depth>";
  const std::string xml =
      "<?xml version=\"1.0\" encoding=\"UTF-8\" ?>"
      "<dds xmlns=\"http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles\"><profiles>"
      "<data_writer profile_name=\"bench_" + v.name + "_writer\"><topic><historyQos><kind>KEEP_LAST</kind>" +
      history + "</historyQos></topic><qos><reliability><kind>" + v.reliability +
      "</kind></reliability><publishMode><kind>" + v.publish_mode +
      "</kind></publishMode><data_sharing><kind>" + v.data_sharing +
      "</kind></data_sharing>" + v.extra_writer_qos + "</qos></data_writer>"
      "<data_reader profile_name=\"bench_" + v.name + "_reader\"><topic><historyQos><kind>KEEP_LAST</kind>" +
      history + "</historyQos></topic><qos><reliability><kind>" + v.reliability +
      "</kind></reliability><data_sharing><kind>" + v.data_sharing +
      "</kind></data_sharing>" + v.extra_reader_qos + "</qos></data_reader></profiles></dds>";
  if (fdds::DomainParticipantFactory::get_instance()->load_XML_profiles_string(xml.c_str(), xml.size()) !=
      eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK) {
    throw std::runtime_error("bench profiles for " + v.name + " rejected");
  }
}

/// A typed endpoint pair (write one topic, read another) for one variant.
class Endpoint {
 public:
  /// One participant per process serves every endpoint (several participants in one process can
  /// deadlock on teardown in Fast DDS 2.9 intraprocess delivery).
  Endpoint(stork::dds::Participant& participant, const Variant& v, const std::string& out_topic,
           const std::string& in_topic)
      : variant_(v), participant_(&participant) {
    LoadVariantProfiles(v);
    if (v.name.rfind("stork", 0) == 0) {
      writer_ = std::make_unique<stork::dds::Writer<stork::msg::SensorData>>(*participant_, out_topic);
    } else if (v.fastdds_defaults) {
      // Fast DDS defaults for everything except reliability of the reader, which must match the
      // default RELIABLE writer for a fair round trip (the default reader is BEST_EFFORT).
      raw_writer_ = participant_->publisher()->create_datawriter(
          participant_->GetTopic<stork::msg::SensorData>(out_topic), fdds::DATAWRITER_QOS_DEFAULT);
    } else {
      writer_ = std::make_unique<stork::dds::Writer<stork::msg::SensorData>>(
          *participant_, out_topic, "bench_" + v.name + "_writer");
    }
    fdds::Topic* in = participant_->GetTopic<stork::msg::SensorData>(in_topic);
    if (v.waitset) {
      const bool stork = v.name.rfind("stork", 0) == 0;
      const std::optional<std::string> profile =
          stork ? std::nullopt : std::optional<std::string>("bench_" + v.name + "_reader");
      reader_ = std::make_unique<stork::dds::Reader<stork::msg::SensorData>>(*participant_, in_topic,
                                                                             profile, v.wake, v.delivery);
    } else if (v.fastdds_defaults) {
      fdds::DataReaderQos q = fdds::DATAREADER_QOS_DEFAULT;
      q.reliability().kind = fdds::RELIABLE_RELIABILITY_QOS;
      raw_reader_ = participant_->subscriber()->create_datareader(in, q, &listener_);
    } else {
      raw_reader_ = participant_->subscriber()->create_datareader_with_profile(
          in, "bench_" + v.name + "_reader", &listener_);
    }
    if ((writer_ == nullptr && raw_writer_ == nullptr) || (reader_ == nullptr && raw_reader_ == nullptr)) {
      throw std::runtime_error("cannot create bench endpoints for " + v.name);
    }
  }
  ~Endpoint() {
    if (raw_reader_ != nullptr) participant_->subscriber()->delete_datareader(raw_reader_);
    if (raw_writer_ != nullptr) participant_->publisher()->delete_datawriter(raw_writer_);
    reader_.reset();
    writer_.reset();
  }

  bool Write(stork::msg::SensorData& m) {
    if (writer_) return writer_->Write(m);
    m.header().sent_ns(stork::dds::SteadyNowNs());
    return raw_writer_->write(&m);
  }

  bool WaitTake(stork::msg::SensorData& m, std::chrono::nanoseconds timeout) {
    if (reader_) return reader_->WaitTake(m, timeout);
    return listener_.WaitTake(m, timeout);
  }

  /// Waits for both directions to be matched (publication and subscription).
  bool WaitMatched(std::chrono::milliseconds timeout) {
    const auto until = std::chrono::steady_clock::now() + timeout;
    for (;;) {
      fdds::PublicationMatchedStatus ps;
      fdds::SubscriptionMatchedStatus ss;
      (writer_ ? writer_->get() : raw_writer_)->get_publication_matched_status(ps);
      (reader_ ? reader_->get() : raw_reader_)->get_subscription_matched_status(ss);
      if (ps.current_count > 0 && ss.current_count > 0) return true;
      if (std::chrono::steady_clock::now() > until) return false;
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
  }

 private:
  /// Listener-driven reading: Fast DDS's thread takes the sample and hands it to the waiting
  /// thread through a condition variable (the classic listener design).
  class HandOff : public fdds::DataReaderListener {
   public:
    void on_data_available(fdds::DataReader* r) override {
      stork::msg::SensorData m;
      fdds::SampleInfo info;
      while (r->take_next_sample(&m, &info) == eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK) {
        if (!info.valid_data) continue;
        std::lock_guard<std::mutex> lock(mutex_);
        latest_ = m;
        have_ = true;
      }
      cv_.notify_one();
    }
    bool WaitTake(stork::msg::SensorData& m, std::chrono::nanoseconds timeout) {
      std::unique_lock<std::mutex> lock(mutex_);
      if (!cv_.wait_for(lock, timeout, [&] { return have_; })) return false;
      m = latest_;
      have_ = false;
      return true;
    }

   private:
    std::mutex mutex_;
    std::condition_variable cv_;
    stork::msg::SensorData latest_;
    bool have_ = false;
  };

  Variant variant_;
  stork::dds::Participant* participant_;
  std::unique_ptr<stork::dds::Writer<stork::msg::SensorData>> writer_;
  std::unique_ptr<stork::dds::Reader<stork::msg::SensorData>> reader_;
  fdds::DataWriter* raw_writer_ = nullptr;
  fdds::DataReader* raw_reader_ = nullptr;
  HandOff listener_;
};

std::unique_ptr<stork::dds::Participant> g_participant;

/// The process's one participant (released in main before exit).
stork::dds::Participant& ProcessParticipant() {
  if (!g_participant) {
    stork::dds::ParticipantOptions o;
    o.mode = stork::dds::Mode::kRealtime;
    g_participant = std::make_unique<stork::dds::Participant>(o);
  }
  return *g_participant;
}

int DdsEcho(const std::string& variant) {
  Endpoint ep(ProcessParticipant(), FindVariant(variant), std::string(kPongTopic) + "_" + variant,
              std::string(kPingTopic) + "_" + variant);
  stork::msg::SensorData m;
  std::uint64_t echoed = 0;
  while (!g_stop && getppid() != 1) {
    if (ep.WaitTake(m, std::chrono::milliseconds(200))) {
      ep.Write(m);
      ++echoed;
    }
  }
  rusage ru{};
  getrusage(RUSAGE_SELF, &ru);
  const double cpu_us = (ru.ru_utime.tv_sec + ru.ru_stime.tv_sec) * 1e6 + ru.ru_utime.tv_usec + ru.ru_stime.tv_usec;
  if (std::getenv("STORK_BENCH_CPU") != nullptr && echoed > 0) {
    std::fprintf(stderr, "echo %s: %llu messages, %.1f us CPU per message (whole process, incl. start-up), "
                 "%ld voluntary context switches per message\n", variant.c_str(),
                 static_cast<unsigned long long>(echoed), cpu_us / static_cast<double>(echoed),
                 ru.ru_nvcsw / static_cast<long>(echoed));
  }
  return 0;
}

/// The pinging side of the DDS ping-pong for one variant; the echo is a child process.
class DdsPinger {
 public:
  explicit DdsPinger(const std::string& variant)
      : child_(SpawnSelf({"--role", "dds-echo", "--variant", variant})) {
    try {
      ep_ = std::make_unique<Endpoint>(ProcessParticipant(), FindVariant(variant), std::string(kPingTopic) + "_" + variant,
                                       std::string(kPongTopic) + "_" + variant);
      if (!ep_->WaitMatched(std::chrono::milliseconds(10000))) throw std::runtime_error("echo did not match");
      std::this_thread::sleep_for(std::chrono::milliseconds(200));  // let both sides finish matching
    } catch (...) {
      ep_.reset();
      StopChild(child_);
      throw;
    }
    ping_.imu().orientation().w(1.0);
  }
  ~DdsPinger() {
    ep_.reset();
    StopChild(child_);
  }

  void Block(int n, int skip, std::vector<double>& rtt, std::size_t& lost) {
    if (g_count_threads) account_.Begin(getpid(), child_);
    std::int64_t next = stork::dds::SteadyNowNs();
    for (int i = 0; i < n && !g_stop; ++i, ++seq_) {
      next += 1'000'000;
      SleepUntil(next);
      ping_.header().tick(seq_);
      const std::int64_t t0 = stork::dds::SteadyNowNs();
      ep_->Write(ping_);
      bool got = false;
      while (ep_->WaitTake(pong_, std::chrono::milliseconds(50))) {
        if (pong_.header().tick() == seq_) {
          got = true;
          break;
        }
      }
      const std::int64_t t1 = stork::dds::SteadyNowNs();
      if (!got) {
        ++lost;
      } else if (i >= skip) {
        rtt.push_back((t1 - t0) / 1e3);
      }
    }
    if (g_count_threads) account_.End(n);
  }
  const ThreadAccount& account() const { return account_; }
  void ResetAccount() { account_ = ThreadAccount(); }

 private:
  ThreadAccount account_;
  pid_t child_;
  std::unique_ptr<Endpoint> ep_;
  stork::msg::SensorData ping_, pong_;
  std::uint64_t seq_ = 0;
};

/// UDP and every DDS variant in alternating blocks of 250 round trips, so all of them see the
/// same machine load (other processes share the 2 cores). Every variant has its own echo process
/// and topics; they all exist for the whole measurement. Returns UDP's stats and one per variant.
Stats Interleaved(UdpPinger& udp, const std::vector<std::string>& variants, int samples, int warmup,
                  std::vector<Stats>& dds_stats) {
  std::vector<std::unique_ptr<DdsPinger>> dds;
  for (const auto& v : variants) dds.push_back(std::make_unique<DdsPinger>(v));
  constexpr int kBlock = 250;
  std::vector<double> u;
  std::vector<std::vector<double>> d(variants.size());
  std::size_t ul = 0;
  std::vector<std::size_t> dl(variants.size(), 0);
  udp.Block(warmup, warmup, u, ul);
  for (std::size_t i = 0; i < dds.size(); ++i) dds[i]->Block(warmup, warmup, d[i], dl[i]);
  udp.ResetAccount();
  for (auto& p : dds) p->ResetAccount();
  for (int done = 0; done < samples && !g_stop; done += kBlock) {
    const int n = std::min(kBlock, samples - done);
    udp.Block(n + 5, 5, u, ul);  // the first few after a switch are discarded
    for (std::size_t i = 0; i < dds.size(); ++i) dds[i]->Block(n + 5, 5, d[i], dl[i]);
  }
  if (g_count_threads) {
    udp.account().Print("raw UDP");
    for (std::size_t i = 0; i < dds.size(); ++i) dds[i]->account().Print("Fast DDS, " + variants[i]);
  }
  dds_stats.clear();
  for (std::size_t i = 0; i < dds.size(); ++i) dds_stats.push_back(Summarise(std::move(d[i]), dl[i]));
  return Summarise(std::move(u), ul);
}

void Print(const std::string& what, const Stats& s) {
  std::printf("%-34s p50 %7.1f us  p90 %7.1f us  p99 %7.1f us  max %8.1f us  (n=%zu, lost %zu)\n",
              what.c_str(), s.p50, s.p90, s.p99, s.max, s.n, s.lost);
  std::fflush(stdout);
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"DDS vs raw UDP round-trip latency between two processes (SensorData-sized)"};
  std::string json, role = "ping", variant = "stork";
  int samples = 5000, warmup = 300, port = 0;
  std::size_t size = 0;
  bool levers = false;
  app.add_option("--json", json, "write the figures as one flat JSON object to FILE");
  app.add_option("--samples", samples, "round trips measured per configuration (1 kHz)")
      ->check(CLI::PositiveNumber);
  app.add_option("--warmup", warmup, "round trips discarded first")->check(CLI::NonNegativeNumber);
  app.add_flag("--levers", levers, "also measure each latency lever alone (docs/dds.md)");
  std::string only;
  app.add_option("--lever", only, "also measure only this lever variant");
  // Default: both processes (DDS and UDP alike) SCHED_FIFO 50 on the last CPU, as Stork's services
  // run under `deploy/stork up --rt auto` (docs/dds.md "Scheduling"); --normal: neither.
  Scheduling ping_sched{static_cast<int>(sysconf(_SC_NPROCESSORS_ONLN)) - 1, 50};
  bool normal = false;
  app.add_flag("--normal", normal, "SCHED_OTHER and no pinning for every process (overrides the below)");
  app.add_option("--cpu-ping", ping_sched.cpu, "pin the pinging process to this CPU (-1: not pinned)");
  g_echo_sched.cpu = ping_sched.cpu;
  app.add_option("--cpu-echo", g_echo_sched.cpu, "pin the echo processes to this CPU (-1: not pinned)");
  app.add_option("--fifo", ping_sched.fifo, "SCHED_FIFO priority of every process (0: SCHED_OTHER)")
      ->check(CLI::Range(0, 99));
  int fifo_echo = -1;
  app.add_option("--fifo-echo", fifo_echo, "SCHED_FIFO priority of the echo processes (default: --fifo)")
      ->check(CLI::Range(0, 99));
  app.add_flag("--threads", g_count_threads,
               "print CPU time, sleeps (wake-ups) and preemptions per round trip, per thread (/proc)");
  app.add_option("--role", role, "internal: ping | dds-echo | udp-echo")->group("");
  app.add_option("--variant", variant, "internal: DDS variant of an echo")->group("");
  app.add_option("--port", port, "internal: UDP port of the pinger")->group("");
  app.add_option("--size", size, "internal: UDP payload size")->group("");
  CLI11_PARSE(app, argc, argv);

  signal(SIGTERM, OnSignal);
  signal(SIGINT, OnSignal);
  stork::log::Init("bench_dds", "warn");
  if (normal) ping_sched = g_echo_sched = Scheduling{};
  if (role == "ping" && ping_sched.fifo > 0) {
    sched_param p{};
    p.sched_priority = ping_sched.fifo;
    if (sched_setscheduler(0, SCHED_FIFO, &p) != 0) {
      std::fprintf(stderr, "bench_dds: SCHED_FIFO not permitted here; every process runs SCHED_OTHER\n");
      ping_sched.fifo = 0;
      fifo_echo = 0;
    }
  }
  if (role == "ping") g_echo_sched.fifo = fifo_echo >= 0 ? fifo_echo : ping_sched.fifo;
  try {
    if (role != "ping") g_echo_sched.fifo = ping_sched.fifo;  // an echo gets its priority as --fifo
    ApplyScheduling(role == "ping" ? ping_sched : g_echo_sched);
    if (role == "udp-echo") return UdpEcho(port, size);
    if (role == "dds-echo") {
      const int rc = DdsEcho(variant);
      g_participant.reset();
      return rc;
    }

    stork::msg::SensorData probe;
    const std::size_t msg_size = stork::msg::SensorData::getCdrSerializedSize(probe) + 4;  // + encapsulation
    std::printf("round trip of a %zu-byte SensorData between two processes, %d samples at 1 kHz\n",
                msg_size, samples);
    std::printf("scheduling: ping %s, CPU %s; echo %s, CPU %s (the same for UDP and DDS)\n",
                ping_sched.fifo > 0 ? ("SCHED_FIFO " + std::to_string(ping_sched.fifo)).c_str() : "SCHED_OTHER",
                ping_sched.cpu >= 0 ? std::to_string(ping_sched.cpu).c_str() : "any",
                g_echo_sched.fifo > 0 ? ("SCHED_FIFO " + std::to_string(g_echo_sched.fifo)).c_str() : "SCHED_OTHER",
                g_echo_sched.cpu >= 0 ? std::to_string(g_echo_sched.cpu).c_str() : "any");
    UdpPinger udp_pinger(msg_size);
    std::vector<std::string> variants = {"stork"};
    for (const auto& v : LeverVariants()) {
      if (v.name != "stork" && (levers || v.name == only)) variants.push_back(v.name);
    }
    std::vector<Stats> all;
    const Stats udp = Interleaved(udp_pinger, variants, samples, warmup, all);
    const Stats& dds = all.front();
    Print("raw UDP loopback", udp);
    Print("Fast DDS, Stork realtime profile", dds);
    std::printf("ratio dds/udp p50: %.2f (target <= 2.5)\n", dds.p50 / udp.p50);

    std::map<std::string, double> figures = {
        {"dds_rtt_us_p50", dds.p50}, {"dds_rtt_us_p99", dds.p99}, {"udp_rtt_us_p50", udp.p50},
        {"udp_rtt_us_p99", udp.p99}, {"dds_udp_rtt_ratio_p50", dds.p50 / udp.p50},
        {"dds_rtt_sched_fifo_priority", ping_sched.fifo}, {"dds_rtt_same_cpu", ping_sched.cpu >= 0 && ping_sched.cpu == g_echo_sched.cpu ? 1.0 : 0.0}};
    for (std::size_t i = 1; i < variants.size(); ++i) {
      const Stats& vd = all[i];
      Print("Fast DDS, " + variants[i], vd);
      figures["dds_lever_" + variants[i] + "_rtt_us_p50"] = vd.p50;
      figures["dds_lever_" + variants[i] + "_rtt_us_p99"] = vd.p99;
    }
    if (!json.empty()) {
      std::ofstream f(json);
      f << "{";
      bool first = true;
      for (const auto& [k, val] : figures) {
        char buf[64];
        std::snprintf(buf, sizeof(buf), "%.2f", val);
        f << (first ? "" : ",") << "\n  \"" << k << "\": " << buf;
        first = false;
      }
      f << "\n}\n";
      if (!f) throw std::runtime_error("cannot write " + json);
    }
    g_participant.reset();
    return (dds.n > 0 && udp.n > 0) ? 0 : 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_dds: %s\n", e.what());
    return 1;
  }
}
