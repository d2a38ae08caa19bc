// System tests of the balance stack (docs/stack.md): stork-estimator, stork-planner, stork-wbc and
// stork-sim as four processes over DDS.
//   - lockstep: a 5 s ball-impact scenario gives a JointCommand stream identical (bitwise) to the
//     in-process loop's for the same scenario and configs (issue 4, item 3);
//   - realtime: 12 s with all processes; the simulator's count of ticks whose applied command is
//     more than 2 ticks old is small, and the sensor-to-torque latency distribution is printed.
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
#include "in_process_loop.h"
#include "process.h"
#include "wbc_config.h"

using namespace std::chrono_literals;
using stork::test::ChildProcess;

namespace {

const std::string kConfigDir = std::string(STORK_SOURCE_DIR) + "/deploy/config";

std::map<std::string, std::string> Env(int domain) {
  return {{"STORK_DOMAIN_ID", std::to_string(domain)}};
}

std::string Fmt(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

/// planner.yaml with the overrides the in-process loop applies on top of it (the planner's CoM
/// reference made the WBC's: the same stance foot, sole centre + CoM offset and CoM height;
/// services/loop/in_process_loop.cc). stork-planner reads only its own file, so the DDS run gets
/// them through a derived copy. Returns the path of the copy.
std::string DerivedPlannerConfig(const std::string& dir) {
  const stork::wbc::WbcConfig w = stork::wbc::LoadWbcConfig(kConfigDir + "/wbc.yaml");
  const double side = w.stand.stance == stork::Foot::kLeft ? 1.0 : -1.0;
  const double sx = w.contact.sole_centre_x + w.stand.com_offset.x();
  const double sy = -side * w.stand.com_offset.y();
  const double sz = -w.contact.sole_depth;
  std::ifstream in(kConfigDir + "/planner.yaml");
  REQUIRE(in.good());
  std::ostringstream out;
  std::string line;
  int replaced = 0;
  while (std::getline(in, line)) {
    if (line.rfind("urdf:", 0) == 0) {
      line = "urdf: " + std::string(STORK_SOURCE_DIR) + "/sim/models/stork_biped.urdf";
      ++replaced;
    } else if (line.rfind("stance_foot:", 0) == 0) {
      line = std::string("stance_foot: ") + (w.stand.stance == stork::Foot::kLeft ? "left" : "right");
      ++replaced;
    } else if (line.rfind("  com_height:", 0) == 0) {
      line = "  com_height: " + Fmt(w.stand.com_offset.z());
      ++replaced;
    } else if (line.rfind("  sole_centre_in_foot:", 0) == 0) {
      line = "  sole_centre_in_foot: [" + Fmt(sx) + ", " + Fmt(sy) + ", " + Fmt(sz) + "]";
      ++replaced;
    }
    out << line << '\n';
  }
  REQUIRE(replaced == 4);
  const std::string path = dir + "/planner_derived.yaml";
  std::ofstream(path) << out.str();
  return path;
}

/// The three services; `extra` goes to every one. Started in pipeline order.
struct Services {
  Services(int domain, const std::string& mode, const std::string& logs, const std::string& planner_cfg) {
    const auto env = Env(domain);
    estimator = std::make_unique<ChildProcess>(
        STORK_ESTIMATOR_EXE,
        std::vector<std::string>{"--mode", mode, "--estimator", "kf", "--config",
                                 kConfigDir + "/estimator.yaml", "--log-level", "warn"},
        env, logs + "_estimator");
    planner = std::make_unique<ChildProcess>(
        STORK_PLANNER_EXE,
        std::vector<std::string>{"--mode", mode, "--config", planner_cfg, "--log-level", "warn"}, env,
        logs + "_planner");
    wbc = std::make_unique<ChildProcess>(
        STORK_WBC_EXE,
        std::vector<std::string>{"--mode", mode, "--scheme", "tpmpc", "--config",
                                 kConfigDir + "/wbc.yaml", "--log-level", "warn"},
        env, logs + "_wbc");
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

/// `name <number>` from the simulator's summary, or nullopt.
std::optional<double> SummaryNumber(const std::string& text, const std::string& pattern) {
  std::smatch m;
  if (std::regex_search(text, m, std::regex(pattern))) return std::stod(m[1].str());
  return std::nullopt;
}

}  // namespace

TEST_CASE("four processes in lockstep give the in-process loop's JointCommand stream, bit for bit",
          "[system]") {
  constexpr double kDuration = 5.0;
  constexpr double kBallAt = 0.9998;  // lands on tick 1000 in both (loop: t >= 0.9998; sim: t + dt/2)
  constexpr double kBallMass = 9.0;
  const int domain = stork::test::TestDomainId(0);
  setenv("STORK_DOMAIN_ID", std::to_string(domain).c_str(), 1);
  const std::string logs = stork::test::TestLogDir() + "/stack_lockstep";
  const std::string planner_cfg = DerivedPlannerConfig(stork::test::TestLogDir());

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

  // The same over DDS.
  stork::dds::ParticipantOptions po;
  po.mode = stork::dds::Mode::kLockstep;
  stork::dds::Participant participant(po);
  stork::dds::Reader<stork::msg::JointCommand> commands(participant);
  stork::dds::Writer<stork::msg::Disturbance> disturb(participant);
  Services services(domain, "lockstep", logs, planner_cfg);
  // stork-wbc creates its JointCommand writer once its inputs matched: wait for it before the
  // simulator, so this recorder hears tick 0 too.
  REQUIRE(commands.WaitMatched(1, 60000ms));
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

  std::vector<stork::msg::JointCommand> got;
  got.reserve(5100);
  const auto until = std::chrono::steady_clock::now() + 120s;
  stork::msg::JointCommand c;
  while (std::chrono::steady_clock::now() < until) {
    if (commands.WaitTake(c, 100ms)) {
      got.push_back(c);
      continue;
    }
    if (!sim.running()) break;
  }
  while (commands.WaitTake(c, 300ms)) got.push_back(c);
  std::optional<int> sim_rc = sim.WaitExit(2000ms);
  if (!sim_rc) sim_rc = sim.Stop();
  services.Stop();
  INFO("sim:\n" << sim.Stdout() << sim.Stderr().substr(0, 3000));
  INFO(services.Logs());
  REQUIRE(*sim_rc == 0);
  CHECK(sim.Stdout().find("disturbance") != std::string::npos);

  // Ticks 0..4999 exactly once, in order (the simulator's final tick 5000 may be answered too).
  REQUIRE(got.size() >= expected.size());
  for (std::size_t k = 0; k < expected.size(); ++k) {
    INFO("command " << k);
    REQUIRE(got[k].header().tick() == k);
  }
  std::size_t first_diff = expected.size();
  for (std::size_t k = 0; k < expected.size() && first_diff == expected.size(); ++k) {
    for (int j = 0; j < stork::kNumJoints; ++j) {
      const double a = expected[k][j];
      const double b = got[k].torque()[static_cast<std::size_t>(j)];
      if (std::memcmp(&a, &b, sizeof a) != 0) {
        first_diff = k;
        UNSCOPED_INFO("first difference at tick " << k << " joint " << j << ": loop "
                                                  << Fmt(a) << ", DDS " << Fmt(b));
        break;
      }
    }
  }
  CHECK(first_diff == expected.size());
}

TEST_CASE("four processes in realtime: applied commands at most 2 ticks old, latency reported",
          "[system]") {
  constexpr double kDuration = 12.0;
  const int domain = stork::test::TestDomainId(1);
  setenv("STORK_DOMAIN_ID", std::to_string(domain).c_str(), 1);
  const std::string logs = stork::test::TestLogDir() + "/stack_realtime";
  const std::string planner_cfg = DerivedPlannerConfig(stork::test::TestLogDir());

  Services services(domain, "realtime", logs, planner_cfg);
  std::this_thread::sleep_for(1000ms);  // the services build their models before the simulator starts
  ChildProcess sim(STORK_SIM_EXE,
                   {"--mode", "realtime", "--duration", Fmt(kDuration), "--config",
                    kConfigDir + "/sim.yaml", "--startup-timeout", "30", "--log-level", "warn"},
                   Env(domain), logs + "_sim");
  std::optional<int> sim_rc = sim.WaitExit(90000ms);
  if (!sim_rc) sim_rc = sim.Stop();
  services.Stop();
  const std::string out = sim.Stdout();
  INFO("sim:\n" << out << sim.Stderr().substr(0, 3000));
  INFO(services.Logs());
  REQUIRE(*sim_rc == 0);

  const auto ticks = SummaryNumber(out, R"(ticks\s+(\d+))");
  const auto stale = SummaryNumber(out, R"(stale command ticks\s+(\d+))");
  const auto p50 = SummaryNumber(out, R"(sensor-to-torque us\s+p50 ([\d.]+))");
  const auto p99 = SummaryNumber(out, R"(sensor-to-torque us.* p99 ([\d.]+))");
  REQUIRE(ticks);
  REQUIRE(stale);
  REQUIRE(p50);
  REQUIRE(p99);
  const std::size_t line = out.find("sensor-to-torque");
  std::printf("realtime stack, %.0f ticks: stale command ticks %.0f; %s\n", *ticks, *stale,
              out.substr(line, out.find('\n', line) - line).c_str());
  std::fflush(stdout);
  CHECK(*ticks == Approx(kDuration * 1000.0).margin(1.0));
  // Bound: 0.5 % of the ticks. The target is none; on this shared 2-vCPU machine with no realtime
  // priorities four processes and Fast DDS's threads compete with other developers' builds, and a
  // preemption longer than 2 ms makes the applied command older than 2 ticks. A broken pipeline
  // (lost commands, a slow WBC, a stall) fails it by orders of magnitude.
  CHECK(*stale <= 0.005 * *ticks);
  CHECK(*p50 > 0.0);
}
