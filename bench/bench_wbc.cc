// bench_wbc: the whole-body controller's tick time (services/wbc/whole_body_controller.h) over
// recorded ball-impact scenarios, and the in-process loop's real-time factor.
//
// 1. Records (impact_scenario.h) the in-process loop from the double-support start through the
//    one-foot stance and a ball hit: tpmpc, perfect state, a front ball of --front-mass and a side
//    ball of --side-mass, released at --hit-time, --duration each. The recording is checked bit
//    for bit against stork_loop's InProcessLoop (same commands).
// 2. Replays each recording's WBC inputs (RobotState, swing reference) --repeat times into a fresh
//    WholeBodyController and times every Step(): dynamics update + three QP levels + torques.
//    Wall time (steady_clock) and the thread's CPU time (CLOCK_THREAD_CPUTIME_ID, which does not
//    count time the thread was preempted: the machine has 2 shared cores). Like a real-time
//    controller thread the replay runs under SCHED_FIFO with its memory locked when permitted.
// 3. inprocess_rtf: one InProcessLoop run of the front scenario (simulated s per wall s), and
//    the same per CPU s of this thread (inprocess_rtf_cpu).
//
//   bench_wbc [--json FILE] [--config-dir DIR] [--repeat N] [--slow N] [--no-realtime]
//             [--front-mass KG] [--side-mass KG] [--hit-time S] [--duration S]
//
// Also printed: per tick the minimum over the replays (wbc_tick_us_*_tickmin: the tick's own
// cost without the time other processes took), and the recording's CPU split per tick.
// --slow N prints the N slowest replayed ticks with each level's status, active-set iterations,
// proximal subproblems, rank, remaining freedom and regularisation (the diagnosis of the WBC's
// slow path, docs/wbc.md).

#include <algorithm>
#include <array>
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

void LeaveRealtime() {
  sched_param param{};
  param.sched_priority = 0;
  sched_setscheduler(0, SCHED_OTHER, &param);
}

double ThreadCpuUs() { return stork::bench::ThreadCpuMicros(); }

struct Sample {
  double wall_us = 0.0;
  double cpu_us = 0.0;
  int scenario = 0;
  std::size_t tick = 0;
  std::array<stork::qp::HqpLevelResult, 3> levels;
};

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"bench_wbc: WBC tick time over recorded ball-impact scenarios; in-process loop RTF"};
  std::string json_path;
  std::string config_dir = STORK_SOURCE_DIR "/deploy/config";
  int repeat = 3, slow = 0;
  double front_mass = 4.5, side_mass = 1.0, hit_time = 4.0, duration = 7.0;
  bool no_realtime = false;
  app.add_option("--json", json_path, "write the figures to this file (one flat JSON object)");
  app.add_option("--config-dir", config_dir, "folder of sim/estimator/planner/wbc.yaml")
      ->capture_default_str();
  app.add_option("--repeat", repeat, "replays of each recording")
      ->check(CLI::Range(1, 100))->capture_default_str();
  app.add_option("--slow", slow, "print this many slowest ticks with per-level details")
      ->check(CLI::Range(0, 1000))->capture_default_str();
  app.add_option("--front-mass", front_mass, "front ball mass [kg]")
      ->check(CLI::PositiveNumber)->capture_default_str();
  app.add_option("--side-mass", side_mass, "side ball mass [kg]")
      ->check(CLI::PositiveNumber)->capture_default_str();
  app.add_option("--hit-time", hit_time, "ball release time [s]")
      ->check(CLI::Range(0.0, 100.0))->capture_default_str();
  app.add_option("--duration", duration, "simulated time per scenario [s]")
      ->check(CLI::Range(0.01, 100.0))->capture_default_str();
  app.add_flag("--no-realtime", no_realtime, "do not try SCHED_FIFO");
  CLI11_PARSE(app, argc, argv);

  std::vector<Scenario> scenarios;
  try {
    scenarios = stork::bench::RecordFrontAndSide(config_dir, front_mass, side_mass, hit_time, duration);
  } catch (const stork::config::ConfigError& e) {
    std::fprintf(stderr, "bench_wbc: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_wbc: %s\n", e.what());
    return 1;
  }
  long mismatches = 0;
  for (const Scenario& sc : scenarios) {
    mismatches += stork::bench::ReportAgainstLoop(sc);
    const double n = static_cast<double>(sc.ticks.size());
    std::printf("  recording's thread CPU per tick [us]: total %.1f = simulator %.1f + estimator "
                "%.1f + planner %.1f + WBC %.1f\n",
                sc.cost.total / n, sc.cost.sim / n, sc.cost.estimator / n, sc.cost.planner / n,
                sc.cost.wbc / n);
  }

  // Replay.
  const bool realtime = !no_realtime && EnterRealtime();
  std::vector<Sample> samples;
  long replay_mismatches = 0, level_failures = 0;
  std::array<long, 3> proximal_solves{{0, 0, 0}};  // level QPs on the proximal (PSD) path
  for (std::size_t s = 0; s < scenarios.size(); ++s) {
    const Scenario& sc = scenarios[s];
    samples.reserve(samples.size() + sc.ticks.size() * static_cast<std::size_t>(repeat));
    for (int r = 0; r < repeat; ++r) {
      stork::wbc::WholeBodyController wbc(sc.wbc_config);
      for (std::size_t k = 0; k < sc.ticks.size(); ++k) {
        const stork::bench::ScenarioTick& in = sc.ticks[k];
        const double c0 = ThreadCpuUs();
        const auto w0 = std::chrono::steady_clock::now();
        const stork::wbc::WbcOutput& out = wbc.Step(in.planner_input.state,
                                                    in.has_swing ? &in.swing : nullptr, in.stale);
        const auto w1 = std::chrono::steady_clock::now();
        const double c1 = ThreadCpuUs();
        Sample smp;
        smp.wall_us = std::chrono::duration<double, std::micro>(w1 - w0).count();
        smp.cpu_us = c1 - c0;
        smp.scenario = static_cast<int>(s);
        smp.tick = k;
        for (int i = 0; i < 3; ++i) {
          smp.levels[i] = wbc.hqp().level_result(i);
          if (smp.levels[i].proximal_iterations > 1) ++proximal_solves[i];
        }
        samples.push_back(smp);
        if (out.command.torque != in.command) ++replay_mismatches;
        if (out.level1_failed) ++level_failures;
      }
    }
  }
  if (realtime) LeaveRealtime();

  std::vector<double> wall, cpu;
  wall.reserve(samples.size());
  cpu.reserve(samples.size());
  for (const Sample& s : samples) {
    wall.push_back(s.wall_us);
    cpu.push_back(s.cpu_us);
  }
  const double p50 = Percentile(wall, 0.5), p99 = Percentile(wall, 0.99),
               p999 = Percentile(wall, 0.999), mx = Percentile(wall, 1.0);
  const double c50 = Percentile(cpu, 0.5), c999 = Percentile(cpu, 0.999), cmx = Percentile(cpu, 1.0);
  // Per tick, the minimum over the replays: the tick's own cost, without the time other processes
  // (or the hypervisor) took from this thread in some of the replays.
  std::vector<double> tickmin;
  {
    std::size_t base = 0;
    for (const Scenario& sc : scenarios) {
      const std::size_t n = sc.ticks.size();
      for (std::size_t k = 0; k < n; ++k) {
        double m = samples[base + k].wall_us;
        for (int r = 1; r < repeat; ++r) m = std::min(m, samples[base + r * n + k].wall_us);
        tickmin.push_back(m);
      }
      base += n * static_cast<std::size_t>(repeat);
    }
  }
  const double m50 = Percentile(tickmin, 0.5), m999 = Percentile(tickmin, 0.999),
               mmx = Percentile(tickmin, 1.0);
  std::printf("WBC tick [us] over %zu ticks (%d replays, %s): wall p50 %.1f  p99 %.1f  p99.9 %.1f  "
              "max %.1f; thread CPU p50 %.1f  p99.9 %.1f  max %.1f\n",
              samples.size(), repeat, realtime ? "SCHED_FIFO" : "normal scheduling", p50, p99,
              p999, mx, c50, c999, cmx);
  std::printf("per-tick minimum over the replays (wall) [us]: p50 %.1f  p99.9 %.1f  max %.1f\n",
              m50, m999, mmx);
  std::printf("replayed commands differing from the recording: %ld; level-1 failures: %ld; level "
              "QPs on the proximal (semidefinite) path: %ld / %ld / %ld (levels 1 / 2 / 3)\n",
              replay_mismatches, level_failures, proximal_solves[0], proximal_solves[1],
              proximal_solves[2]);

  if (slow > 0) {
    std::vector<const Sample*> order;
    for (const Sample& s : samples) order.push_back(&s);
    const std::size_t n = std::min<std::size_t>(static_cast<std::size_t>(slow), order.size());
    std::partial_sort(order.begin(), order.begin() + static_cast<std::ptrdiff_t>(n), order.end(),
                      [](const Sample* a, const Sample* b) { return a->cpu_us > b->cpu_us; });
    std::printf("slowest ticks (by CPU): scenario t phase | per level: status it/prox rank null eps\n");
    for (std::size_t i = 0; i < n; ++i) {
      const Sample& s = *order[i];
      const stork::bench::ScenarioTick& tk = scenarios[static_cast<std::size_t>(s.scenario)].ticks[s.tick];
      std::printf("  %7.1f us cpu %7.1f wall  %d t %.3f phase %d |", s.cpu_us, s.wall_us,
                  s.scenario, tk.t, static_cast<int>(tk.phase));
      for (const auto& l : s.levels) {
        std::printf(" %s %d/%d %d %d %.2g |", stork::qp::ToString(l.status), l.iterations,
                    l.proximal_iterations, l.rank, l.null_dim, l.regularisation);
      }
      std::printf("\n");
    }
  }

  // The in-process loop's real-time factor on the front scenario.
  stork::loop::LoopOptions o;
  o.config_dir = config_dir;
  o.scheme = stork::wbc::Scheme::kTpmpc;
  o.ball = true;
  o.ball_mass = front_mass;
  o.ball_from = stork::sim::BallFrom::kFront;
  o.hit_time = hit_time;
  o.duration = duration;
  stork::loop::InProcessLoop loop(o);
  const double cpu0 = ThreadCpuUs();
  const stork::loop::LoopSummary sum = loop.Run();
  const double cpu_s = 1e-6 * (ThreadCpuUs() - cpu0);
  const double rtf_cpu = cpu_s > 0.0 ? sum.simulated / cpu_s : 0.0;
  std::printf("in-process loop (%s): %.2f s simulated in %.2f s wall (rtf %.2f), %.2f s CPU "
              "(rtf %.2f); loop's own WBC p50 %.1f us, p99.9 %.1f us\n",
              stork::bench::ScenarioName(scenarios[0].spec).c_str(), sum.simulated, sum.wall,
              sum.rtf, cpu_s, rtf_cpu, sum.wbc_us_p50, sum.wbc_us_p999);

  if (!json_path.empty()) {
    std::ofstream out(json_path);
    out << "{\"wbc_tick_us_p50\": " << p50 << ", \"wbc_tick_us_p99\": " << p99
        << ", \"wbc_tick_us_p999\": " << p999 << ", \"wbc_tick_us_max\": " << mx
        << ", \"wbc_tick_cpu_us_p50\": " << c50 << ", \"wbc_tick_cpu_us_p999\": " << c999
        << ", \"wbc_tick_cpu_us_max\": " << cmx << ", \"wbc_tick_us_p999_tickmin\": " << m999
        << ", \"wbc_tick_us_max_tickmin\": " << mmx << ", \"wbc_bench_ticks\": " << samples.size()
        << ", \"wbc_bench_sched_fifo\": " << (realtime ? 1 : 0)
        << ", \"wbc_level1_failures\": " << level_failures << ", \"wbc_proximal_level_solves\": "
        << proximal_solves[0] + proximal_solves[1] + proximal_solves[2]
        << ", \"inprocess_rtf\": " << sum.rtf << ", \"inprocess_rtf_cpu\": " << rtf_cpu << "}\n";
    if (!out) {
      std::fprintf(stderr, "bench_wbc: cannot write %s\n", json_path.c_str());
      return 1;
    }
  }
  return (mismatches == 0 && replay_mismatches == 0) ? 0 : 1;
}
