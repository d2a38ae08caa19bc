// Fault tests of the realtime balance stack (issue 6 "Faults", docs/realtime.md). Each case starts
// the whole stack the product's way, `deploy/stork up --mode realtime` (SCHED_FIFO and pinning
// where permitted, the supervisor), in its own DDS domain and run folder, lets the robot reach the
// one-foot stance, injects the fault, and reads the processes' logs and exit summaries:
//   - SIGKILL of stork-wbc: the simulator's safe mode (the feedforward hold) begins at most 20 ticks after the
//     last command and is reported; the supervisor restarts the WBC (logged), which resumes the
//     one-foot hold (WholeBodyController::Resume), and the recorded GroundTruth shows the robot
//     still on one foot 5 s later; the simulator survives the kill;
//   - SIGKILL of stork-planner: stork-wbc takes the wbc-only reference at most 20 ticks after the
//     newest plan, the robot stays up, and the restarted planner's plans are used again;
//   - SIGKILL of stork-estimator: stork-wbc writes no command on stale state (it reports the
//     silence) and the simulator's safe mode begins at most 20 ticks after the last command;
//   - late data: a bounded CPU hog on the services' CPU; the late ticks are counted, the robot stands;
//   - shared memory: data-sharing segments of a SIGKILLed process are removed by the next `up`.
// Ticks are the simulator's 1 ms control periods, so "20 ticks" is the issue's 20 ms, counted in
// the protocol rather than timed by this test. Every run is bounded (--duration) and stopped with
// `deploy/stork down` (by PID).

#include <pthread.h>
#include <sched.h>
#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <catch2/catch.hpp>

#include "process.h"

using namespace std::chrono_literals;
namespace fs = std::filesystem;
using stork::test::FirstNumber;

namespace {

std::string ReadFile(const std::string& path) {
  std::ifstream f(path);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

std::string Quote(const std::string& s) { return "'" + s + "'"; }

/// One `deploy/stork up --mode realtime` run in its own runs folder and DDS domain.
class UpRun {
 public:
  UpRun(const std::string& name, int domain, double duration, const std::string& extra = "")
      : runs_(stork::test::TestLogDir() + "/faults_" + name), domain_(domain) {
    fs::remove_all(runs_);
    fs::create_directories(runs_);
    const std::string cmd = Env() + " " + Quote(std::string(STORK_SOURCE_DIR) + "/deploy/stork") +
                            " up --mode realtime --scheme tpmpc --estimator kf --duration " +
                            std::to_string(duration) + " " + extra + " > " + Quote(runs_ + "/up.out") +
                            " 2>&1";
    up_rc_ = std::system(cmd.c_str());
    run_ = fs::canonical(runs_ + "/current").string();
  }
  ~UpRun() { Down(); }

  void Down() {
    if (down_) return;
    down_ = true;
    const std::string cmd = Env() + " " + Quote(std::string(STORK_SOURCE_DIR) + "/deploy/stork") +
                            " down >> " + Quote(runs_ + "/up.out") + " 2>&1";
    [[maybe_unused]] const int rc = std::system(cmd.c_str());
  }

  int up_rc() const { return up_rc_; }
  const std::string& RunDir() const { return run_; }
  std::string Log(const std::string& name) const { return ReadFile(run_ + "/" + name + ".log"); }
  std::string UpOutput() const { return ReadFile(runs_ + "/up.out"); }
  pid_t Pid(const std::string& name) const {
    return static_cast<pid_t>(std::atol(ReadFile(run_ + "/" + name + ".pid").c_str()));
  }

  /// Waits until `name`'s log contains `text` (after `from` characters); false on timeout.
  bool WaitFor(const std::string& name, const std::string& text, std::chrono::seconds timeout,
               std::size_t from = 0) const {
    const auto until = std::chrono::steady_clock::now() + timeout;
    while (std::chrono::steady_clock::now() < until) {
      const std::string log = Log(name);
      if (log.size() > from && log.find(text, from) != std::string::npos) return true;
      std::this_thread::sleep_for(50ms);
    }
    return false;
  }

  /// Waits for the simulator's exit summary; its text (empty on timeout).
  std::string WaitSimSummary(std::chrono::seconds timeout) const {
    if (!WaitFor("stork-sim", "  exit  ", timeout)) return {};
    return Log("stork-sim");
  }

  std::string AllLogs() const {
    std::string s = "up:\n" + UpOutput();
    for (const char* n : {"stork-sim", "stork-wbc", "stork-planner", "stork-estimator", "supervisor"}) {
      const std::string l = Log(n);
      s += std::string("\n== ") + n + ":\n" + (l.size() > 6000 ? l.substr(l.size() - 6000) : l);
    }
    return s;
  }

 private:
  std::string Env() const {
    const fs::path bin = fs::path(STORK_SIM_EXE).parent_path();
    return "STORK_BUILD_DIR=" + Quote(bin.parent_path().string()) + " STORK_RUNS_DIR=" + Quote(runs_) +
           " STORK_DOMAIN_ID=" + std::to_string(domain_);
  }

  std::string runs_, run_;
  int domain_;
  int up_rc_ = -1;
  bool down_ = false;
};

/// Starts the run and waits for the one-foot hold plus `settle`; REQUIREs that it was reached.
void ReachOneFoot(const UpRun& run, std::chrono::milliseconds settle) {
  INFO(run.AllLogs());
  REQUIRE(run.up_rc() == 0);
  REQUIRE(run.WaitFor("stork-wbc", "-> one_foot", 60s));
  std::this_thread::sleep_for(settle);
}

/// Runs a fault case is tried in: the fault's behaviour is judged on a run in which the robot was
/// up when the fault came, where the machine allows.
constexpr int kAttempts = 3;

/// Whether to start another run because the simulator's survival verdict failed before the fault
/// (its "tick T: survival verdict failed: ...; ..., in the last 500 ticks M" line is in the log
/// now, before the fault) while the machine was stalling the controllers (M > 0 stale command
/// ticks just before the failure): such a run says nothing about the fault. This VM's host stalls
/// the services' vCPU for up to ~50 ms, and stalls in the lift (t ~1.8-3 s, the CoM over the stance
/// sole's inner edge) can let the robot down (docs/realtime.md "The realtime stance test and the
/// machine's stalls"); the realtime stance test (test_stack) judges that. A verdict that failed
/// with every command on time, or in the last attempt, is printed and the case goes on: its own
/// checks (SimAlive: standing at the end) judge the run as before.
bool FailedBeforeFaultInStall(UpRun& run, const std::string& what, int attempt) {
  const std::string sim = run.Log("stork-sim");
  const std::optional<std::string> line = stork::test::VerdictFailureLine(sim);
  if (!line) return false;
  const std::optional<long> recent = stork::test::StaleTicksBeforeFailure(sim);
  const bool again = recent && *recent > 0 && attempt < kAttempts;
  std::printf("summary: %s, attempt %d of %d: before the fault: %s%s\n", what.c_str(), attempt, kAttempts,
              line->c_str(), again ? "; another run" : "");
  std::fflush(stdout);
  if (again) run.Down();
  return again;
}

/// A run on one foot for the fault `what`: starts `up` (after `before`, e.g. a recorder, each
/// attempt), waits for the one-foot hold plus `settle`, and tries again when the survival verdict
/// failed before the fault during a stall (FailedBeforeFaultInStall).
std::unique_ptr<UpRun> StartOnOneFoot(const std::string& name, int domain, double duration,
                                      std::chrono::milliseconds settle, const std::string& what,
                                      const std::function<void()>& before = {}) {
  std::unique_ptr<UpRun> run;
  for (int attempt = 1;; ++attempt) {
    run.reset();
    if (before) before();
    run = std::make_unique<UpRun>(name, domain, duration);
    ReachOneFoot(*run, settle);
    if (!FailedBeforeFaultInStall(*run, what, attempt)) return run;
  }
}

/// The robot stands at the end of the run (torso upright, CoM high: the simulator's final-state
/// line). The verdict's first failure is not used: the lift currently trips `swing_touchdown`
/// in some runs before any fault (docs/realtime.md), which says nothing about the fault.
bool SimAlive(const std::string& summary) {
  return summary.find(" standing\n") != std::string::npos;
}

std::set<std::string> DataSharingSegments() {
  std::set<std::string> s;
  for (const auto& e : fs::directory_iterator("/dev/shm")) {
    const std::string n = e.path().filename().string();
    if (n.rfind("fast_datasharing_", 0) == 0) s.insert(e.path().string());
  }
  return s;
}

}  // namespace


// A restart is usually 0.35-0.75 s (the supervisor's fresh DDS participant id, docs/realtime.md
// "Restart time"), sometimes 2.2-2.3 s (it matches only after the dead participant's lease ran out).
// Until session 6 the simulator's safe mode was a PD hold without gravity compensation, and one
// such slow restart ended in a fall, so this case was [!mayfail]; the feedforward hold keeps the
// robot on one foot through 15 s in the in-process loop (`stork-loop --duration 20.5
// --command-gap 4.5:15000`), and
// 9 of 9 runs of this case passed (one with a 2.3 s restart).
TEST_CASE("SIGKILL of stork-wbc: the simulator's safe mode within 20 ticks, the supervisor restarts "
          "the WBC, which resumes the one-foot hold: the robot is still on one foot 5 s later",
          "[system][faults]") {
  const int domain = stork::test::TestDomainId(0);
  // The simulator's GroundTruth, recorded from before `up` (stork-bag, that topic only): the
  // robot's state after the restart is read from it, not from the controller's own view.
  const std::string gt_prefix = stork::test::TestLogDir() + "/faults_wbc_ground_truth";
  const std::string bag = gt_prefix + ".mcap";
  std::unique_ptr<stork::test::ChildProcess> recorder_process;
  const auto start_recorder = [&] {
    recorder_process.reset();
    std::remove(bag.c_str());
    recorder_process = std::make_unique<stork::test::ChildProcess>(
        STORK_BAG_EXE, std::vector<std::string>{"record", "-o", bag, "--topics", "stork/ground_truth"},
        std::map<std::string, std::string>{{"STORK_DOMAIN_ID", std::to_string(domain)}}, gt_prefix + "_bag");
  };
  const std::unique_ptr<UpRun> run_process =
      StartOnOneFoot("wbc", domain, 16.0, 1500ms, "wbc kill", start_recorder);
  UpRun& run = *run_process;
  stork::test::ChildProcess& recorder = *recorder_process;
  const std::size_t sim_log_before = run.Log("stork-sim").size();
  const pid_t wbc = run.Pid("stork-wbc");
  REQUIRE(wbc > 0);
  REQUIRE(kill(wbc, SIGKILL) == 0);
  const bool restarted = run.WaitFor("supervisor", "stork-wbc (pid " + std::to_string(wbc) + ") is gone", 10s);
  const std::string summary = run.WaitSimSummary(60s);
  run.Down();
  const int bag_rc = recorder.Stop();
  INFO(run.AllLogs());
  INFO("recorder: " << recorder.Stdout() << recorder.Stderr().substr(0, 2000));
  REQUIRE(!summary.empty());
  CHECK(restarted);
  const std::string after = summary.substr(sim_log_before);
  // The simulator lived through it (it prints its exit code 0; a Fast DDS exception in one of its
  // threads would end it with "terminate called ...", docs/realtime.md).
  CHECK(summary.find("  exit                  0") != std::string::npos);
  CHECK(summary.find("terminate called") == std::string::npos);
  // The safe mode began after the kill, at most 20 ticks after the last applied command.
  const auto lag = FirstNumber(after, R"(safe mode at tick \d+ \([^)]*\): last command of tick \d+ \((\d+) ticks ago)");
  REQUIRE(lag);
  CHECK(*lag <= 20);
  CHECK(after.find("PD hold of the current joint angles + the last command's torques") != std::string::npos);
  // The restarted WBC's commands were applied again, and it resumed in the hold.
  const auto resumed_tick = FirstNumber(after, R"(safe mode ended at tick (\d+))");
  REQUIRE(resumed_tick);
  const std::string wbc_log = run.Log("stork-wbc");
  const std::size_t restart_at = wbc_log.find("restarted by the supervisor");
  REQUIRE(restart_at != std::string::npos);
  // ... with a fresh DDS participant id (the supervisor's, 61-90; docs/realtime.md "Restart time").
  CHECK(wbc_log.find("DDS participant id 8", restart_at) != std::string::npos);
  CHECK(wbc_log.find("start in the one-foot hold (resumed)", restart_at) != std::string::npos);
  CHECK(wbc_log.find("phase double_support -> shift_com", restart_at) == std::string::npos);
  const auto detected = FirstNumber(summary, R"(detected at most (\d+) ticks)");
  REQUIRE(detected);
  CHECK(*detected <= 20);

  // GroundTruth after the restart: every tick from the resumed command to the end of the run the
  // swing (right, wbc.yaml's stance is left) sole carries no load and its foot frame (0.05 m above
  // the sole) stays above 0.07 m, the torso stays upright; and the run goes on >= 5 s after it.
  REQUIRE(bag_rc == 0);
  const std::string csv_dir = gt_prefix + "_csv";
  fs::remove_all(csv_dir);
  const std::string export_cmd = Quote(STORK_BAG_EXE) + " export " + Quote(bag) + " -o " + Quote(csv_dir) +
                                 " > " + Quote(gt_prefix + "_export.out") + " 2>&1";
  REQUIRE(std::system(export_cmd.c_str()) == 0);
  const std::string csv = csv_dir + "/stork_ground_truth.csv";
  INFO("csv " << csv);
  const std::vector<double> tick = stork::test::CsvColumn(csv, "header.tick");
  const std::vector<double> swing_z = stork::test::CsvColumn(csv, "foot_position[1].z");
  const std::vector<double> swing_force = stork::test::CsvColumn(csv, "foot_normal_force[1]");
  const std::vector<double> tilt = stork::test::CsvColumn(csv, "torso_tilt");
  REQUIRE(!tick.empty());
  REQUIRE(swing_z.size() == tick.size());
  REQUIRE(swing_force.size() == tick.size());
  REQUIRE(tilt.size() == tick.size());
  std::size_t n = 0;
  double min_z = 1e9, max_force = 0.0, max_tilt = 0.0, last_tick = 0.0;
  for (std::size_t i = 0; i < tick.size(); ++i) {
    if (tick[i] < *resumed_tick) continue;
    ++n;
    min_z = std::min(min_z, swing_z[i]);
    max_force = std::max(max_force, swing_force[i]);
    max_tilt = std::max(max_tilt, tilt[i]);
    last_tick = std::max(last_tick, tick[i]);
  }
  INFO("after the resume at tick " << *resumed_tick << ": " << n << " samples to tick " << last_tick
                                   << "; swing foot z >= " << min_z << " m, swing normal force <= "
                                   << max_force << " N, torso tilt <= " << max_tilt << " rad");
  CHECK(last_tick - *resumed_tick >= 5000.0);
  CHECK(static_cast<double>(n) >= 0.9 * (last_tick - *resumed_tick));  // recorded throughout
  CHECK(min_z > 0.07);
  CHECK(max_force < 20.0);
  CHECK(max_tilt < 0.5);
  CHECK(SimAlive(summary));
  std::printf("summary: wbc kill: safe mode %g ticks after the last command; resumed at tick %g in the hold; "
              "%.1f s later swing foot z >= %.3f m, swing load <= %.1f N, torso tilt <= %.3f rad; %s\n",
              *lag, *resumed_tick, 1e-3 * (last_tick - *resumed_tick), min_z, max_force, max_tilt,
              SimAlive(summary) ? "robot up at the end" : "robot down at the end");
}

TEST_CASE("SIGKILL of stork-planner: stork-wbc takes the wbc-only reference within 20 ticks, the "
          "robot stays up, the restarted planner is used again", "[system][faults]") {
  const std::unique_ptr<UpRun> run_process =
      StartOnOneFoot("planner", stork::test::TestDomainId(1), 14.0, 1500ms, "planner kill");
  UpRun& run = *run_process;
  const pid_t planner = run.Pid("stork-planner");
  REQUIRE(planner > 0);
  const std::size_t wbc_before = run.Log("stork-wbc").size();
  REQUIRE(kill(planner, SIGKILL) == 0);
  const bool back = run.WaitFor("stork-wbc", "planner back", 30s, wbc_before);
  const std::string summary = run.WaitSimSummary(60s);
  run.Down();
  INFO(run.AllLogs());
  REQUIRE(!summary.empty());
  const std::string wbc_log = run.Log("stork-wbc").substr(wbc_before);
  const auto age = FirstNumber(wbc_log, R"(\((\d+) ticks old\): planner lost)");
  REQUIRE(age);
  CHECK(*age <= 20);
  CHECK(back);
  CHECK(run.Log("supervisor").find("stork-planner (pid " + std::to_string(planner) + ") is gone") !=
        std::string::npos);
  CHECK(SimAlive(summary));
  const auto lost_ticks = FirstNumber(run.Log("stork-wbc"), R"(planner lost\s+\d+ episodes, (\d+) ticks)");
  REQUIRE(lost_ticks);
  CHECK(*lost_ticks > 0);
  std::printf("summary: planner kill: wbc-only reference %g ticks after the newest plan, for %g ticks; robot %s\n",
              *age, *lost_ticks, SimAlive(summary) ? "up" : "down");
}

TEST_CASE("SIGKILL of stork-estimator: stork-wbc stops commanding, the simulator's safe mode "
          "within 20 ticks", "[system][faults]") {
  const std::unique_ptr<UpRun> run_process =
      StartOnOneFoot("estimator", stork::test::TestDomainId(0), 12.0, 1500ms, "estimator kill");
  UpRun& run = *run_process;
  const pid_t est = run.Pid("stork-estimator");
  REQUIRE(est > 0);
  const std::size_t sim_before = run.Log("stork-sim").size();
  const std::size_t wbc_before = run.Log("stork-wbc").size();
  REQUIRE(kill(est, SIGKILL) == 0);
  const bool silent = run.WaitFor("stork-wbc", "no RobotState for more than", 10s, wbc_before);
  const std::string summary = run.WaitSimSummary(60s);
  run.Down();
  INFO(run.AllLogs());
  REQUIRE(!summary.empty());
  CHECK(silent);
  const std::string after = summary.substr(sim_before);
  const auto lag = FirstNumber(after, R"(safe mode at tick \d+ \([^)]*\): last command of tick \d+ \((\d+) ticks ago)");
  REQUIRE(lag);
  CHECK(*lag <= 20);
  // The WBC wrote nothing while the state stream was silent: its last state tick before the
  // silence is the simulator's last command tick before the safe mode (no command on old data).
  const auto last_state = FirstNumber(run.Log("stork-wbc").substr(wbc_before), R"(no RobotState for more than \d+ ms after tick (\d+))");
  const auto last_cmd = FirstNumber(after, R"(safe mode at tick \d+ \([^)]*\): last command of tick (\d+))");
  REQUIRE(last_state);
  REQUIRE(last_cmd);
  CHECK(*last_cmd <= *last_state);
  CHECK(run.Log("supervisor").find("stork-estimator (pid " + std::to_string(est) + ") is gone") !=
        std::string::npos);
  std::printf("summary: estimator kill: safe mode %g ticks after the last command (last state tick %g)\n", *lag,
              *last_state);
}

TEST_CASE("late data: a bounded CPU hog beside the services - late ticks counted and the robot stands",
          "[system][faults]") {
  const std::unique_ptr<UpRun> run_process =
      StartOnOneFoot("hog", stork::test::TestDomainId(1), 14.0, 500ms, "cpu hog");
  UpRun& run = *run_process;
  // The hog: one thread on CPU 0 (the services' CPU when pinned), SCHED_FIFO 75 (above the
  // estimator and planner, below the WBC and the simulator) if permitted, in bursts of 2 ms busy /
  // 8 ms idle, for 6 s; plus one normal-priority thread spinning on every CPU for the same time.
  std::atomic<bool> stop{false};
  std::atomic<long> bursts{0};
  std::thread fifo_hog([&] {
    cpu_set_t set;
    CPU_ZERO(&set);
    CPU_SET(0, &set);
    pthread_setaffinity_np(pthread_self(), sizeof set, &set);
    sched_param p{};
    p.sched_priority = 75;
    const bool fifo = pthread_setschedparam(pthread_self(), SCHED_FIFO, &p) == 0;
    std::printf("hog: %s\n", fifo ? "SCHED_FIFO 75 on CPU 0" : "normal priority on CPU 0 (FIFO refused)");
    const auto end = std::chrono::steady_clock::now() + 6s;
    while (!stop && std::chrono::steady_clock::now() < end) {
      const auto busy_until = std::chrono::steady_clock::now() + 2ms;
      while (std::chrono::steady_clock::now() < busy_until) {
      }
      ++bursts;
      std::this_thread::sleep_for(8ms);
    }
  });
  std::vector<std::thread> spinners;
  for (unsigned c = 0; c < std::max(1u, std::thread::hardware_concurrency()); ++c) {
    spinners.emplace_back([&] {
      const auto end = std::chrono::steady_clock::now() + 6s;
      volatile double x = 1.0;
      while (!stop && std::chrono::steady_clock::now() < end) x = x * 1.0000001 + 1e-9;
    });
  }
  fifo_hog.join();
  for (auto& t : spinners) t.join();
  const std::string summary = run.WaitSimSummary(60s);
  run.Down();
  INFO(run.AllLogs());
  REQUIRE(!summary.empty());
  const auto stale = FirstNumber(summary, R"(stale command ticks\s+(\d+))");
  const auto overruns = FirstNumber(summary, R"(overruns\s+(\d+))");
  const auto ticks = FirstNumber(summary, R"(ticks\s+(\d+) \()");
  REQUIRE(stale);
  REQUIRE(overruns);
  REQUIRE(ticks);
  CHECK(SimAlive(summary));
  // Each 2 ms burst can delay the pipeline by about its length: a bound on the late ticks it can
  // cause (with the machine's own background), far below a broken pipeline's (every tick).
  CHECK(*stale <= 5.0 * static_cast<double>(bursts.load()) + 0.02 * *ticks);
  std::printf("summary: cpu hog: %ld bursts; stale command ticks %g, simulator overruns %g of %g ticks; robot %s\n",
              bursts.load(), *stale, *overruns, *ticks, SimAlive(summary) ? "up" : "down");
}

TEST_CASE("data-sharing segments of a SIGKILLed process are removed by the next up",
          "[system][faults]") {
  const int domain = stork::test::TestDomainId(0);
  const std::set<std::string> before = DataSharingSegments();
  std::set<std::string> leftover;
  {
    stork::test::ChildProcess est(STORK_ESTIMATOR_EXE, {"--mode", "realtime", "--log-level", "warn"},
                                  {{"STORK_DOMAIN_ID", std::to_string(domain)}},
                                  stork::test::TestLogDir() + "/faults_shm_estimator");
    // Its RobotState writer creates a data-sharing segment at start-up.
    // Only the segments this process maps (other processes on the machine may make their own).
    const auto until = std::chrono::steady_clock::now() + 30s;
    const std::regex seg(R"((/dev/shm/fast_datasharing_\S+))");
    while (std::chrono::steady_clock::now() < until) {
      const std::string maps = ReadFile("/proc/" + std::to_string(est.pid()) + "/maps");
      for (auto it = std::sregex_iterator(maps.begin(), maps.end(), seg); it != std::sregex_iterator(); ++it) {
        if (!before.count((*it)[1].str())) leftover.insert((*it)[1].str());
      }
      if (!leftover.empty()) break;
      std::this_thread::sleep_for(100ms);
    }
    REQUIRE(!leftover.empty());
    std::this_thread::sleep_for(300ms);
    REQUIRE(kill(est.pid(), SIGKILL) == 0);
    REQUIRE(est.WaitExit(5000ms));
  }
  for (const auto& s : leftover) {
    INFO(s);
    CHECK(fs::exists(s));  // SIGKILL left it (nothing unlinks it)
  }
  std::this_thread::sleep_for(6s);  // up removes only segments older than 5 s
  UpRun run("shm", domain, 1.0);
  INFO(run.UpOutput());
  CHECK(run.up_rc() == 0);
  for (const auto& s : leftover) {
    INFO(s);
    CHECK_FALSE(fs::exists(s));
  }
}

TEST_CASE("lockstep up --record: the recorder runs on the simulator's CPU and records every sample "
          "of every topic",
          "[system][faults]") {
  // In lockstep the services run back to back on their CPU; a recorder below them there starved,
  // its writers blocked on its acknowledgements and a demo run hung (docs/dds.md "Transports and a
  // starved recorder"). `up` puts it on the simulator's CPU in lockstep.
  const int domain = stork::test::TestDomainId(1);
  UpRun run("lockstep_record", domain, 3.0, "--mode lockstep --record");
  INFO(run.AllLogs());
  REQUIRE(run.up_rc() == 0);
  const std::string summary = run.WaitSimSummary(120s);
  REQUIRE(!summary.empty());
  CHECK(summary.find("command timeouts      0") != std::string::npos);
  if (stork::test::RealtimePermitted()) {
    const auto cpu = [&](const std::string& name) {
      std::smatch m;
      const std::string cmd = ReadFile(run.RunDir() + "/" + name + ".cmd");
      return std::regex_search(cmd, m, std::regex(R"(taskset -c (\S+))")) ? m[1].str() : std::string("?");
    };
    CHECK(cpu("stork-bag") == cpu("stork-sim"));
    CHECK(cpu("stork-bag") != cpu("stork-wbc"));
  }
  run.Down();  // the recorder prints its per-topic counts when it stops
  const std::string bag = run.Log("stork-bag");
  INFO(bag);
  // "topic  received  sent  lost  writers" rows: every per-tick topic complete (3001 ticks).
  const std::regex row(R"((stork/\w+)\s+(\d+)\s+(\d+)\s+(\d+)\s+\d+)");
  int per_tick = 0;
  for (auto it = std::sregex_iterator(bag.begin(), bag.end(), row); it != std::sregex_iterator(); ++it) {
    const std::string topic = (*it)[1].str();
    INFO(topic);
    CHECK((*it)[2].str() == (*it)[3].str());
    CHECK((*it)[4].str() == "0");
    if (topic != "stork/disturbance" && topic != "stork/disturbance_report") {
      ++per_tick;
      CHECK((*it)[2].str() == "3001");
    }
  }
  CHECK(per_tick == 6);
}
