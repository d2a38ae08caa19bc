// bench_stack: the whole balance stack over DDS (docs/stack.md). Starts stork-estimator (kf),
// stork-planner, stork-wbc (tpmpc) and stork-sim with the shipped configs, as `deploy/stork up`
// does, twice:
//   realtime (--realtime-seconds, default 20): sensor_to_torque_us_p50/p99 from stork-sim's exit
//     summary (SensorData sent_ns -> the JointCommand of that tick arriving at the simulator);
//   lockstep (--lockstep-seconds, default 5): lockstep_rtf = simulated seconds per wall second,
//     from the sent_ns of the first and the last JointCommand seen by this process's recorder.
// Both with the realtime scheduling of `deploy/stork up` where permitted (SCHED_FIFO in pipeline
// order, the simulator pinned to the last CPU and the services to the others; docs/realtime.md).
// `--json FILE` writes one flat JSON object.

#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <memory>
#include <optional>
#include <regex>
#include <string>
#include <thread>
#include <vector>

#include <CLI/CLI.hpp>

#include "dds/participant.h"
#include "dds/reader.h"
#include "process.h"

namespace {

using namespace std::chrono_literals;
using stork::test::ChildProcess;

const std::string kConfigDir = std::string(STORK_SOURCE_DIR) + "/deploy/config";

using RtCommand = stork::test::Command;
using stork::test::RealtimePermitted;
/// Realtime scheduling as `deploy/stork up` does it (stork::test::RealtimeCommand).
RtCommand Rt(const std::string& exe, std::vector<std::string> args, int prio, bool sim) {
  return stork::test::RealtimeCommand(exe, std::move(args), prio, sim);
}

struct Stack {
  Stack(const std::string& mode, int domain, const std::string& logs) {
    const std::map<std::string, std::string> env{{"STORK_DOMAIN_ID", std::to_string(domain)}};
    const RtCommand e = Rt(STORK_ESTIMATOR_EXE,
                           {"--mode", mode, "--estimator", "kf", "--config",
                            kConfigDir + "/estimator.yaml", "--log-level", "warn"},
                           65, false);
    estimator = std::make_unique<ChildProcess>(e.path, e.args, env, logs + "_estimator");
    const RtCommand p = Rt(STORK_PLANNER_EXE,
                           {"--mode", mode, "--config", kConfigDir + "/planner.yaml", "--log-level", "warn"},
                           60, false);
    planner = std::make_unique<ChildProcess>(p.path, p.args, env, logs + "_planner");
    const RtCommand w = Rt(STORK_WBC_EXE,
                           {"--mode", mode, "--scheme", "tpmpc", "--config", kConfigDir + "/wbc.yaml",
                            "--log-level", "warn"},
                           70, false);
    wbc = std::make_unique<ChildProcess>(w.path, w.args, env, logs + "_wbc");
  }
  ~Stack() {
    wbc->Stop();
    planner->Stop();
    estimator->Stop();
  }
  std::unique_ptr<ChildProcess> estimator, planner, wbc;
};

std::optional<double> Number(const std::string& text, const std::string& pattern) {
  std::smatch m;
  if (std::regex_search(text, m, std::regex(pattern))) return std::stod(m[1].str());
  return std::nullopt;
}

std::vector<std::string> SimArgs(const std::string& mode, double seconds) {
  return {"--mode", mode, "--duration", std::to_string(seconds), "--config",
          kConfigDir + "/sim.yaml", "--startup-timeout", "60", "--log-level", "warn"};
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"bench_stack: sensor-to-torque latency (realtime) and lockstep RTF of the DDS stack"};
  std::string json;
  double realtime_seconds = 20.0, lockstep_seconds = 5.0;
  app.add_option("--json", json, "write the figures to this file");
  app.add_option("--realtime-seconds", realtime_seconds, "realtime run length [s]")
      ->check(CLI::PositiveNumber);
  app.add_option("--lockstep-seconds", lockstep_seconds, "lockstep simulated time [s]")
      ->check(CLI::PositiveNumber);
  CLI11_PARSE(app, argc, argv);

  const int domain = 200 + static_cast<int>(getpid() % 30);
  setenv("STORK_DOMAIN_ID", std::to_string(domain).c_str(), 1);
  const std::map<std::string, std::string> env{{"STORK_DOMAIN_ID", std::to_string(domain)}};
  const std::string logs = stork::test::TestLogDir() + "/bench_stack";

  // Realtime: latency from the simulator's summary.
  std::string rt_out;
  {
    Stack stack("realtime", domain, logs + "_rt");
    std::this_thread::sleep_for(1000ms);
    const RtCommand sc = Rt(STORK_SIM_EXE, SimArgs("realtime", realtime_seconds), 80, true);
    ChildProcess sim(sc.path, sc.args, env, logs + "_rt_sim");
    const auto rc = sim.WaitExit(std::chrono::milliseconds(static_cast<long>(realtime_seconds * 1e3) + 90000));
    if (!rc || *rc != 0) {
      std::fprintf(stderr, "bench_stack: realtime stork-sim failed\n%s\n%s\n", sim.Stdout().c_str(),
                   sim.Stderr().c_str());
      if (!rc) sim.Stop();
      return 1;
    }
    rt_out = sim.Stdout();
  }
  const auto p50 = Number(rt_out, R"(sensor-to-torque us\s+p50 ([\d.]+))");
  const auto p90 = Number(rt_out, R"(sensor-to-torque us.* p90 ([\d.]+))");
  const auto p99 = Number(rt_out, R"(sensor-to-torque us.* p99 ([\d.]+))");
  const auto p999 = Number(rt_out, R"(sensor-to-torque us.* p99\.9 ([\d.]+))");
  const auto max = Number(rt_out, R"(sensor-to-torque us.* max ([\d.]+))");
  const auto stale = Number(rt_out, R"(stale command ticks\s+(\d+))");
  const auto overruns = Number(rt_out, R"(overruns\s+(\d+))");
  // Ticks that ended more than a slot late slip the simulator's clock (docs/realtime.md).
  const auto slips = Number(rt_out, R"(clock slipped (\d+) times)");
  const auto slipped_ms = Number(rt_out, R"(clock slipped \d+ times, ([\d.]+) ms)");
  const bool standing = rt_out.find(" standing\n") != std::string::npos;
  if (!p50 || !p99 || !stale) {
    std::fprintf(stderr, "bench_stack: no latency line in the summary\n%s\n", rt_out.c_str());
    return 1;
  }

  // Lockstep: RTF from the command stream's own stamps.
  double rtf = 0.0;
  std::uint64_t lock_ticks = 0;
  {
    stork::dds::ParticipantOptions po;
    po.mode = stork::dds::Mode::kLockstep;
    stork::dds::Participant participant(po);
    stork::dds::Reader<stork::msg::JointCommand> commands(participant);
    Stack stack("lockstep", domain, logs + "_ls");
    if (!commands.WaitMatched(1, 60000ms)) {
      std::fprintf(stderr, "bench_stack: stork-wbc did not come up\n");
      return 1;
    }
    std::this_thread::sleep_for(300ms);
    const RtCommand sc = Rt(STORK_SIM_EXE, SimArgs("lockstep", lockstep_seconds), 80, true);
    ChildProcess sim(sc.path, sc.args, env, logs + "_ls_sim");
    stork::msg::JointCommand c;
    std::int64_t first_ns = 0, last_ns = 0;
    std::uint64_t first_tick = 0, last_tick = 0;
    bool have = false;
    const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(600);
    while (std::chrono::steady_clock::now() < until) {
      if (commands.WaitTake(c, 100ms)) {
        if (!have) {
          first_ns = c.header().sent_ns();
          first_tick = c.header().tick();
          have = true;
        }
        last_ns = c.header().sent_ns();
        last_tick = c.header().tick();
        continue;
      }
      if (!sim.running()) break;
    }
    const auto rc = sim.WaitExit(2000ms);
    if (!rc || *rc != 0 || !have || last_ns <= first_ns) {
      std::fprintf(stderr, "bench_stack: lockstep run failed\n%s\n", sim.Stdout().c_str());
      if (!rc) sim.Stop();
      return 1;
    }
    lock_ticks = last_tick - first_tick;
    rtf = static_cast<double>(lock_ticks) * 1e-3 / (1e-9 * static_cast<double>(last_ns - first_ns));
  }

  std::printf("bench_stack: realtime %.0f s: sensor-to-torque p50 %.1f us, p90 %.1f, p99 %.1f, "
              "p99.9 %.1f, max %.1f; stale command ticks %.0f\n",
              realtime_seconds, *p50, p90.value_or(0.0), *p99, p999.value_or(0.0), max.value_or(0.0),
              *stale);
  std::printf("bench_stack: lockstep %llu ticks: rtf %.3f\n", static_cast<unsigned long long>(lock_ticks), rtf);
  double load[3] = {0, 0, 0};
  getloadavg(load, 3);
  std::printf("bench_stack: realtime scheduling %s; simulator overruns %.0f (clock slips %.0f, %.1f ms); robot %s; "
              "load average %.2f\n",
              RealtimePermitted() ? "SCHED_FIFO + pinned" : "normal (chrt/taskset not permitted)",
              overruns.value_or(-1.0), slips.value_or(-1.0), slipped_ms.value_or(-1.0),
              standing ? "standing" : "fallen", load[0]);
  if (!json.empty()) {
    std::ofstream f(json);
    f << "{\n"
      << "  \"sensor_to_torque_us_p50\": " << *p50 << ",\n"
      << "  \"sensor_to_torque_us_p99\": " << *p99 << ",\n"
      << "  \"sensor_to_torque_us_p999\": " << p999.value_or(0.0) << ",\n"
      << "  \"sensor_to_torque_us_max\": " << max.value_or(0.0) << ",\n"
      << "  \"stack_realtime_stale_command_ticks\": " << *stale << ",\n"
      << "  \"stack_realtime_overruns\": " << overruns.value_or(-1.0) << ",\n"
      << "  \"stack_realtime_clock_slips\": " << slips.value_or(-1.0) << ",\n"
      << "  \"stack_realtime_slipped_ms\": " << slipped_ms.value_or(-1.0) << ",\n"
      << "  \"stack_realtime_standing\": " << (standing ? 1 : 0) << ",\n"
      << "  \"stack_rt_scheduling\": " << (RealtimePermitted() ? 1 : 0) << ",\n"
      << "  \"stack_loadavg_1m\": " << load[0] << ",\n"
      << "  \"lockstep_rtf\": " << rtf << "\n"
      << "}\n";
    if (!f) {
      std::fprintf(stderr, "bench_stack: cannot write %s\n", json.c_str());
      return 1;
    }
  }
  return 0;
}
