// System tests of the balance stack (docs/stack.md): stork-estimator, stork-planner, stork-wbc and
// stork-sim as four processes over DDS.
//   - lockstep: a 5 s ball-impact scenario gives a JointCommand stream identical (bitwise) to the
//     in-process loop's for the same scenario and configs (issue 4, item 3);
//   - realtime: 20 s with all processes under the realtime scheduling of `deploy/stork up`, a 2 kg
//     frontal ball at 8 s; the simulator's count of ticks whose applied command is more than 2
//     ticks old stays under 3 %, the robot stands, the latency distribution is printed;
//   - realtime stance: both schemes, 35 s each, on one foot within 5 s and a 30 s hold with the
//     true CoM within 5 mm of the WBC's target, from GroundTruth (issue 4, item 1).
// Each test uses its own DDS domain, bounds its run time and stops what it started by PID.

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <map>
#include <memory>
#include <optional>
#include <regex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <catch2/catch.hpp>

#include "dds/participant.h"
#include "dds/reader.h"
#include "dds/writer.h"
#include "dds/conversions.h"
#include "in_process_loop.h"
#include "stand_reference.h"
#include "planner_conversions.h"
#include "wbc_conversions.h"
#include "process.h"
#include "wbc_config.h"

using namespace std::chrono_literals;
using stork::test::ChildProcess;
using stork::test::FirstNumber;

namespace {

const std::string kConfigDir = std::string(STORK_SOURCE_DIR) + "/deploy/config";

using RtCommand = stork::test::Command;
/// Realtime scheduling as `deploy/stork up` does it (stork::test::RealtimeCommand) when `rt`,
/// else the plain command.
RtCommand Rt(const std::string& exe, std::vector<std::string> args, int prio, bool sim, bool rt) {
  if (!rt) return {exe, std::move(args)};
  return stork::test::RealtimeCommand(exe, std::move(args), prio, sim);
}

std::map<std::string, std::string> Env(int domain) {
  return {{"STORK_DOMAIN_ID", std::to_string(domain)}};
}

std::string Fmt(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

/// planner.yaml as a copy in `dir` with its relative paths made absolute (urdf, stand_config).
/// stork-planner takes the stance foot and CoM target from stand_config (wbc.yaml), as the
/// in-process loop does (stand_reference.h). Returns the path of the copy.
std::string DerivedPlannerConfig(const std::string& dir) {
  std::ifstream in(kConfigDir + "/planner.yaml");
  REQUIRE(in.good());
  std::ostringstream out;
  std::string line;
  int replaced = 0;
  while (std::getline(in, line)) {
    if (line.rfind("urdf:", 0) == 0) {
      line = "urdf: " + std::string(STORK_SOURCE_DIR) + "/sim/models/stork_biped.urdf";
      ++replaced;
    } else if (line.rfind("stand_config:", 0) == 0) {
      line = "stand_config: " + kConfigDir + "/wbc.yaml";
      ++replaced;
    }
    out << line << '\n';
  }
  REQUIRE(replaced == 2);
  const std::string path = dir + "/planner_derived.yaml";
  std::ofstream(path) << out.str();
  return path;
}

/// The three services; `extra` goes to every one. Started in pipeline order.
struct Services {
  /// `rt`: the realtime scheduling of `deploy/stork up` (realtime case only).
  Services(int domain, const std::string& mode, const std::string& logs, const std::string& planner_cfg,
           bool rt = false, const std::string& scheme = "tpmpc") {
    const auto env = Env(domain);
    const RtCommand e = Rt(STORK_ESTIMATOR_EXE,
                           {"--mode", mode, "--estimator", "kf", "--config",
                            kConfigDir + "/estimator.yaml", "--log-level", "warn"},
                           65, false, rt);
    estimator = std::make_unique<ChildProcess>(e.path, e.args, env, logs + "_estimator");
    const RtCommand p = Rt(STORK_PLANNER_EXE,
                           {"--mode", mode, "--config", planner_cfg, "--log-level", "warn"}, 60, false, rt);
    planner = std::make_unique<ChildProcess>(p.path, p.args, env, logs + "_planner");
    const RtCommand w = Rt(STORK_WBC_EXE,
                           {"--mode", mode, "--scheme", scheme, "--config", kConfigDir + "/wbc.yaml",
                            "--log-level", "warn"},
                           70, false, rt);
    wbc = std::make_unique<ChildProcess>(w.path, w.args, env, logs + "_wbc");
  }
  void Stop() {
    if (wbc) wbc->Stop();
    if (planner) planner->Stop();
    if (estimator) estimator->Stop();
  }
  std::string Logs() const {
    return "estimator:\n" + estimator->Stdout() + estimator->Stderr().substr(0, 2000) +
           "\nplanner:\n" + planner->Stdout() + planner->Stderr().substr(0, 2000) + "\nwbc:\n" +
           wbc->Stdout() + wbc->Stderr().substr(0, 2000);
  }
  std::unique_ptr<ChildProcess> estimator, planner, wbc;
};

/// The longest of the simulator's safe-mode episodes in its log ("safe mode at tick A ..."
/// followed by "safe mode ended at tick B"; spdlog writes to stderr), in ticks; 0 without one.
long LongestSafeModeEpisode(const std::string& out) {
  static const std::regex event(R"(safe mode (ended )?at tick (\d+))");
  long longest = 0, begin = -1;
  for (auto it = std::sregex_iterator(out.begin(), out.end(), event); it != std::sregex_iterator(); ++it) {
    const long tick = std::stol((*it)[2]);
    if (!(*it)[1].matched) {
      begin = tick;
    } else if (begin >= 0) {
      longest = std::max(longest, tick - begin);
      begin = -1;
    }
  }
  return longest;
}

/// Whether a failed realtime run gets another: only if the robot's survival verdict failed while
/// the machine was stalling the controllers (a stale command tick in the 500 ticks before the
/// failure). A run in which the robot stood, or fell with every command on time, is judged.
bool FellDuringStall(const std::string& err) {
  const std::optional<long> recent = stork::test::StaleTicksBeforeFailure(err);
  return recent && *recent > 0;
}

/// stork-sim in realtime for `duration` s under `deploy/stork up`'s realtime scheduling.
std::unique_ptr<ChildProcess> StartRealtimeSim(int domain, double duration, const std::string& logs) {
  const RtCommand sc = Rt(STORK_SIM_EXE,
                          {"--mode", "realtime", "--duration", Fmt(duration), "--config",
                           kConfigDir + "/sim.yaml", "--startup-timeout", "30", "--log-level", "info"},
                          80, true, true);
  return std::make_unique<ChildProcess>(sc.path, sc.args, Env(domain), logs + "_sim");
}

/// Waits up to `wait` for the simulator to end (else stops it), stops the services; the exit code.
int EndRealtimeRun(ChildProcess& sim, Services& services, std::chrono::milliseconds wait) {
  std::optional<int> rc = sim.WaitExit(wait);
  if (!rc) rc = sim.Stop();
  services.Stop();
  return *rc;
}

/// What a DDS lockstep run of the ball scenario recorded (every sample, in arrival order).
struct LockstepRecord {
  int sim_exit = -1;
  std::string logs;
  std::vector<stork::msg::JointCommand> commands;
  std::vector<stork::msg::RobotState> states;
  std::vector<stork::msg::SwingPlan> plans;
};

constexpr double kDuration = 5.0;
constexpr double kBallAt = 0.9998;  // lands on tick 1000 in both (loop: t >= 0.9998; sim: t + dt/2)
constexpr double kBallMass = 9.0;

/// The four processes in lockstep, ball at kBallAt; this process records the JointCommand stream
/// (and, with `all`, RobotState and SwingPlan too).
LockstepRecord LockstepRun(int domain, const std::string& name, bool all) {
  setenv("STORK_DOMAIN_ID", std::to_string(domain).c_str(), 1);
  const std::string logs = stork::test::TestLogDir() + "/" + name;
  const std::string planner_cfg = DerivedPlannerConfig(stork::test::TestLogDir());
  LockstepRecord rec;
  stork::dds::ParticipantOptions po;
  po.mode = stork::dds::Mode::kLockstep;
  stork::dds::Participant participant(po);
  stork::dds::Reader<stork::msg::JointCommand> commands(participant);
  std::unique_ptr<stork::dds::Reader<stork::msg::RobotState>> states;
  std::unique_ptr<stork::dds::Reader<stork::msg::SwingPlan>> plans;
  if (all) {
    states = std::make_unique<stork::dds::Reader<stork::msg::RobotState>>(participant);
    plans = std::make_unique<stork::dds::Reader<stork::msg::SwingPlan>>(participant);
  }
  stork::dds::Writer<stork::msg::Disturbance> disturb(participant);
  Services services(domain, "lockstep", logs, planner_cfg);
  // stork-wbc creates its JointCommand writer once its inputs matched: wait for it before the
  // simulator, so this recorder hears tick 0 too.
  REQUIRE(commands.WaitMatched(1, 60000ms));
  if (all) {
    REQUIRE(states->WaitMatched(1, 10000ms));
    REQUIRE(plans->WaitMatched(1, 10000ms));
  }
  std::this_thread::sleep_for(300ms);
  ChildProcess sim(STORK_SIM_EXE,
                   {"--mode", "lockstep", "--duration", Fmt(kDuration), "--config",
                    kConfigDir + "/sim.yaml", "--strict", "--command-timeout", "10",
                    "--startup-timeout", "30", "--log-level", "warn"},
                   Env(domain), logs + "_sim");
  REQUIRE(disturb.WaitMatched(1, 30000ms));
  stork::msg::Disturbance ball;
  ball.id(7);
  ball.kind(stork::msg::DISTURBANCE_BALL);
  ball.start_time(kBallAt);
  ball.ball_mass(kBallMass);
  ball.ball_from(stork::msg::BALL_FROM_FRONT);
  REQUIRE(disturb.Write(ball));

  rec.commands.reserve(5100);
  const auto until = std::chrono::steady_clock::now() + 120s;
  stork::msg::JointCommand c;
  stork::msg::RobotState st;
  stork::msg::SwingPlan pl;
  const auto drain = [&] {
    if (!all) return;
    while (states->Take(st)) rec.states.push_back(st);
    while (plans->Take(pl)) rec.plans.push_back(pl);
  };
  while (std::chrono::steady_clock::now() < until) {
    drain();
    if (commands.WaitTake(c, 100ms)) {
      rec.commands.push_back(c);
      continue;
    }
    if (!sim.running()) break;
  }
  while (commands.WaitTake(c, 300ms)) rec.commands.push_back(c);
  drain();
  std::optional<int> sim_rc = sim.WaitExit(2000ms);
  if (!sim_rc) sim_rc = sim.Stop();
  services.Stop();
  rec.sim_exit = *sim_rc;
  rec.logs = "sim:\n" + sim.Stdout() + sim.Stderr().substr(0, 3000) + "\n" + services.Logs();
  return rec;
}

/// Index of the first tick whose torques differ bitwise, or expected.size().
std::size_t FirstDifference(const std::vector<stork::JointVector>& expected,
                            const std::vector<stork::msg::JointCommand>& got) {
  for (std::size_t k = 0; k < expected.size() && k < got.size(); ++k) {
    for (int j = 0; j < stork::kNumJoints; ++j) {
      const double a = expected[k][j];
      const double b = got[k].torque()[static_cast<std::size_t>(j)];
      if (std::memcmp(&a, &b, sizeof a) != 0) {
        UNSCOPED_INFO("first difference at tick " << k << " joint " << j << ": loop " << Fmt(a)
                                                  << ", DDS " << Fmt(b));
        return k;
      }
    }
  }
  return expected.size();
}

}  // namespace

// The retries below read stork-sim's survival-verdict line (sim/main.cc FinishTick); its parser on
// lines in that format, among others, and on a log without one.
TEST_CASE("stork-sim's survival-verdict line gives the stale ticks before the failure", "[system]") {
  const std::string log =
      "[info] running realtime on DDS domain 7\n"
      "[warning] safe mode at tick 2400 (PD hold ...): last command of tick 2384 (16 ticks ago)\n"
      "[warning] tick 2521: survival verdict failed: swing_touchdown at t=2.520 s (21.04 > 20); stale "
      "command ticks so far 131, in the last 500 ticks 76\n"
      "[info] safe mode ended at tick 2530\n";
  const std::optional<std::string> line = stork::test::VerdictFailureLine(log);
  REQUIRE(line);
  CHECK(line->rfind("[warning] tick 2521: survival verdict failed", 0) == 0);
  CHECK(line->find('\n') == std::string::npos);
  CHECK(stork::test::StaleTicksBeforeFailure(log) == 76L);
  CHECK(stork::test::StaleTicksBeforeFailure(log.substr(log.find("tick 2521"))) == 76L);  // first line
  CHECK_FALSE(stork::test::VerdictFailureLine("[info] running\n[warning] safe mode at tick 5\n"));
  CHECK_FALSE(stork::test::StaleTicksBeforeFailure("verdict               alive\n"));
  // The summary-number helper the system tests share: the first match's first group.
  CHECK(FirstNumber(log, R"(last command of tick \d+ \((\d+) ticks ago)") == 16.0);
  CHECK(FirstNumber(log, R"(safe mode ended at tick (\d+))") == 2530.0);
  CHECK(FirstNumber("p50 12.5 p99 40.25", R"(p99 ([\d.]+))") == 40.25);
  CHECK_FALSE(FirstNumber(log, R"(no such line (\d+))"));
}

TEST_CASE("four processes in lockstep give the in-process loop's JointCommand stream bit for bit",
          "[system]") {
  // The in-process loop in this process (no DDS).
  stork::loop::LoopOptions o;
  o.config_dir = kConfigDir;
  o.scheme = stork::wbc::Scheme::kTpmpc;
  o.kalman_filter = true;
  o.ball = true;
  o.ball_mass = kBallMass;
  o.ball_from = stork::sim::BallFrom::kFront;
  o.hit_time = kBallAt;
  o.duration = kDuration;
  o.stop_on_failure = false;
  stork::loop::InProcessLoop loop(o);
  loop.set_record_commands(true);
  const stork::loop::LoopSummary summary = loop.Run();
  const std::vector<stork::JointVector>& expected = loop.commands();
  REQUIRE(expected.size() == 5000);
  INFO("loop: " << summary.ToJson());

  const LockstepRecord rec = LockstepRun(stork::test::TestDomainId(0), "stack_lockstep", false);
  INFO(rec.logs);
  REQUIRE(rec.sim_exit == 0);
  CHECK(rec.logs.find("disturbance") != std::string::npos);
  // Ticks 0..4999 exactly once, in order (the simulator's final tick 5000 may be answered too).
  REQUIRE(rec.commands.size() >= expected.size());
  for (std::size_t k = 0; k < expected.size(); ++k) {
    INFO("command " << k);
    REQUIRE(rec.commands[k].header().tick() == k);
  }
  CHECK(FirstDifference(expected, rec.commands) == expected.size());
}

// Diagnostic (hidden): where a lockstep run departs from the loop. Replays the recorded
// RobotStates through fresh planner and WBC cores in this process and compares with the processes'
// SwingPlans and JointCommands, and with a planner configured the loop's way.
TEST_CASE("diagnostic: replay the DDS lockstep run's inputs through the cores", "[.][diagnostic]") {
  const LockstepRecord rec = LockstepRun(stork::test::TestDomainId(0), "stack_diag", true);
  INFO(rec.logs.substr(0, 6000));
  REQUIRE(rec.sim_exit == 0);
  REQUIRE(rec.states.size() >= 5000);
  REQUIRE(rec.plans.size() >= 5000);
  const std::string dir = stork::test::TestLogDir();
  stork::planner::SwingPlanner replay(
      stork::planner::LoadPlannerConfigWithStand(DerivedPlannerConfig(dir)));
  // The loop's way: planner.yaml, then the WBC's stance and CoM reference written over it.
  const stork::wbc::WbcConfig w = stork::wbc::LoadWbcConfig(kConfigDir + "/wbc.yaml");
  stork::planner::PlannerConfig pcfg = stork::planner::LoadPlannerConfig(kConfigDir + "/planner.yaml");
  const double side = w.stand.stance == stork::Foot::kLeft ? 1.0 : -1.0;
  pcfg.tpmpc.stance = w.stand.stance;
  pcfg.reference.sole_centre_in_foot =
      Eigen::Vector3d(w.contact.sole_centre_x + w.stand.com_offset.x(), -side * w.stand.com_offset.y(),
                      -w.contact.sole_depth);
  pcfg.reference.com_height = w.stand.com_offset.z();
  stork::planner::SwingPlanner loop_way(pcfg);
  // Fed the received quaternion bit for bit (as the loop's planner gets the estimator's).
  stork::planner::SwingPlanner unrenormalised(pcfg);
  long first_raw_plan_diff = -1;
  stork::wbc::WbcConfig wcfg = w;
  wcfg.scheme = stork::wbc::Scheme::kTpmpc;
  stork::wbc::WholeBodyController wbc(wcfg);
  stork::dds::RejectionCounter rc;
  long first_plan_diff = -1, first_config_diff = -1, first_wbc_diff = -1, first_mpc = -1;
  long first_renormalised = -1, renormalised = 0;
  stork::planner::SwingPlanResult plan;
  for (std::size_t k = 0; k < 5000; ++k) {
    REQUIRE(rec.states[k].header().tick() == k);
    REQUIRE(rec.plans[k].header().tick() == k);
    stork::planner::PlannerInput in;
    REQUIRE(stork::planner::FromMsg(rec.states[k], in, rc));
    const stork::planner::SwingPlanResult& a = replay.Step(in);
    const stork::planner::SwingPlanResult& b = loop_way.Step(in);
    stork::planner::PlannerInput in_raw = in;
    const auto& qm = rec.states[k].base_orientation();
    in_raw.state.base_orientation = Eigen::Quaterniond(qm.w(), qm.x(), qm.y(), qm.z());
    stork::msg::SwingPlan mr;
    stork::planner::ToMsg(unrenormalised.Step(in_raw), in.state.stamp, mr);
    mr.solve_time_us(0);
    if (first_mpc < 0 && replay.phase() == stork::planner::StancePhase::kHold) first_mpc = static_cast<long>(k);
    stork::msg::SwingPlan ma, mb;
    stork::planner::ToMsg(a, in.state.stamp, ma);
    stork::planner::ToMsg(b, in.state.stamp, mb);
    ma.solve_time_us(0);
    mb.solve_time_us(0);
    stork::msg::SwingPlan dds_plan = rec.plans[k];
    dds_plan.solve_time_us(0);
    dds_plan.header().sent_ns(0);
    if (first_plan_diff < 0 && !(ma == dds_plan)) first_plan_diff = static_cast<long>(k);
    if (first_config_diff < 0 && !(ma == mb)) first_config_diff = static_cast<long>(k);
    if (first_raw_plan_diff < 0 && !(mr == ma)) first_raw_plan_diff = static_cast<long>(k);
    stork::FloatingBaseState s, raw;
    REQUIRE(stork::dds::FromMsg(rec.states[k], s, rc));
    REQUIRE(stork::wbc::FromMsg(rec.states[k], raw, rc));
    const auto& q = rec.states[k].base_orientation();
    if (s.base_orientation.w() != q.w() || s.base_orientation.x() != q.x() ||
        s.base_orientation.y() != q.y() || s.base_orientation.z() != q.z()) {
      ++renormalised;
      if (first_renormalised < 0) first_renormalised = static_cast<long>(k);
    }
    REQUIRE(stork::wbc::FromMsg(rec.plans[k], plan, rc));
    const stork::wbc::SwingReference ref = stork::loop::SampleSwingPlan(plan, wcfg.plan_lookahead);
    const stork::wbc::WbcOutput& out = wbc.Step(raw, plan.valid ? &ref : nullptr, false);
    for (int j = 0; j < stork::kNumJoints && first_wbc_diff < 0; ++j) {
      const double x = out.command.torque[j];
      const double y = rec.commands[k].torque()[static_cast<std::size_t>(j)];
      if (std::memcmp(&x, &y, sizeof x) != 0) first_wbc_diff = static_cast<long>(k);
    }
  }
  std::printf("diagnostic: TP-MPC hold from tick %ld; first tick where\n"
              "  a planner core here differs from stork-planner's SwingPlan: %ld\n"
              "  the loop-way planner config differs from the derived planner.yaml: %ld\n"
              "  a WBC core here (fed the recorded state and plan) differs from stork-wbc: %ld\n"
              "  dds::FromMsg(RobotState) changed the received base quaternion's bits: %ld "
              "(%ld ticks)\n"
              "  a planner fed the received quaternion unrenormalised differs from stork-planner: %ld\n"
              "(-1: never)\n",
              first_mpc, first_plan_diff, first_config_diff, first_wbc_diff, first_renormalised,
              renormalised, first_raw_plan_diff);
  std::fflush(stdout);
}

TEST_CASE("four processes in realtime keep applied commands at most 2 ticks old and report latency",
          "[system]") {
  constexpr double kDuration = 20.0;
  const int domain = stork::test::TestDomainId(1);
  setenv("STORK_DOMAIN_ID", std::to_string(domain).c_str(), 1);
  const std::string logs = stork::test::TestLogDir() + "/stack_realtime";
  const std::string planner_cfg = DerivedPlannerConfig(stork::test::TestLogDir());

  // Up to 3 runs, a further one only after a run in which the robot fell while the machine
  // stalled the controllers (FellDuringStall; see the realtime stance test below): latency and
  // staleness are judged on a run in which the robot stood.
  constexpr int kAttempts = 3;
  for (int attempt = 1; attempt <= kAttempts; ++attempt) {
    INFO("attempt " << attempt);
    Services services(domain, "realtime", logs, planner_cfg, true);
    std::this_thread::sleep_for(1000ms);  // the services build their models before the simulator starts
    const std::unique_ptr<ChildProcess> sim_process = StartRealtimeSim(domain, kDuration, logs);
    ChildProcess& sim = *sim_process;
    // A 2 kg frontal ball in the one-foot stance (t = 8 s).
    {
      stork::dds::ParticipantOptions po;
      po.mode = stork::dds::Mode::kRealtime;
      stork::dds::Participant participant(po);
      stork::dds::Writer<stork::msg::Disturbance> disturb(participant);
      REQUIRE(disturb.WaitMatched(1, 30000ms));
      std::this_thread::sleep_for(300ms);
      stork::msg::Disturbance ball;
      ball.id(9);
      ball.kind(stork::msg::DISTURBANCE_BALL);
      ball.start_time(8.0);
      ball.ball_mass(2.0);
      ball.ball_from(stork::msg::BALL_FROM_FRONT);
      REQUIRE(disturb.Write(ball));
      std::this_thread::sleep_for(500ms);
    }
    const int sim_rc = EndRealtimeRun(sim, services, 120000ms);
    const std::string out = sim.Stdout();
    INFO("sim:\n" << out << sim.Stderr().substr(0, 3000));
    INFO(services.Logs());
    REQUIRE(sim_rc == 0);

    const auto ticks = FirstNumber(out, R"(ticks\s+(\d+))");
    const auto stale = FirstNumber(out, R"(stale command ticks\s+(\d+))");
    const auto p50 = FirstNumber(out, R"(sensor-to-torque us\s+p50 ([\d.]+))");
    const auto p99 = FirstNumber(out, R"(sensor-to-torque us.* p99 ([\d.]+))");
    REQUIRE(ticks);
    REQUIRE(stale);
    REQUIRE(p50);
    REQUIRE(p99);
    const std::size_t line = out.find("sensor-to-torque");
    std::printf("summary: realtime stack, %.0f ticks: stale command ticks %.0f; %s\n", *ticks, *stale,
                out.substr(line, out.find('\n', line) - line).c_str());
    std::fflush(stdout);
    const bool standing = out.find(" standing\n") != std::string::npos;  // the simulator's final-state line
    if (!standing && FellDuringStall(sim.Stderr()) && attempt < kAttempts) {
      std::printf("summary: realtime stack, attempt %d of %d: the robot fell with %ld stale command ticks in "
                  "the 500 ticks before (the controllers were stalled); another run\n",
                  attempt, kAttempts, *stork::test::StaleTicksBeforeFailure(sim.Stderr()));
      std::fflush(stdout);
      continue;
    }
    CHECK(*ticks == Approx(kDuration * 1000.0).margin(1.0));
    CHECK(sim.Stderr().find("disturbance 9 accepted") != std::string::npos);
    CHECK(standing);
    // Bound: 3 % of the ticks, with the realtime scheduling of `deploy/stork up` (SCHED_FIFO +
    // pinning, where permitted) and the simulator's warm-up. Measured in 20 s runs at load 6-11 from
    // other developers' builds (docs/realtime.md): 2, 14, 14 and 245 (1.2 %, an estimator stall in a
    // load spike) stale ticks. The issue's target is 0; this is a regression bound that a broken
    // pipeline (lost or late commands: ~100 %) fails.
    CHECK(*stale <= 0.03 * *ticks);
    CHECK(*p50 > 0.0);
    break;
  }
}

// Issue 4, item 1 in realtime mode: from the double-support start, on one foot within 5 s, the
// one-foot hold kept for 30 s with the true CoM within 5 mm (horizontal) of the WBC's target,
// under both schemes, Kalman filter and sensor noise on, all processes under `deploy/stork up`'s
// realtime scheduling. The target is the stand planner's hold target (services/wbc/stand_planner.cc):
// com_offset from the stance sole centre (contact.sole_centre_x ahead of the ankle, sole_depth
// below it) along the stance foot's heading, so the true error is computed from GroundTruth alone:
// e = (p_CoM - p_sole)_xy - R_yaw * offset_xy, from 1 s after the WBC reports PHASE_ONE_FOOT (as
// the in-process loop's max_com_error_hold_xy). 35 s simulated per scheme (~80 s for both).
TEST_CASE("realtime: on one foot within 5 s, held 30 s with the true CoM within 5 mm, both schemes",
          "[system]") {
  constexpr double kDuration = 35.0;
  const stork::wbc::WbcConfig wcfg = stork::wbc::LoadWbcConfig(kConfigDir + "/wbc.yaml");
  const int st = static_cast<int>(wcfg.stand.stance);
  const double side = wcfg.stand.stance == stork::Foot::kLeft ? 1.0 : -1.0;
  const Eigen::Vector3d sole_F(wcfg.contact.sole_centre_x, 0.0, -wcfg.contact.sole_depth);
  const Eigen::Vector2d offset(wcfg.stand.com_offset.x(), -side * wcfg.stand.com_offset.y());
  int n = 0;
  for (const std::string scheme : {"tpmpc", "wbc-only"}) {
    const int domain = stork::test::TestDomainId(2 + n++);
    // Up to kAttempts runs, a further one only after a run whose survival verdict failed while the
    // machine stalled the controllers (FellDuringStall: a stale command tick, applied more than 2
    // ticks late or the safe mode, in the 500 ticks before the failure): this VM's host stalls
    // vCPUs for up to ~50 ms (docs/realtime.md "Interference"), and stalls in the lift, where the
    // CoM is over the stance sole's inner edge, can let the robot down (docs/realtime.md "The
    // realtime stance test and the machine's stalls"). A run in which the robot stood but missed a
    // bound, one that fell with every command on time, or kAttempts failed runs fail the test.
    constexpr int kAttempts = 3;
    for (int attempt = 1; attempt <= kAttempts; ++attempt) {
      INFO("scheme " << scheme << ", attempt " << attempt);
      setenv("STORK_DOMAIN_ID", std::to_string(domain).c_str(), 1);
      const std::string logs = stork::test::TestLogDir() + "/stack_stance_" + scheme;
      const std::string planner_cfg = DerivedPlannerConfig(stork::test::TestLogDir());
      stork::dds::ParticipantOptions po;
      po.mode = stork::dds::Mode::kRealtime;
      stork::dds::Participant participant(po);
      stork::dds::Reader<stork::msg::GroundTruth> truth(participant);
      stork::dds::Reader<stork::msg::WbcDiagnostics> diag(participant);
      Services services(domain, "realtime", logs, planner_cfg, true, scheme);
      std::this_thread::sleep_for(1000ms);  // the services build their models first
      const std::unique_ptr<ChildProcess> sim_process = StartRealtimeSim(domain, kDuration, logs);
      ChildProcess& sim = *sim_process;

      std::uint64_t lift_tick = 0, hold_tick = 0, last_tick = 0, used = 0;
      bool lifted = false, holding = false;
      double max_error = 0.0;
      std::vector<stork::msg::GroundTruth> pending;  // truth samples before the hold is known
      stork::msg::GroundTruth g;
      stork::msg::WbcDiagnostics d;
      const auto error_of = [&](const stork::msg::GroundTruth& s) {
        const auto& pf = s.foot_position()[static_cast<std::size_t>(st)];
        const auto& qf = s.foot_orientation()[static_cast<std::size_t>(st)];
        const Eigen::Quaterniond q_WF(qf.w(), qf.x(), qf.y(), qf.z());
        const Eigen::Vector3d p_sole = Eigen::Vector3d(pf.x(), pf.y(), pf.z()) + q_WF * sole_F;
        Eigen::Vector3d heading = q_WF * Eigen::Vector3d::UnitX();
        const double yaw = std::atan2(heading.y(), heading.x());
        const Eigen::Vector2d target = Eigen::Rotation2Dd(yaw) * offset;
        const Eigen::Vector2d rel(s.com_position().x() - p_sole.x(), s.com_position().y() - p_sole.y());
        return (rel - target).norm();
      };
      const auto deadline = std::chrono::steady_clock::now() + 120s;
      while (std::chrono::steady_clock::now() < deadline) {
        while (diag.Take(d)) {
          if (!holding && d.phase() == stork::msg::PHASE_ONE_FOOT) {
            holding = true;
            hold_tick = d.header().tick();
          }
        }
        bool got = truth.WaitTake(g, 50ms);
        for (bool more = got; more; more = truth.Take(g)) {
          got = true;
          last_tick = std::max<std::uint64_t>(last_tick, g.header().tick());
          if (!lifted && g.one_foot_phase()) {
            lifted = true;
            lift_tick = g.header().tick();
          }
          if (lifted) pending.push_back(g);
        }
        if (holding) {
          for (const auto& s : pending) {
            if (s.header().tick() < hold_tick + 1000) continue;
            max_error = std::max(max_error, error_of(s));
            ++used;
          }
          pending.clear();
        }
        if (!got && !sim.running()) break;
      }
      const int sim_rc = EndRealtimeRun(sim, services, 5000ms);
      const std::string out = sim.Stdout();
      INFO("sim:\n" << out << sim.Stderr().substr(0, 3000));
      INFO(services.Logs());
      REQUIRE(sim_rc == 0);
      const double hold_s = 1e-3 * static_cast<double>(last_tick - hold_tick);
      const long gap = LongestSafeModeEpisode(sim.Stderr());
      const auto line_of = [&](const char* key) {
        const std::size_t at = out.find(key);
        return at == std::string::npos ? std::string(key) + " (missing)"
                                       : out.substr(at, out.find('\n', at) - at);
      };
      std::printf("summary: realtime stance, %s: one foot at %.3f s, hold from %.3f s for %.1f s, max |CoM error| "
                  "%.2f mm over %llu GroundTruth samples; longest safe-mode episode %ld ticks; %s; %s\n",
                  scheme.c_str(), 1e-3 * static_cast<double>(lift_tick),
                  1e-3 * static_cast<double>(hold_tick), hold_s, 1e3 * max_error,
                  static_cast<unsigned long long>(used), gap, line_of("stale command ticks").c_str(),
                  line_of("verdict").c_str());
      std::fflush(stdout);
      const bool ok = lifted && holding && 1e-3 * static_cast<double>(lift_tick) <= 5.0 && hold_s >= 30.0 &&
                      static_cast<double>(used) >= 0.2 * 1000.0 * (hold_s - 1.0) && max_error <= 0.005 &&
                      out.find("verdict               alive") != std::string::npos &&
                      out.find(" standing\n") != std::string::npos;
      if (!ok && attempt < kAttempts && FellDuringStall(sim.Stderr())) {
        std::printf("summary: realtime stance, %s: attempt %d of %d: the survival verdict failed with %ld stale "
                    "command ticks in the 500 ticks before (the controllers were stalled); another run\n",
                    scheme.c_str(), attempt, kAttempts, *stork::test::StaleTicksBeforeFailure(sim.Stderr()));
        std::fflush(stdout);
        continue;
      }
      REQUIRE(lifted);
      REQUIRE(holding);
      CHECK(1e-3 * static_cast<double>(lift_tick) <= 5.0);
      CHECK(hold_s >= 30.0);
      // Enough of the hold reached this normal-priority reader to see it: a realtime reader keeps
      // only the newest sample, so under load it skips some (13,000 of 31,000 at load 12).
      CHECK(static_cast<double>(used) >= 0.2 * 1000.0 * (hold_s - 1.0));
      CHECK(max_error <= 0.005);
      CHECK(out.find("verdict               alive") != std::string::npos);
      CHECK(out.find(" standing\n") != std::string::npos);
      break;
    }
  }
}
