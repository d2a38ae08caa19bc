// System tests: stork-sim, stork-hold-commander and stork-disturb as separate processes over DDS.
// Each test uses DDS domains of its own, bounds its run time, and stops what it started by PID.

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <string>
#include <vector>

#include <catch2/catch.hpp>

#include "dds/participant.h"
#include "dds/reader.h"
#include "dds/writer.h"
#include "process.h"

using namespace std::chrono_literals;
using stork::test::ChildProcess;

namespace {

struct Run {
  int sim_exit = -1;
  std::string sim_stdout, sim_stderr;
  std::vector<stork::msg::GroundTruth> truth;
};

std::map<std::string, std::string> Env(int domain) {
  return {{"STORK_DOMAIN_ID", std::to_string(domain)}};
}

/// Lockstep run of `seconds` simulated seconds: hold commander + simulator, the test subscribing
/// to GroundTruth (the simulator waits for this reader before tick 0).
Run LockstepRun(int domain, double seconds, const std::string& name) {
  setenv("STORK_DOMAIN_ID", std::to_string(domain).c_str(), 1);
  const std::string logs = stork::test::TestLogDir() + "/" + name;
  Run run;
  stork::dds::ParticipantOptions o;
  o.mode = stork::dds::Mode::kLockstep;
  stork::dds::Participant participant(o);
  stork::dds::Reader<stork::msg::GroundTruth> truth(participant);

  ChildProcess commander(STORK_HOLD_COMMANDER_EXE, {"--mode", "lockstep", "--log-level", "warn"},
                         Env(domain), logs + "_commander");
  ChildProcess sim(STORK_SIM_EXE,
                   {"--mode", "lockstep", "--duration", std::to_string(seconds),
                    "--wait-ground-truth-readers", "1", "--startup-timeout", "20"},
                   Env(domain), logs + "_sim");
  const auto until = std::chrono::steady_clock::now() + 90s;
  stork::msg::GroundTruth gt;
  while (std::chrono::steady_clock::now() < until) {
    if (truth.WaitTake(gt, 100ms)) {
      run.truth.push_back(gt);
      continue;
    }
    if (!sim.running()) break;
  }
  while (truth.WaitTake(gt, 300ms)) run.truth.push_back(gt);  // what was still in flight
  if (auto rc = sim.WaitExit(1000ms)) {
    run.sim_exit = *rc;
  } else {
    run.sim_exit = sim.Stop();
    FAIL("stork-sim did not finish within the time bound");
  }
  commander.Stop();
  run.sim_stdout = sim.Stdout();
  run.sim_stderr = sim.Stderr();
  return run;
}

}  // namespace

TEST_CASE("stork-sim + hold commander over DDS in lockstep keep the double-support stance for 2 s",
          "[system]") {
  const Run run = LockstepRun(stork::test::TestDomainId(0), 2.0, "stance");
  INFO(run.sim_stdout);
  INFO(run.sim_stderr.substr(0, 4000));
  REQUIRE(run.sim_exit == 0);
  CHECK(run.sim_stdout.find("command timeouts      0") != std::string::npos);
  // Ticks 0..2000 (the final state is published too), every one exactly once, in order.
  REQUIRE(run.truth.size() == 2001);
  for (std::size_t i = 0; i < run.truth.size(); ++i) {
    REQUIRE(run.truth[i].header().tick() == i);
  }
  const auto& c0 = run.truth.front().com_position();
  double max_move = 0.0;
  for (const auto& gt : run.truth) {
    const double dx = gt.com_position().x() - c0.x(), dy = gt.com_position().y() - c0.y(),
                 dz = gt.com_position().z() - c0.z();
    max_move = std::max(max_move, std::sqrt(dx * dx + dy * dy + dz * dz));
    REQUIRE(gt.alive());
    REQUIRE(gt.rejected_commands() == 0u);
  }
  INFO("largest CoM displacement " << max_move * 1e3 << " mm");
  CHECK(max_move < 0.005);
}

TEST_CASE("lockstep runs of one scenario give identical GroundTruth streams", "[system]") {
  Run a = LockstepRun(stork::test::TestDomainId(0), 1.0, "determinism_a");
  Run b = LockstepRun(stork::test::TestDomainId(1), 1.0, "determinism_b");
  REQUIRE(a.sim_exit == 0);
  REQUIRE(b.sim_exit == 0);
  REQUIRE(a.truth.size() == 1001);
  REQUIRE(b.truth.size() == a.truth.size());
  for (std::size_t i = 0; i < a.truth.size(); ++i) {
    a.truth[i].header().sent_ns(0);  // wall-clock stamp: the only field allowed to differ
    b.truth[i].header().sent_ns(0);
    INFO("tick " << i);
    REQUIRE(a.truth[i] == b.truth[i]);
  }
}

TEST_CASE("stork-disturb rejects invalid arguments with exit code 2 and names the argument",
          "[system]") {
  struct Case {
    std::vector<std::string> args;
    std::string expect;  // text the error message must contain
  };
  const std::vector<Case> cases = {
      {{"ball", "--mass", "-3", "--from", "front"}, "--mass"},
      {{"ball", "--mass", "nan", "--from", "front"}, "--mass"},
      {{"ball", "--mass", "inf", "--from", "side"}, "--mass"},
      {{"ball", "--mass", "3", "--from", "top"}, "--from"},
      {{"ball", "--mass", "3"}, "--from"},
      {{"ball", "--mass"}, "--mass"},
      {{"ball", "--mass", "3", "--from", "front", "--colour", "red"}, "--colour"},
      {{"ball", "--mass", "3", "--from", "front", "--radius", "0"}, "--radius"},
      {{"push", "--force", "10", "--duration", "0.1", "--dir", "0,0,0", "--body", "torso"}, "--dir"},
      {{"push", "--force", "10", "--duration", "0.1", "--dir", "1,0", "--body", "torso"}, "--dir"},
      {{"push", "--force", "-1", "--duration", "0.1", "--dir", "1,0,0", "--body", "torso"}, "--force"},
      {{"push", "--force", "10", "--duration", "0", "--dir", "1,0,0", "--body", "torso"}, "--duration"},
      {{"push", "--force", "10", "--duration", "0.1", "--dir", "1,0,0"}, "--body"},
      {{"kick"}, "kick"},
  };
  const std::string logs = stork::test::TestLogDir() + "/disturb_args";
  for (const auto& c : cases) {
    std::string joined;
    for (const auto& a : c.args) joined += a + " ";
    INFO("stork-disturb " << joined);
    ChildProcess p(STORK_DISTURB_EXE, c.args, Env(stork::test::TestDomainId(0)), logs);
    const auto rc = p.WaitExit(10s);
    REQUIRE(rc.has_value());
    CHECK(*rc == 2);
    const std::string err = p.Stderr();
    INFO(err);
    CHECK(err.find(c.expect) != std::string::npos);
  }
  for (const std::string sub : {"ball", "push"}) {
    ChildProcess p(STORK_DISTURB_EXE, {sub, "--help"}, Env(stork::test::TestDomainId(0)), logs);
    const auto rc = p.WaitExit(10s);
    REQUIRE(rc.has_value());
    CHECK(*rc == 0);
    CHECK(p.Stdout().find("Usage") != std::string::npos);
  }
}

TEST_CASE("stork-disturb ball --wait against a lockstep sim + hold commander prints impulse and verdict",
          "[system]") {
  const int domain = stork::test::TestDomainId(0);
  const std::string logs = stork::test::TestLogDir() + "/ball";
  ChildProcess commander(STORK_HOLD_COMMANDER_EXE, {"--mode", "lockstep", "--log-level", "warn"},
                         Env(domain), logs + "_commander");
  ChildProcess sim(STORK_SIM_EXE, {"--mode", "lockstep", "--duration", "0", "--startup-timeout", "20"},
                   Env(domain), logs + "_sim");
  ChildProcess disturb(STORK_DISTURB_EXE,
                       {"ball", "--mass", "3", "--from", "front", "--wait", "--timeout", "60"},
                       Env(domain), logs + "_disturb");
  const auto rc = disturb.WaitExit(70s);
  const std::string out = disturb.Stdout();
  INFO(out);
  INFO(disturb.Stderr());
  REQUIRE(rc.has_value());
  CHECK(*rc == 0);
  // Both reports arrive: the report topic is transient-local (stork_report_* profiles), so the
  // immediate ACCEPTED is delivered even if the sim's writer matches stork-disturb's reader only
  // after answering (discovery is asymmetric; a volatile writer lost it once in CI).
  CHECK(out.find("accepted at") != std::string::npos);
  CHECK(out.find("done at") != std::string::npos);
  CHECK(out.find("impulse") != std::string::npos);
  CHECK(out.find("verdict:") != std::string::npos);
  CHECK(sim.Stop() == 0);
  commander.Stop();
  INFO(sim.Stdout());
  CHECK(sim.Stdout().find("disturbances          1") != std::string::npos);
}

TEST_CASE("a disturbance request written before the simulator exists reaches it, once per id",
          "[system]") {
  // The event topic is transient-local: a request written while no simulator's reader has
  // matched (here: no simulator at all yet; in a demo run, one whose reader had not yet matched
  // the writer that had matched it) is delivered when it matches. The same id written twice is
  // applied once. --wait-disturbances 1 holds tick 0 until it has arrived: this test's writer can
  // be discovered 100+ ms after the commander, hundreds of ticks into a fast lockstep run (the
  // request then landed at t = 0.3-0.8 s instead of 0.2 s in 3 of 13 runs).
  const int domain = stork::test::TestDomainId(1);
  setenv("STORK_DOMAIN_ID", std::to_string(domain).c_str(), 1);
  const std::string logs = stork::test::TestLogDir() + "/event_late_sim";
  stork::dds::ParticipantOptions o;
  stork::dds::Participant participant(o);
  stork::dds::Writer<stork::msg::Disturbance> requests(participant);
  stork::dds::Reader<stork::msg::DisturbanceReport> reports(participant);
  stork::msg::Disturbance push;
  push.id(4242);
  push.kind(stork::msg::DISTURBANCE_PUSH);
  push.start_time(0.2);
  push.push_force(20.0);
  push.push_duration(0.05);
  push.push_direction().x(1.0);
  push.push_body() = "torso";
  REQUIRE(requests.Write(push));
  REQUIRE(requests.Write(push));  // the same id again: ignored by the simulator

  ChildProcess commander(STORK_HOLD_COMMANDER_EXE, {"--mode", "lockstep", "--log-level", "warn"},
                         Env(domain), logs + "_commander");
  ChildProcess sim(STORK_SIM_EXE, {"--mode", "lockstep", "--duration", "1", "--startup-timeout", "20",
                                     "--wait-disturbances", "1"},
                   Env(domain), logs + "_sim");
  // ACCEPTED at its start_time (DONE would come after the recovery window, past this 1 s run).
  bool accepted = false;
  stork::msg::DisturbanceReport report;
  const auto until = std::chrono::steady_clock::now() + 60s;
  while (!accepted && std::chrono::steady_clock::now() < until) {
    if (reports.WaitTake(report, 1000ms) && report.id() == 4242 &&
        report.state() == stork::msg::DISTURBANCE_ACCEPTED) {
      accepted = true;
      CHECK(report.header().stamp_ns() == 200000000);
    }
  }
  CHECK(accepted);
  const auto rc = sim.WaitExit(60s);
  commander.Stop();
  REQUIRE(rc.has_value());
  CHECK(*rc == 0);
  INFO(sim.Stdout());
  CHECK(sim.Stdout().find("disturbances          1 (rejected 0, repeated ids ignored 1)") !=
        std::string::npos);
}
