// System test: every Stork executable given bad input (docs/robustness.md). An unknown flag, a
// missing option value, a non-numeric, non-finite or out-of-range number, and a config file that
// is missing, not YAML, has an unknown key, a missing or out-of-range field, or names a URDF that
// is missing, not XML or not a tree must give: exit code 2, a message on stderr naming the
// argument, file, line and field, and no start (the process exits within a few seconds; it never
// gets to wait for DDS peers). Each process runs on a DDS domain of this test's own.
//
// Cases that fail today in code this test does not own are in the "[!mayfail]" test case at the
// end, so that they are reported on every run without failing it.

#include <chrono>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <catch2/catch.hpp>

#include "process.h"

using namespace std::chrono_literals;

namespace {

namespace fs = std::filesystem;

/// How long a process may take to refuse bad input (loading the DDS and Simbody libraries
/// included, on a loaded 2-core machine). A process still running then has started.
constexpr auto kRefuseWithin = 10s;

struct Case {
  std::vector<std::string> args;
  std::vector<std::string> in_stderr;  ///< fragments the message must contain
  int exit_code = 2;
};

/// A folder of bad inputs, written once per test process.
const std::string& Dir() {
  static const std::string dir = [] {
    const std::string d = stork::test::TestLogDir() + "/bad_input";
    fs::create_directories(d);
    return d;
  }();
  return dir;
}

/// Writes `text` to Dir()/name and returns the path.
std::string File(const std::string& name, const std::string& text) {
  const std::string path = Dir() + "/" + name;
  std::ofstream(path) << text;
  return path;
}

std::string Missing() { return Dir() + "/no_such_config.yaml"; }
std::string SyntaxError() { return File("syntax.yaml", "urdf: x.urdf\nsection:\n  key: [1, 2\n"); }
std::string NotXmlUrdf() { return File("not_xml.urdf", "this is not a URDF <<<\n"); }
/// The robot with its left leg closed into a loop (left_hip_yaw hangs from left_foot instead of
/// the torso): Stork's joint names and a single root, so only a loop check refuses it.
std::string LoopUrdf() {
  std::ifstream in(STORK_URDF);
  std::string urdf((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::string parent = "<parent link=\"torso\"/>";
  const std::size_t joint = urdf.find("<joint name=\"left_hip_yaw\"");
  const std::size_t at = joint == std::string::npos ? joint : urdf.find(parent, joint);
  REQUIRE(at != std::string::npos);
  urdf.replace(at, parent.size(), "<parent link=\"left_foot\"/>");
  return File("loop.urdf", urdf);
}

/// Config cases shared by every process with a --config FILE: missing file, YAML syntax error, an
/// unknown key and an out-of-range value in `section` (line 3 of the file), a URDF that is missing,
/// not XML or has a kinematic loop.
std::vector<Case> ConfigCases(const std::string& exe, const std::string& option,
                              const std::string& section, const std::string& known_key,
                              const std::string& bad_value) {
  const std::string urdf = std::string("urdf: ") + STORK_URDF + "\n";
  const std::string unknown = File(exe + "_unknown.yaml", urdf + section + ":\n  " + known_key + "x: 1\n");
  const std::string range = File(exe + "_range.yaml", urdf + section + ":\n  " + known_key + ": " + bad_value + "\n");
  const std::string nan = File(exe + "_nan.yaml", urdf + section + ":\n  " + known_key + ": .nan\n");
  return {
      {{option, Missing()}, {Missing(), "cannot open"}},
      {{option, SyntaxError()}, {SyntaxError() + ":", "YAML syntax error"}},
      {{option, unknown}, {unknown + ":3: " + section + "." + known_key + "x", "unknown setting"}},
      {{option, range}, {range + ":3: " + section + "." + known_key, bad_value}},
      {{option, nan}, {nan + ":3: " + section + "." + known_key, "finite"}},
      {{option, File(exe + "_no_urdf.yaml", "urdf: " + Dir() + "/no_such_robot.urdf\n")},
       {"no_such_robot.urdf"}},
      {{option, File(exe + "_bad_urdf.yaml", "urdf: " + NotXmlUrdf() + "\n")}, {"not_xml.urdf"}},
      {{option, File(exe + "_loop_urdf.yaml", "urdf: " + LoopUrdf() + "\n")}, {"loop.urdf", "loop"}},
  };
}

std::string Join(const std::vector<std::string>& args) {
  std::string s;
  for (const auto& a : args) s += (s.empty() ? "" : " ") + a;
  return s;
}

/// Runs `exe` on each case and checks exit code, message and that it did not start.
void CheckCases(const std::string& exe, const std::vector<Case>& cases) {
  static int n = 0;
  for (const Case& c : cases) {
    const std::string log = Dir() + "/run" + std::to_string(++n);
    const auto t0 = std::chrono::steady_clock::now();
    stork::test::ChildProcess p(exe, c.args,
                                {{"STORK_DOMAIN_ID", std::to_string(stork::test::TestDomainId(0))}},
                                log);
    const std::optional<int> rc = p.WaitExit(kRefuseWithin);
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (!rc) p.Stop(1000ms);
    const std::string err = p.Stderr();
    INFO(fs::path(exe).filename().string() << " " << Join(c.args));
    INFO("stderr: " << err);
    INFO("exited after " << seconds << " s");
    CHECK(rc.has_value());  // else it started: stopped above
    if (!rc) continue;
    CHECK(*rc == c.exit_code);
    for (const std::string& fragment : c.in_stderr) CHECK_THAT(err, Catch::Contains(fragment));
  }
}

}  // namespace

#ifdef STORK_SIM_EXE
TEST_CASE("stork-sim: bad flags and configs exit 2 with a message naming them", "[system][bad_input]") {
  std::vector<Case> cases = {
      {{"--bogus"}, {"--bogus"}},
      {{"--duration"}, {"--duration"}},
      {{"--duration", "abc"}, {"--duration", "abc"}},
      {{"--duration", "nan"}, {"--duration", "nan"}},
      {{"--duration", "inf"}, {"--duration", "inf"}},
      {{"--duration", "-1"}, {"--duration", "-1"}},
      {{"--command-timeout", "0"}, {"--command-timeout"}},
      {{"--command-timeout", "nan"}, {"--command-timeout", "nan"}},
      {{"--startup-timeout", "inf"}, {"--startup-timeout", "inf"}},
      {{"--mode", "fast"}, {"--mode", "fast"}},
      {{"--wait-ground-truth-readers", "99"}, {"--wait-ground-truth-readers"}},
      {{"--wait-disturbances", "-1"}, {"--wait-disturbances"}},
      {{"--runtime-config", File("rt_wait.yaml", "wait_disturbances: 100\n")},
       {"rt_wait.yaml", "wait_disturbances"}},
      {{"--config", File("sim_no_urdf_field.yaml", "gravity: 9.81\n")}, {"sim_no_urdf_field.yaml", "urdf", "required"}},
      {{"--runtime-config", File("rt_unknown.yaml", "command_timeot: 1\n")},
       {"rt_unknown.yaml:1: command_timeot", "unknown setting"}},
      {{"--safe-mode", "brake"}, {"--safe-mode", "brake"}},
      {{"--runtime-config", File("rt_safe.yaml", "safe_mode: brake\n")},
       {"rt_safe.yaml", "safe_mode", "feedforward_hold, hold or damping", "brake"}},
      {{"--runtime-config", File("rt_ramp.yaml", "safe_mode_ramp_ticks: -5\n")},
       {"rt_ramp.yaml", "safe_mode_ramp_ticks"}},
  };
  for (Case& c : ConfigCases("sim", "--config", "ground_contact", "stiffness", "-3")) cases.push_back(c);
  CheckCases(STORK_SIM_EXE, cases);
}
#endif

#ifdef STORK_DISTURB_EXE
TEST_CASE("stork-disturb: bad ball and push arguments exit 2 with a message naming them", "[system][bad_input]") {
  const std::vector<std::string> push = {"push", "--force", "10", "--duration", "0.1", "--dir", "1,0,0",
                                         "--body", "torso"};
  auto with = [&](std::vector<std::string> args, const std::string& opt, const std::string& value) {
    for (std::size_t i = 0; i + 1 < args.size(); ++i) {
      if (args[i] == opt) {
        args[i + 1] = value;
        return args;
      }
    }
    args.push_back(opt);
    args.push_back(value);
    return args;
  };
  CheckCases(STORK_DISTURB_EXE, {
      {{"kick"}, {"unknown subcommand 'kick'", "ball, push"}},
      {{"ball", "--bogus"}, {"--bogus"}},
      {{"ball", "--from", "front"}, {"--mass"}},  // required
      {{"ball", "--from", "front", "--mass"}, {"--mass"}},
      {{"ball", "--from", "front", "--mass", "abc"}, {"--mass", "abc"}},
      {{"ball", "--from", "front", "--mass", "nan"}, {"--mass", "nan"}},
      {{"ball", "--from", "front", "--mass", "-1"}, {"--mass", "-1"}},
      {{"ball", "--from", "above", "--mass", "1"}, {"--from", "above"}},
      {{"ball", "--from", "front", "--mass", "1", "--radius", "inf"}, {"--radius", "inf"}},
      {{"ball", "--from", "front", "--mass", "1", "--timeout", "-1"}, {"--timeout"}},
      {{"ball", "--from", "front", "--mass", "1", "--timeout", "nan"}, {"--timeout", "nan"}},
      {with(push, "--bogus", "1"), {"--bogus"}},
      {with(push, "--force", "x"), {"--force", "x"}},
      {with(push, "--force", "-5"), {"--force", "-5"}},
      {with(push, "--duration", "0"), {"--duration"}},
      {with(push, "--duration", "nan"), {"--duration", "nan"}},
      {with(push, "--dir", "0,0,0"), {"--dir"}},
      {with(push, "--dir", "1,2"), {"--dir", "1,2"}},
      {with(push, "--point", "0,0,inf"), {"--point"}},
  });
}
#endif

#ifdef STORK_ESTIMATOR_EXE
TEST_CASE("stork-estimator: bad flags, configs and URDFs exit 2 with a message naming them", "[system][bad_input]") {
  std::vector<Case> cases = {
      {{"--bogus"}, {"--bogus"}},
      {{"--config"}, {"--config"}},
      {{"--mode", "fast"}, {"--mode", "fast"}},
      {{"--estimator", "magic"}, {"--estimator", "magic"}},
      {{"--log-level", "loud"}, {"--log-level", "loud"}},
      {{"--config", File("est_no_urdf_field.yaml", "nominal_period: 0.001\n")},
       {"est_no_urdf_field.yaml", "urdf", "required"}},
  };
  for (const Case& c : ConfigCases("estimator", "--config", "contact", "on_force", "-1")) cases.push_back(c);
  CheckCases(STORK_ESTIMATOR_EXE, cases);
}
#endif

#ifdef STORK_PLANNER_EXE
TEST_CASE("stork-planner: bad flags, configs and URDFs exit 2 with a message naming them", "[system][bad_input]") {
  std::vector<Case> cases = {
      {{"--bogus"}, {"--bogus"}},
      {{"--config"}, {"--config"}},
      {{"--mode", "fast"}, {"--mode", "fast"}},
      {{"--log-level", "loud"}, {"--log-level", "loud"}},
      {{"--config", File("planner_keys.yaml", "? [a, b]\n: 1\n")}, {"planner_keys.yaml:1", "plain word"}},
  };
  for (const Case& c : ConfigCases("planner", "--config", "tpmpc", "dt", "-0.1")) cases.push_back(c);
  CheckCases(STORK_PLANNER_EXE, cases);
}
#endif

#ifdef STORK_WBC_EXE
TEST_CASE("stork-wbc: bad flags, configs and URDFs exit 2 with a message naming them", "[system][bad_input]") {
  std::vector<Case> cases = {
      {{"--bogus"}, {"--bogus"}},
      {{"--config"}, {"--config"}},
      {{"--mode", "fast"}, {"--mode", "fast"}},
      {{"--plan-timeout", "abc"}, {"--plan-timeout", "abc"}},
      {{"--plan-timeout", "-1"}, {"--plan-timeout", "-1"}},
      {{"--stale-ms", "inf"}, {"--stale-ms", "inf"}},
  };
  for (const Case& c : ConfigCases("wbc", "--config", "safe", "damping", "-1")) {
    // The URDF cases are known issues (see the [!mayfail] test case).
    if (Join(c.args).find("urdf.yaml") == std::string::npos) cases.push_back(c);
  }
  CheckCases(STORK_WBC_EXE, cases);
}
#endif

#ifdef STORK_BAG_EXE
TEST_CASE("stork-bag: bad subcommand arguments exit 2 with a message naming them", "[system][bad_input]") {
  const std::string bag = std::string(STORK_SOURCE_DIR) + "/tests/fuzz/corpus/mcap/zstd.mcap";
  const std::string missing = Dir() + "/no_such_bag.mcap";
  const std::string not_mcap = File("not_a_bag.mcap", "urdf: x\n");
  CheckCases(STORK_BAG_EXE, {
      {{}, {"subcommand"}},
      {{"bogus"}, {"unknown subcommand 'bogus'", "record"}},
      {{"--log-level", "loud", "info", bag}, {"--log-level", "loud"}},
      {{"record", "--bogus"}, {"--bogus"}},
      {{"record", "--duration"}, {"--duration"}},
      {{"record", "--duration", "abc"}, {"--duration", "abc"}},
      {{"record", "--duration", "nan"}, {"--duration", "nan"}},
      {{"record", "--duration", "-1"}, {"--duration", "-1"}},
      {{"record", "--chunk-size", "1"}, {"--chunk-size"}},
      {{"record", "--chunk-age", "inf"}, {"--chunk-age", "inf"}},
      {{"record", "--compression", "gzip"}, {"--compression", "gzip"}},
      {{"play", bag, "--rate", "0"}, {"--rate"}},
      {{"play", bag, "--rate", "nan"}, {"--rate", "nan"}},
      {{"play", bag, "--start", "inf"}, {"--start", "inf"}},
      {{"play", bag, "--start", "2", "--end", "1"}, {"--end"}},
      {{"play", missing}, {missing}},
      {{"info"}, {"file"}},
      {{"info", missing}, {missing}},
      {{"export", bag}, {"--output"}},
      {{"recover", missing}, {missing}},
      {{"recover", bag, "--bogus"}, {"--bogus"}},
      // A file that is not MCAP is bad data, not a bad command line: exit 1, naming the file.
      {{"info", not_mcap}, {not_mcap, "not an MCAP file"}, 1},
      {{"recover", not_mcap, "-o", Dir() + "/out.mcap"}, {not_mcap}, 1},
  });
}
#endif

#ifdef STORK_LOOP_EXE
TEST_CASE("stork-loop: bad flags and configs exit 2 with a message naming them", "[system][bad_input]") {
  const std::string bad_dir = Dir() + "/loop_config";
  fs::create_directories(bad_dir);
  std::ofstream(bad_dir + "/sim.yaml") << "urdf: x.urdf\nground_contact:\n  stifness: 3\n";
  CheckCases(STORK_LOOP_EXE, {
      {{"--bogus"}, {"--bogus"}},
      {{"--duration"}, {"--duration"}},
      {{"--duration", "abc"}, {"--duration", "abc"}},
      {{"--duration", "nan"}, {"--duration", "nan"}},
      {{"--duration", "-1"}, {"--duration", "-1"}},
      {{"--ball-mass", "-1"}, {"--ball-mass", "-1"}},
      {{"--hit-time", "inf"}, {"--hit-time", "inf"}},
      {{"--from", "above"}, {"--from", "above"}},
      {{"--safe-mode", "brake"}, {"--safe-mode", "brake"}},
      {{"--command-gap", "2"}, {"--command-gap", "'2'", "TIME:TICKS"}},
      {{"--command-gap", "nan:40"}, {"--command-gap", "nan:40"}},
      {{"--command-gap", "2:0"}, {"--command-gap", "2:0"}},
      {{"--command-gap", "2:40x"}, {"--command-gap", "2:40x"}},
      {{"--command-gap", "-1:40"}, {"--command-gap", "-1:40"}},
      {{"--command-gap", "3:40", "--command-gap", "2:40"}, {"--command-gap", "2.000000 s", "time order"}},
      {{"--command-gap", "1:25", "--command-gap", "1.025:10"}, {"--command-gap", "1.025000 s", "starts before tick 1026"}},
      {{"--command-gap", "0:5"}, {"--command-gap", "0.000000 s", "starts before tick 1"}},
      {{"--duration", "1", "--command-gap", "0.9:200"}, {"--command-gap", "0.900000 s", "ends after the run (1000 ticks)"}},
      {{"--safe-mode", "hold"}, {"--safe-mode", "--command-gap"}},
      {{"--hold-ticks", "5"}, {"--hold-ticks", "--command-gap"}},
      {{"--safe-mode-ramp-ticks", "5"}, {"--safe-mode-ramp-ticks", "--command-gap"}},
      {{"--command-gap", "2:40", "--hold-ticks", "-1"}, {"--hold-ticks", "-1"}},
      {{"--command-gap", "2:40", "--safe-mode-ramp-ticks", "x"}, {"--safe-mode-ramp-ticks", "x"}},
      {{"--config-dir", Dir() + "/no_such_dir"}, {"no_such_dir/sim.yaml", "cannot open"}},
      {{"--config-dir", bad_dir}, {bad_dir + "/sim.yaml:3: ground_contact.stifness"}},
  });
}
#endif

#ifdef STORK_WBC_EXE
// stork-wbc: nan for its timeouts, and a config naming a bad URDF (checked before DDS starts).
TEST_CASE("stork-wbc: nan timeouts and bad URDFs exit 2 with a message", "[system][bad_input]") {
  std::vector<Case> wbc = {{{"--plan-timeout", "nan"}, {"--plan-timeout", "nan"}},
                           {{"--startup-timeout", "nan"}, {"--startup-timeout", "nan"}}};
  for (const Case& c : ConfigCases("wbc", "--config", "safe", "damping", "-1")) {
    if (Join(c.args).find("urdf.yaml") != std::string::npos) wbc.push_back(c);
  }
  CheckCases(STORK_WBC_EXE, wbc);
}
#endif

