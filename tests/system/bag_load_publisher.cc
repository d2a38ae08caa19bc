// Load publisher for the recorder's "nothing lost" check (docs/bag.md "Load test"): writes all
// eight Stork topics at --rate (1 kHz) for --duration seconds, through stork_dds's Writer with the
// profile each real service uses in --mode (realtime by default: streams and monitors from RELIABLE
// KEEP_LAST 64 writers, reliable events and transient-local reports; docs/dds.md). The writers are grouped as
// the services own them, one child process per service (sim: SensorData, GroundTruth,
// DisturbanceReport; estimator: RobotState; planner: SwingPlan; wbc: JointCommand, WbcDiagnostics;
// disturb: Disturbance), each with its own participant, shared-memory segment and 1 kHz schedule
// from a common start time, as in the real system. The content of write k on a
// topic is derived from k and --seed (bag_load_content.h). Each write's DDS sample identity (writer
// GUID and sequence number, from WriteParams) is captured; at the end one line per topic reports
// what the writer wrote:
//
//   topic stork/sensor_data written 60000 first_seq 1 last_seq 60000 seq_jumps 0 failures 0
//         reliability best_effort guid 01.0f... acked 1 service sim
//
// plus the publisher's own timing (late ticks). Exit 0 if every write succeeded, 1 otherwise, 3 if
// the readers did not match, 2 on bad flags.

#include <poll.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <fstream>
#include <map>
#include <memory>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <CLI/CLI.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/rtps/common/WriteParams.h>

#include "bag_load_content.h"
#include "dds/clock.h"
#include "dds/participant.h"
#include "dds/writer.h"
#include "log/cli.h"
#include "log/log.h"

namespace {

using stork::bagload::kLoadTopics;
using stork::bagload::Stamp;

// Type-specific content: a few fields of each message follow k, the rest keeps its default.
void Fill(stork::msg::SensorData& m, std::uint64_t k) {
  for (int i = 0; i < 10; ++i) {
    m.joint_position()[i] = k * 1e-3 + i;
    m.joint_velocity()[i] = -static_cast<double>(k) * 1e-2 - i;
    m.joint_torque()[i] = 0.5 * i + (k % 7);
  }
  m.imu().orientation().w(1.0);
  m.imu().linear_acceleration().z(9.81);
  m.foot_wrench()[0].force().z(100.0 + (k % 1000));
}
void Fill(stork::msg::GroundTruth& m, std::uint64_t k) {
  m.base_position().z(0.9 + (k % 100) * 1e-4);
  m.base_orientation().w(1.0);
  for (int i = 0; i < 10; ++i) m.joint_position()[i] = k * 1e-3 + i;
  m.com_position().x(k * 1e-6);
  m.alive(true);
}
void Fill(stork::msg::RobotState& m, std::uint64_t k) {
  m.base_orientation().w(1.0);
  for (int i = 0; i < 10; ++i) m.joint_velocity()[i] = k * 1e-3 - i;
  m.foot_normal_force()[0] = 200.0 + (k % 50);
}
void Fill(stork::msg::SwingPlan& m, std::uint64_t k) {
  m.horizon(64);
  m.dt(0.01);
  for (int j = 0; j < 64; ++j) {
    m.swing_position()[j].z(0.05 + j * 1e-3 + (k % 10) * 1e-4);
    m.com_position()[j].x(k * 1e-6 + j * 1e-4);
  }
  m.iterations(static_cast<std::uint32_t>(k % 13));
}
void Fill(stork::msg::JointCommand& m, std::uint64_t k) {
  for (int i = 0; i < 10; ++i) m.torque()[i] = -static_cast<double>(k % 1000) - 0.5 * i;
}
void Fill(stork::msg::WbcDiagnostics& m, std::uint64_t k) {
  m.level_residual()[0] = k * 1e-9;
  m.solve_time_us(50.0 + (k % 17));
}
void Fill(stork::msg::Disturbance& m, std::uint64_t k) {
  m.id(static_cast<std::uint32_t>(k));
  m.kind(stork::msg::DISTURBANCE_BALL);
  m.ball_mass(2.0);
  m.ball_radius(0.1);
  m.ball_drop_height(0.5);
  m.push_body("torso");
}
void Fill(stork::msg::DisturbanceReport& m, std::uint64_t k) {
  m.id(static_cast<std::uint32_t>(k));
  m.state(stork::msg::DISTURBANCE_ACCEPTED);
  m.message("load sample " + std::to_string(k));
}

/// One topic's writer and the writer-side account of what it wrote.
class LoadTopic {
 public:
  virtual ~LoadTopic() = default;
  virtual bool Write(std::uint64_t seed, std::uint64_t k) = 0;
  virtual eprosima::fastdds::dds::DataWriter* dds() const = 0;
  virtual bool WaitMatched(int n, std::chrono::milliseconds t) const = 0;

  std::string Report() const {
    std::ostringstream line;
    const auto& qos = dds()->get_qos();
    line << "topic " << kLoadTopics[index_] << " written " << written_ << " first_seq " << first_
         << " last_seq " << last_ << " seq_jumps " << seq_jumps_ << " failures " << failures_
         << " reliability "
         << (qos.reliability().kind == eprosima::fastdds::dds::RELIABLE_RELIABILITY_QOS
                 ? "reliable"
                 : "best_effort")
         << " guid " << dds()->guid() << " acked " << (acked_ ? 1 : 0);
    return line.str();
  }
  std::uint64_t failures() const { return failures_ + seq_jumps_; }
  std::uint32_t index() const { return index_; }
  /// Reliable writers: waits up to `timeout_s` until every matched reader acknowledged every
  /// sample (best-effort writers: at once). Booked in the report as "acked".
  void WaitAcknowledged(int timeout_s) {
    acked_ = dds()->wait_for_acknowledgments(eprosima::fastrtps::Duration_t(timeout_s, 0)) ==
             eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK;
  }
  const char* topic() const { return kLoadTopics[index_]; }

 protected:
  explicit LoadTopic(std::uint32_t index) : index_(index) {}
  /// Books one write: its sequence number from the WriteParams the writer filled in.
  void Account(bool ok, const eprosima::fastrtps::rtps::WriteParams& params) {
    if (!ok) {
      ++failures_;
      return;
    }
    const auto seq =
        static_cast<std::uint64_t>(params.sample_identity().sequence_number().to64long());
    if (written_ == 0) {
      first_ = seq;
    } else if (seq != last_ + 1) {
      ++seq_jumps_;  // the writer skipped numbers: the check's seq -> k mapping would not hold
    }
    last_ = seq;
    ++written_;
  }
  std::uint32_t index_;

 private:
  std::uint64_t written_ = 0, first_ = 0, last_ = 0, seq_jumps_ = 0, failures_ = 0;
  bool acked_ = false;
};

template <typename Msg>
class TypedLoadTopic : public LoadTopic {
 public:
  TypedLoadTopic(stork::dds::Participant& p, std::uint32_t index) : LoadTopic(index), writer_(p) {
    if (std::string(stork::dds::MsgTraits<Msg>::kTopic) != kLoadTopics[index]) {
      throw std::logic_error("topic order of bag_load_content.h");
    }
  }
  bool Write(std::uint64_t seed, std::uint64_t k) override {
    Fill(msg_, k);
    msg_.header().tick(k);
    msg_.header().stamp_ns(Stamp(seed, index_, k));
    msg_.header().sent_ns(stork::dds::SteadyNowNs());
    eprosima::fastrtps::rtps::WriteParams params;
    const bool ok = writer_.get()->write(&msg_, params);
    Account(ok, params);
    return ok;
  }
  eprosima::fastdds::dds::DataWriter* dds() const override { return writer_.get(); }
  bool WaitMatched(int n, std::chrono::milliseconds t) const override {
    return writer_.WaitMatched(n, t);
  }

 private:
  stork::dds::Writer<Msg> writer_;
  Msg msg_;
};

/// One writing process of the real system (stork-sim, stork-estimator, ...): its topics.
struct ServiceSpec {
  const char* name;
  std::vector<std::uint32_t> topics;  // indices into kLoadTopics
  stork::dds::Memory memory;          // as the real process: stork-sim shares no memory (UDP only)
};
const std::vector<ServiceSpec>& Services() {
  using stork::dds::Memory;
  static const std::vector<ServiceSpec> s = {
      {"sim", {0, 1, 7}, Memory::kIsolated}, {"estimator", {2}, Memory::kShared},
      {"planner", {3}, Memory::kShared},     {"wbc", {4, 5}, Memory::kShared},
      {"disturb", {6}, Memory::kShared}};
  return s;
}

std::unique_ptr<LoadTopic> MakeTopic(stork::dds::Participant& p, std::uint32_t index) {
  switch (index) {
    case 0: return std::make_unique<TypedLoadTopic<stork::msg::SensorData>>(p, index);
    case 1: return std::make_unique<TypedLoadTopic<stork::msg::GroundTruth>>(p, index);
    case 2: return std::make_unique<TypedLoadTopic<stork::msg::RobotState>>(p, index);
    case 3: return std::make_unique<TypedLoadTopic<stork::msg::SwingPlan>>(p, index);
    case 4: return std::make_unique<TypedLoadTopic<stork::msg::JointCommand>>(p, index);
    case 5: return std::make_unique<TypedLoadTopic<stork::msg::WbcDiagnostics>>(p, index);
    case 6: return std::make_unique<TypedLoadTopic<stork::msg::Disturbance>>(p, index);
    default: return std::make_unique<TypedLoadTopic<stork::msg::DisturbanceReport>>(p, index);
  }
}

struct Options {
  double duration_s = 10.0;
  double rate = 1000.0;
  int readers = 1;
  std::string mode = "realtime";
  std::uint64_t seed = 1;
};

bool WriteAll(int fd, const std::string& text) {
  std::size_t done = 0;
  while (done < text.size()) {
    const ssize_t n = ::write(fd, text.data() + done, text.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return false;
    done += static_cast<std::size_t>(n);
  }
  return true;
}

/// A child process: one service's participant and writers. Reports "ready" on `up` once every
/// writer matched, reads the common start time (CLOCK_MONOTONIC ns) from `go`, writes its topics
/// at the rate on its own schedule, waits for acknowledgments, then sends its report lines on `up`.
int RunService(const ServiceSpec& spec, const Options& o, int up, int go) {
  stork::dds::ParticipantOptions po;
  po.mode = stork::dds::ParseMode(o.mode);
  po.process_name = std::string("bag_load_") + spec.name;
  po.memory = spec.memory;
  stork::dds::Participant participant(po);
  std::vector<std::unique_ptr<LoadTopic>> topics;
  for (std::uint32_t index : spec.topics) topics.push_back(MakeTopic(participant, index));
  for (auto& t : topics) {
    if (o.readers > 0 && !t->WaitMatched(o.readers, std::chrono::seconds(30))) {
      std::fprintf(stderr, "bag_load_publisher: %s: %d reader(s) did not match within 30 s\n",
                   t->topic(), o.readers);
      return 3;
    }
  }
  if (!WriteAll(up, "ready\n")) return 1;
  std::int64_t t0_ns = 0;
  if (::read(go, &t0_ns, sizeof t0_ns) != static_cast<ssize_t>(sizeof t0_ns)) return 1;

  const auto count = static_cast<std::uint64_t>(std::llround(o.duration_s * o.rate));
  const auto period_ns = static_cast<std::int64_t>(std::llround(1e9 / o.rate));
  std::uint64_t late_ticks = 0;  // ticks begun more than one period late
  std::int64_t max_late_ns = 0;
  for (std::uint64_t k = 0; k < count; ++k) {
    const std::int64_t due = t0_ns + static_cast<std::int64_t>(k) * period_ns;
    for (std::int64_t now = stork::dds::SteadyNowNs(); now < due; now = stork::dds::SteadyNowNs()) {
      const timespec ts{static_cast<time_t>(due / 1'000'000'000), static_cast<long>(due % 1'000'000'000)};
      ::clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr);
    }
    const std::int64_t late = stork::dds::SteadyNowNs() - due;  // a late service catches up
    if (late > period_ns) ++late_ticks;
    max_late_ns = std::max(max_late_ns, late);
    for (auto& t : topics) t->Write(o.seed, k);
  }
  // Reliable writers: every sample acknowledged by every matched reader (best-effort: no-op).
  for (auto& t : topics) t->WaitAcknowledged(10);
  std::ostringstream report;
  std::uint64_t failures = 0;
  for (auto& t : topics) {
    report << t->Report() << " service " << spec.name << "\n";
    failures += t->failures();
  }
  report << "service " << spec.name << " late_ticks " << late_ticks << " max_late_ms "
         << max_late_ns * 1e-6 << "\n";
  if (!WriteAll(up, report.str())) return 1;
  topics.clear();  // writers before their participant
  return failures == 0 ? 0 : 1;
}

/// Reads one line (up to '\n') from `fd` within `timeout_ms`; false on EOF, error or timeout.
bool ReadLine(int fd, std::string* line, int timeout_ms) {
  line->clear();
  for (;;) {
    pollfd p{fd, POLLIN, 0};
    if (::poll(&p, 1, timeout_ms) <= 0) return false;
    char c = 0;
    const ssize_t n = ::read(fd, &c, 1);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return false;
    if (c == '\n') return true;
    *line += c;
  }
}

int DoMain(int argc, char** argv) {
  CLI::App app{"bag_load_publisher: every Stork topic at a fixed rate with counter-derived content"};
  Options o;
  std::string report_path;
  app.add_option("--duration", o.duration_s, "seconds of publishing (default 10)")
      ->check(stork::cli::FiniteRange(0.001, 24 * 3600.0));
  app.add_option("--rate", o.rate, "writes per second on every topic (default 1000)")
      ->check(stork::cli::FiniteRange(1.0, 10000.0));
  app.add_option("--mode", o.mode, "QoS profiles of this timing mode (default realtime)")
      ->check(CLI::IsMember({"lockstep", "realtime"}));
  app.add_option("--wait-readers", o.readers, "start once every writer has N matched readers (default 1)")
      ->check(CLI::Range(0, 100));
  app.add_option("--seed", o.seed, "content seed (default 1)");
  app.add_option("--report", report_path, "also write the per-topic report to this file");
  if (const auto rc = stork::cli::Parse(app, argc, argv)) return *rc;
  stork::log::Init("bag_load_publisher", "warn");

  // One child process per service, forked before any DDS entity exists in this process; each
  // dies with its parent (PR_SET_PDEATHSIG), so stopping this process by PID stops them all.
  struct Child {
    pid_t pid = -1;
    int up = -1;  // child -> parent: "ready", then the report
    int go = -1;  // parent -> child: the start time
  };
  std::vector<Child> children;
  for (const ServiceSpec& spec : Services()) {
    int up[2], go[2];
    if (::pipe(up) != 0 || ::pipe(go) != 0) {
      std::perror("bag_load_publisher: pipe");
      return 1;
    }
    const pid_t pid = ::fork();
    if (pid < 0) {
      std::perror("bag_load_publisher: fork");
      return 1;
    }
    if (pid == 0) {
      ::prctl(PR_SET_PDEATHSIG, SIGTERM);
      ::close(up[0]);
      ::close(go[1]);
      for (const Child& c : children) {
        ::close(c.up);
        ::close(c.go);
      }
      int rc = 1;
      try {
        rc = RunService(spec, o, up[1], go[0]);
      } catch (const std::exception& e) {
        std::fprintf(stderr, "bag_load_publisher (%s): %s\n", spec.name, e.what());
      }
      std::fflush(stderr);
      std::_Exit(rc);
    }
    ::close(up[1]);
    ::close(go[0]);
    children.push_back(Child{pid, up[0], go[1]});
  }
  auto reap = [&](bool kill_first) {
    int worst = 0;
    for (Child& c : children) {
      if (c.pid <= 0) continue;
      if (kill_first) ::kill(c.pid, SIGTERM);
      int status = 0;
      ::waitpid(c.pid, &status, 0);
      const int rc = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
      worst = std::max(worst, rc);
      c.pid = -1;
    }
    return worst;
  };
  std::string line;
  for (std::size_t i = 0; i < children.size(); ++i) {
    if (!ReadLine(children[i].up, &line, 40'000) || line != "ready") {
      std::fprintf(stderr, "bag_load_publisher: the %s writers did not get ready\n", Services()[i].name);
      const int rc = reap(true);
      return rc == 3 ? 3 : 1;
    }
  }
  // Matching is symmetric only eventually: give the reader side a moment to match us back.
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  std::printf("publishing 8 topics from %zu processes at %.0f Hz for %.1f s (%s profiles)\n",
              children.size(), o.rate, o.duration_s, o.mode.c_str());
  std::fflush(stdout);
  const std::int64_t t0 = stork::dds::SteadyNowNs() + 20'000'000;
  for (Child& c : children) {
    if (::write(c.go, &t0, sizeof t0) != static_cast<ssize_t>(sizeof t0)) {
      std::perror("bag_load_publisher: start");
      reap(true);
      return 1;
    }
  }
  // Reports: each child's lines until it closes its pipe (bounded: duration + acknowledgments).
  std::map<std::uint32_t, std::string> topic_lines;
  std::vector<std::string> service_lines;
  const int timeout_ms = static_cast<int>(std::min(o.duration_s * 1000.0 + 60'000.0, 2e9));
  bool complete = true;
  for (std::size_t i = 0; i < children.size(); ++i) {
    std::size_t topics_seen = 0;
    while (ReadLine(children[i].up, &line, timeout_ms)) {
      if (line.rfind("topic ", 0) == 0) {
        for (std::uint32_t index = 0; index < kLoadTopics.size(); ++index) {
          if (line.rfind(std::string("topic ") + kLoadTopics[index] + " ", 0) == 0) {
            topic_lines[index] = line;
            ++topics_seen;
          }
        }
      } else if (line.rfind("service ", 0) == 0) {
        service_lines.push_back(line);
      }
    }
    complete = complete && topics_seen == Services()[i].topics.size();
  }
  const double elapsed = (stork::dds::SteadyNowNs() - t0) * 1e-9;
  const int rc = reap(false);

  std::ostringstream report;
  for (const auto& [index, l] : topic_lines) report << l << "\n";
  std::uint64_t late_ticks = 0;
  double max_late_ms = 0.0;
  for (const auto& l : service_lines) {
    report << l << "\n";
    std::istringstream in(l);
    std::string word, name, key;
    std::uint64_t late = 0;
    double max_ms = 0.0;
    in >> word >> name >> key >> late >> key >> max_ms;
    late_ticks += late;
    max_late_ms = std::max(max_late_ms, max_ms);
  }
  report << "ticks " << std::llround(o.duration_s * o.rate) << " elapsed_s " << elapsed
         << " late_ticks " << late_ticks << " max_late_ms " << max_late_ms << " seed " << o.seed
         << " mode " << o.mode << "\n";
  std::fputs(report.str().c_str(), stdout);
  std::fflush(stdout);
  if (!report_path.empty()) {
    std::ofstream f(report_path, std::ios::trunc);
    f << report.str();
    if (!f) {
      std::fprintf(stderr, "bag_load_publisher: cannot write %s\n", report_path.c_str());
      return 1;
    }
  }
  if (!complete) {
    std::fprintf(stderr, "bag_load_publisher: a service process did not report all its topics\n");
    return 1;
  }
  return rc;
}

}  // namespace

int main(int argc, char** argv) { return DoMain(argc, argv); }
