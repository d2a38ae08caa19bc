// Two hosts on one machine (issue 6, "Across hosts"): the simulator in one network namespace, the
// estimator, planner and WBC in another, joined only by a delayed Ethernet link, in realtime mode.
//
//   netns A (sim host)          netns R (the wire)                 netns B (controller host)
//   stork-sim, stork-bag  a0 <-> r0  stork-netdelay 0.2 ms  r1 <-> b0  estimator, planner, wbc
//
// The link is two veth pairs bridged by stork-netdelay (tests/system/netdelay.cc), which delays
// every frame by 0.2 ms each way: the user-space stand-in for `tc qdisc add ... netem delay 0.2ms`,
// which this machine's kernel lacks (CONFIG_NET_SCH_NETEM is not set). Traffic between the hosts
// can only take that link: the namespaces have separate networks, and the relay's frame counts
// prove the samples crossed it. The run must reach the one-foot stance and hold it to the end;
// stork-bag in netns A records GroundTruth, which the test reads back through `stork-bag export`.
//
// Needs root (namespaces, raw sockets) and iproute2. Without root the test warns and passes,
// except under CI=true, where it fails.

#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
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

#include "process.h"

using namespace std::chrono_literals;
using stork::test::ChildProcess;
using stork::test::FirstNumber;

namespace {

const std::string kConfigDir = std::string(STORK_SOURCE_DIR) + "/deploy/config";

std::string FindIp() {
  for (const char* p : {"/usr/sbin/ip", "/sbin/ip", "/usr/bin/ip", "/bin/ip"}) {
    if (access(p, X_OK) == 0) return p;
  }
  return "";
}

int Run(const std::string& cmd) {
  const int rc = std::system((cmd + " >/dev/null 2>&1").c_str());
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

/// Three namespaces and two veth pairs; removed in the destructor (deleting a namespace deletes
/// its veth ends, and with them the peers).
class TwoHosts {
 public:
  explicit TwoHosts(const std::string& ip) : ip_(ip) {
    const std::string id = std::to_string(getpid());
    a_ = "stork-a" + id;
    b_ = "stork-b" + id;
    r_ = "stork-r" + id;
    const std::vector<std::string> steps = {
        ip_ + " netns add " + a_, ip_ + " netns add " + b_, ip_ + " netns add " + r_,
        ip_ + " link add a0 netns " + a_ + " type veth peer name r0 netns " + r_,
        ip_ + " link add b0 netns " + b_ + " type veth peer name r1 netns " + r_,
        ip_ + " -n " + a_ + " addr add 10.77.0.1/24 dev a0",
        ip_ + " -n " + b_ + " addr add 10.77.0.2/24 dev b0",
        ip_ + " -n " + a_ + " link set lo up", ip_ + " -n " + b_ + " link set lo up",
        ip_ + " -n " + r_ + " link set lo up",
        ip_ + " -n " + a_ + " link set a0 up", ip_ + " -n " + b_ + " link set b0 up",
        ip_ + " -n " + r_ + " link set r0 up", ip_ + " -n " + r_ + " link set r1 up",
        // DDS discovery is multicast (SPDP, 239.255.0.1).
        ip_ + " -n " + a_ + " route add 224.0.0.0/4 dev a0",
        ip_ + " -n " + b_ + " route add 224.0.0.0/4 dev b0"};
    for (const std::string& s : steps) {
      if (Run(s) != 0) {
        error_ = "failed: " + s;
        return;
      }
    }
    ok_ = true;
  }
  ~TwoHosts() {
    for (const std::string& ns : {a_, b_, r_}) Run(ip_ + " netns del " + ns);
  }
  bool ok() const { return ok_; }
  const std::string& error() const { return error_; }

  /// `ip netns exec NS [chrt -f PRIO taskset -c CPUS] exe args...` as a child (ip and chrt exec
  /// the command: the PID is the command's). Scheduling as `deploy/stork up` does it
  /// (docs/realtime.md) where permitted: prio > 0 = SCHED_FIFO; cpus empty = not pinned.
  std::unique_ptr<ChildProcess> Start(const std::string& ns, const std::string& exe,
                                      std::vector<std::string> args,
                                      const std::map<std::string, std::string>& env,
                                      const std::string& log, int prio = 0,
                                      const std::string& cpus = "") const {
    std::vector<std::string> full = {"netns", "exec", ns};
    if (prio > 0 && stork::test::RealtimePermitted()) {
      for (const char* a : {"chrt", "-f"}) full.push_back(a);
      full.push_back(std::to_string(prio));
      if (!cpus.empty()) {
        full.push_back("taskset");
        full.push_back("-c");
        full.push_back(cpus);
      }
    }
    full.push_back(exe);
    full.insert(full.end(), args.begin(), args.end());
    return std::make_unique<ChildProcess>(ip_, full, env, log);
  }

  const std::string& a() const { return a_; }
  const std::string& b() const { return b_; }
  const std::string& r() const { return r_; }

 private:
  std::string ip_, a_, b_, r_, error_;
  bool ok_ = false;
};



}  // namespace

TEST_CASE("simulator and controllers on two hosts joined by a 0.2 ms link hold the one-foot stance in realtime",
          "[system][multihost]") {
  const bool ci = std::getenv("CI") != nullptr && std::string(std::getenv("CI")) == "true";
  const std::string ip = FindIp();
  if (geteuid() != 0 || ip.empty()) {
    const std::string why = geteuid() != 0 ? "needs root (network namespaces, raw sockets)"
                                           : "needs iproute2 (ip)";
    if (ci) FAIL(why);
    WARN("two-host test not run: " << why);
    return;
  }
  TwoHosts hosts(ip);
  INFO(hosts.error());
  REQUIRE(hosts.ok());

  constexpr double kDuration = 8.0;  // one-foot stance from ~1.9 s, then held to the end
  const std::string logs = stork::test::TestLogDir() + "/multihost";
  const std::string bag = logs + "_ground_truth.mcap";
  std::remove(bag.c_str());
  const std::map<std::string, std::string> env = {{"STORK_DOMAIN_ID", "7"}};

  // Scheduling as `deploy/stork up`: the simulator alone on the last CPU, the services on the
  // others, SCHED_FIFO in pipeline order; the wire above all of them (it stands for hardware).
  const unsigned ncpu = std::thread::hardware_concurrency();
  const std::string sim_cpu = std::to_string(ncpu - 1), service_cpus = "0-" + std::to_string(ncpu - 2);
  auto wire = hosts.Start(hosts.r(), STORK_NETDELAY_EXE,
                          {"--port-a", "r0", "--port-b", "r1", "--delay-us", "200"}, env,
                          logs + "_wire", 90);
  std::this_thread::sleep_for(300ms);
  REQUIRE(wire->running());

  const std::string mode = "realtime";
  auto estimator = hosts.Start(hosts.b(), STORK_ESTIMATOR_EXE,
                               {"--mode", mode, "--estimator", "kf", "--config",
                                kConfigDir + "/estimator.yaml", "--log-level", "warn"},
                               env, logs + "_estimator", 65, service_cpus);
  auto planner = hosts.Start(hosts.b(), STORK_PLANNER_EXE,
                             {"--mode", mode, "--config", kConfigDir + "/planner.yaml",
                              "--log-level", "warn"},
                             env, logs + "_planner", 60, service_cpus);
  auto wbc = hosts.Start(hosts.b(), STORK_WBC_EXE,
                         {"--mode", mode, "--scheme", "tpmpc", "--config",
                          kConfigDir + "/wbc.yaml", "--log-level", "warn"},
                         env, logs + "_wbc", 70, service_cpus);
  auto recorder = hosts.Start(hosts.a(), STORK_BAG_EXE,
                              {"record", "-o", bag, "--topics", "stork/ground_truth"}, env,
                              logs + "_bag", 50, service_cpus);
  std::this_thread::sleep_for(1000ms);  // the services build their models first
  auto sim = hosts.Start(hosts.a(), STORK_SIM_EXE,
                         {"--mode", mode, "--duration", std::to_string(kDuration), "--config",
                          kConfigDir + "/sim.yaml", "--startup-timeout", "30",
                          "--wait-ground-truth-readers", "1", "--log-level", "warn"},
                         env, logs + "_sim", 80, sim_cpu);
  std::optional<int> sim_rc = sim->WaitExit(90s);
  if (!sim_rc) sim_rc = sim->Stop();
  recorder->Stop();
  wbc->Stop();
  planner->Stop();
  estimator->Stop();
  wire->Stop();

  const std::string out = sim->Stdout();
  const std::string wire_out = wire->Stdout();
  INFO("sim:\n" << out << sim->Stderr().substr(0, 3000));
  INFO("wire:\n" << wire_out << wire->Stderr());
  INFO("wbc:\n" << wbc->Stdout() << wbc->Stderr().substr(0, 2000));
  INFO("bag:\n" << recorder->Stdout() << recorder->Stderr().substr(0, 2000));
  REQUIRE(*sim_rc == 0);

  // Every sample crossed the delayed link: ~1 SensorData (+ GroundTruth stays in A) one way and
  // ~1 JointCommand the other way per tick.
  const auto a_to_b = FirstNumber(wire_out, R"(r0 -> r1\s+frames (\d+))");
  const auto b_to_a = FirstNumber(wire_out, R"(r1 -> r0\s+frames (\d+))");
  REQUIRE(a_to_b);
  REQUIRE(b_to_a);
  CHECK(*a_to_b >= 0.9 * kDuration * 1000.0);
  CHECK(*b_to_a >= 0.9 * kDuration * 1000.0);

  const auto stale = FirstNumber(out, R"(stale command ticks\s+(\d+))");
  const auto ticks = FirstNumber(out, R"(ticks\s+(\d+))");
  REQUIRE(stale);
  REQUIRE(ticks);
  const std::size_t lat = out.find("sensor-to-torque");
  std::printf("summary: two hosts, 0.2 ms link: %.0f ticks, stale command ticks %.0f; %s; wire %.0f / %.0f frames\n",
              *ticks, *stale,
              lat == std::string::npos ? "" : out.substr(lat, out.find('\n', lat) - lat).c_str(),
              *a_to_b, *b_to_a);
  std::fflush(stdout);
  CHECK(out.find("verdict               alive") != std::string::npos);

  // The recorded GroundTruth: the one-foot stance was reached and held to the end, alive.
  const std::string csv_dir = logs + "_csv";
  REQUIRE(Run(std::string(STORK_BAG_EXE) + " export " + bag + " -o " + csv_dir) == 0);
  const std::string csv = csv_dir + "/stork_ground_truth.csv";
  const std::vector<double> one_foot = stork::test::CsvColumn(csv, "one_foot_phase");
  const std::vector<double> alive = stork::test::CsvColumn(csv, "alive");
  INFO("csv " << csv);
  REQUIRE(one_foot.size() >= static_cast<std::size_t>(0.9 * kDuration * 1000.0));
  REQUIRE(alive.size() == one_foot.size());
  std::size_t first = one_foot.size();
  for (std::size_t k = 0; k < one_foot.size(); ++k) {
    if (one_foot[k] > 0.5) {
      first = k;
      break;
    }
  }
  REQUIRE(first < one_foot.size());
  CHECK(first <= 5000);  // on one foot within 5 s (issue 4)
  CHECK(alive.back() > 0.5);
  CHECK(one_foot.back() > 0.5);
}
