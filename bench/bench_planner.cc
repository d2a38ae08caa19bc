// bench_planner: TP-MPC solve time (services/planner/tpmpc.h) over recorded ball-impact scenarios.
//
// 1. Records (impact_scenario.h) the in-process loop (simulator -> estimator -> planner -> WBC
//    cores) from the double-support start through the one-foot stance and a ball hit: tpmpc,
//    perfect state, a front ball of --front-mass and a side ball of --side-mass, released at
//    --hit-time, --duration each; the recording is checked bit for bit against stork_loop's
//    InProcessLoop. These are the RobotStates the planner saw in a real impact run.
// 2. Replays each recording's RobotStates --repeat times into a fresh planner::SwingPlanner (the
//    stork-planner core: robot state -> particles -> phase and references -> TP-MPC) and keeps the
//    ticks in which the TP-MPC ran (the hold phase; before it the core publishes a hold plan
//    without a QP). The figure is SwingPlanResult::solve_time_us: building g and the bounds, the
//    QP solve and the rollout, i.e. everything TpmpcPlanner::Plan() does (wall time). The thread's
//    CPU time of the whole Step() (with the forward kinematics) is reported beside it. Like a
//    real-time controller thread the replay runs under SCHED_FIFO with its memory locked when
//    permitted (--no-realtime to not try), optionally pinned to CPU --cpu (default -1: not
//    pinned); on 2 shared cores the tail is otherwise other processes' time and, on the
//    development VM, the hypervisor's (a vCPU stalled for 1-7 ms; docs/realtime.md).
//
//   bench_planner [--json FILE] [--config-dir DIR] [--repeat N] [--no-realtime] [--cpu N]
//                 [--slow N] [--front-mass KG] [--side-mass KG] [--hit-time S] [--duration S]

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <fstream>
#include <string>
#include <vector>

#include <sched.h>
#include <sys/mman.h>

#include <CLI/CLI.hpp>

#include "config/config.h"
#include "impact_scenario.h"

namespace {

using stork::bench::Scenario;
using stork::bench::ScenarioSpec;
using stork::bench::EnterRealtime;
using stork::bench::Percentile;

double ThreadCpuUs() { return stork::bench::ThreadCpuMicros(); }

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"bench_planner: TP-MPC solve time over recorded ball-impact scenarios"};
  std::string json_path;
  std::string config_dir = STORK_SOURCE_DIR "/deploy/config";
  int repeat = 3, slow = 0;
  double front_mass = 4.5, side_mass = 1.0, hit_time = 4.0, duration = 7.0;
  bool no_realtime = false;
  int cpu = stork::bench::kBenchCpu;
  app.add_option("--json", json_path, "write the figures to this file (one flat JSON object)");
  app.add_option("--config-dir", config_dir, "folder of sim/estimator/planner/wbc.yaml")
      ->capture_default_str();
  app.add_option("--repeat", repeat, "replays of each recording")
      ->check(CLI::Range(1, 100))->capture_default_str();
  app.add_option("--front-mass", front_mass, "front ball mass [kg]")
      ->check(CLI::PositiveNumber)->capture_default_str();
  app.add_option("--side-mass", side_mass, "side ball mass [kg]")
      ->check(CLI::PositiveNumber)->capture_default_str();
  app.add_option("--hit-time", hit_time, "ball release time [s]")
      ->check(CLI::Range(0.0, 100.0))->capture_default_str();
  app.add_option("--duration", duration, "simulated time per scenario [s]")
      ->check(CLI::Range(0.01, 100.0))->capture_default_str();
  app.add_option("--slow", slow, "print this many slowest solves")
      ->check(CLI::Range(0, 1000))->capture_default_str();
  app.add_flag("--no-realtime", no_realtime, "do not try SCHED_FIFO");
  app.add_option("--cpu", cpu, "with SCHED_FIFO: pin the replays to this CPU, -1 = not pinned")
      ->check(CLI::Range(-1, 1023))->capture_default_str();
  CLI11_PARSE(app, argc, argv);

  std::vector<Scenario> scenarios;
  try {
    scenarios = stork::bench::RecordFrontAndSide(config_dir, front_mass, side_mass, hit_time, duration);
  } catch (const stork::config::ConfigError& e) {
    std::fprintf(stderr, "bench_planner: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_planner: %s\n", e.what());
    return 1;
  }
  long mismatches = 0;
  for (const Scenario& sc : scenarios) {
    mismatches += stork::bench::ReportAgainstLoop(sc);
  }

  const bool realtime = !no_realtime && EnterRealtime(cpu);
  std::vector<double> solve_us, step_cpu_us, impact_us;
  struct Slow {
    double us;
    double t;
    int scenario, replay, iterations;
  };
  std::vector<Slow> slowest;
  std::vector<std::size_t> hold_ticks;  // per scenario, hold ticks of one replay
  int max_iterations = 0, failures = 0, active_ticks = 0, hold_mismatch = 0;
  for (std::size_t si = 0; si < scenarios.size(); ++si) {
    const Scenario& sc = scenarios[si];
    std::size_t hold_count = 0;
    for (int r = 0; r < repeat; ++r) {
      stork::planner::SwingPlanner planner(sc.planner_config);
      for (const stork::bench::ScenarioTick& tk : sc.ticks) {
        const double c0 = ThreadCpuUs();
        const stork::planner::SwingPlanResult& plan = planner.Step(tk.planner_input);
        const double c1 = ThreadCpuUs();
        const bool hold = planner.phase() == stork::planner::StancePhase::kHold;
        if (hold != tk.planner_hold) ++hold_mismatch;
        if (!hold) continue;
        if (r == 0) ++hold_count;
        solve_us.push_back(plan.solve_time_us);
        step_cpu_us.push_back(c1 - c0);
        // From the ball contact to 1 s after it: the impact and the recovery.
        if (sc.contact_time >= 0.0 && tk.t >= sc.contact_time && tk.t < sc.contact_time + 1.0) {
          impact_us.push_back(plan.solve_time_us);
        }
        slowest.push_back({plan.solve_time_us, tk.t, static_cast<int>(si), r, plan.iterations});
        max_iterations = std::max(max_iterations, plan.iterations);
        if (plan.iterations > 0) ++active_ticks;
        if (plan.status != stork::qp::Status::kOptimal) ++failures;
      }
    }
    hold_ticks.push_back(hold_count);
  }
  // Per hold tick, the minimum over the replays: the solve's own cost, without the time other
  // processes (or the hypervisor) took from this thread in some of the replays.
  std::vector<double> tickmin;
  {
    std::size_t base = 0;
    for (const std::size_t n : hold_ticks) {
      for (std::size_t k = 0; k < n; ++k) {
        double m = solve_us[base + k];
        for (int r = 1; r < repeat; ++r) m = std::min(m, solve_us[base + r * n + k]);
        tickmin.push_back(m);
      }
      base += n * static_cast<std::size_t>(repeat);
    }
  }
  const double m99 = Percentile(tickmin, 0.99), mmax = Percentile(tickmin, 1.0);
  double mean = 0.0;
  for (double s : solve_us) mean += s / static_cast<double>(solve_us.size());
  const double p50 = Percentile(solve_us, 0.50), p99 = Percentile(solve_us, 0.99),
               max = Percentile(solve_us, 1.0);
  const double c50 = Percentile(step_cpu_us, 0.50), c99 = Percentile(step_cpu_us, 0.99),
               cmax = Percentile(step_cpu_us, 1.0);
  const stork::planner::TpmpcParams& p = scenarios[0].planner_config.tpmpc;
  std::printf("TP-MPC n = %d, dt = %.3f s (%d variables, %d constraints)\n", p.horizon, p.dt,
              6 * p.horizon, 8 * p.horizon);
  std::printf("solve time [us]: p50 %.2f  p99 %.2f  max %.2f  mean %.2f over %zu hold ticks "
              "(%d replays, %s); contact to +1 s: p50 %.2f  max %.2f over %zu\n",
              p50, p99, max, mean, solve_us.size(), repeat,
              realtime ? (cpu >= 0 ? ("SCHED_FIFO, CPU " + std::to_string(cpu)).c_str() : "SCHED_FIFO")
                       : "normal scheduling",
              Percentile(impact_us, 0.5),
              Percentile(impact_us, 1.0), impact_us.size());
  std::printf("per-tick minimum over the replays [us]: p99 %.2f  max %.2f\n", m99, mmax);
  std::printf("SwingPlanner::Step thread CPU [us]: p50 %.2f  p99 %.2f  max %.2f\n", c50, c99, cmax);
  std::printf("active-set iterations: max %d, ticks with >0: %d; QP failures %d; replayed hold "
              "phase differing from the recording: %d ticks\n",
              max_iterations, active_ticks, failures, hold_mismatch);
  const std::size_t n_slow = std::min<std::size_t>(static_cast<std::size_t>(slow), slowest.size());
  std::partial_sort(slowest.begin(), slowest.begin() + static_cast<std::ptrdiff_t>(n_slow),
                    slowest.end(), [](const Slow& a, const Slow& b) { return a.us > b.us; });
  for (std::size_t i = 0; i < n_slow; ++i) {
    std::printf("  slow: %.1f us, scenario %d replay %d, t %.3f s, %d iterations\n",
                slowest[i].us, slowest[i].scenario, slowest[i].replay, slowest[i].t,
                slowest[i].iterations);
  }
  if (!json_path.empty()) {
    std::ofstream out(json_path);
    out << "{\"tpmpc_solve_us_p50\": " << p50 << ", \"tpmpc_solve_us_p99\": " << p99
        << ", \"tpmpc_solve_us_max\": " << max << ", \"tpmpc_solve_us_mean\": " << mean
        << ", \"tpmpc_solve_us_p99_tickmin\": " << m99
        << ", \"tpmpc_solve_us_max_tickmin\": " << mmax << ", \"tpmpc_step_cpu_us_p50\": " << c50 << ", \"tpmpc_step_cpu_us_max\": " << cmax
        << ", \"tpmpc_bench_ticks\": " << solve_us.size()
        << ", \"tpmpc_bench_sched_fifo\": " << (realtime ? 1 : 0)
        << ", \"tpmpc_qp_iterations_max\": " << max_iterations << ", \"tpmpc_bench_cpu\": " << (realtime ? cpu : -1)
        << ", \"tpmpc_qp_failures\": " << failures << "}\n";
    if (!out) {
      std::fprintf(stderr, "bench_planner: cannot write %s\n", json_path.c_str());
      return 1;
    }
  }
  return (failures == 0 && mismatches == 0 && hold_mismatch == 0) ? 0 : 1;
}
