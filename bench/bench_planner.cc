// bench_planner: TP-MPC solve time (services/planner/tpmpc.h) over an impact scenario.
//
// Until a recorded full-robot impact scenario exists, the scenario is the closed loop of the
// three-particle model itself at 1 kHz (u_0 applied each tick): the one-foot hold of
// deploy/config/planner.yaml, a ball-like impulse on the torso at t = 0.5 s (a constant force over
// 10 ms), 3 s in all. The solve time is SwingPlanResult::solve_time_us: building g and the bounds,
// the QP solve and the rollout, i.e. everything Plan() does (wall time). The thread CPU time of
// Plan() is reported next to it: on a loaded machine the wall-time tail is mostly preemption.
//
//   bench_planner [--json FILE] [--config FILE] [--impulse NS] [--direction front|side]

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

#include <time.h>

#include <CLI/CLI.hpp>

#include "config/config.h"
#include "hold_reference.h"
#include "planner_config.h"
#include "tpmpc.h"

namespace {

using Eigen::Vector3d;
using stork::planner::HoldReference;
using stork::planner::ParticleState;
using stork::planner::TpmpcPlanner;

// CPU time of this thread [us]: excludes the time the thread was preempted (2 shared cores).
double ThreadCpuUs() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return 1e6 * static_cast<double>(ts.tv_sec) + 1e-3 * static_cast<double>(ts.tv_nsec);
}

double Percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const auto rank = static_cast<std::size_t>(std::ceil(p * static_cast<double>(v.size())));
  return v[std::min(v.size() - 1, rank == 0 ? 0 : rank - 1)];
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"bench_planner: TP-MPC solve time over a closed-loop impact scenario"};
  std::string json_path;
  std::string config_path = STORK_SOURCE_DIR "/deploy/config/planner.yaml";
  double impulse = 20.0;
  std::string direction = "front";
  double duration = 3.0, hit_time = 0.5, hit_duration = 0.01;
  app.add_option("--json", json_path, "write the figures to this file (one flat JSON object)");
  app.add_option("--config", config_path, "planner config (YAML)")->capture_default_str();
  app.add_option("--impulse", impulse, "impulse on the torso [N s]")->capture_default_str();
  app.add_option("--direction", direction, "front: along -x; side: along -y (towards the swing "
                                           "side of a left stance)")
      ->check(CLI::IsMember({"front", "side"}))
      ->capture_default_str();
  app.add_option("--duration", duration, "simulated time [s]")->capture_default_str();
  CLI11_PARSE(app, argc, argv);

  stork::planner::PlannerConfig cfg;
  try {
    cfg = stork::planner::LoadPlannerConfig(config_path);
  } catch (const stork::config::ConfigError& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return 2;
  }
  const stork::planner::TpmpcParams& p = cfg.tpmpc;
  TpmpcPlanner planner(p);
  stork::planner::HoldReferenceParams hold_params = cfg.reference;
  hold_params.settle_time = 0.0;
  HoldReference reference(hold_params, planner);

  // The one-foot hold: stance foot frame 0.05 m above the ground under its hip, the swing foot
  // 0.1 m higher, the torso where the model's CoM is on target.
  const double side = p.stance == stork::Foot::kLeft ? 1.0 : -1.0;
  ParticleState x;
  x.p_st = Vector3d(0.0, side * 0.1, 0.05);
  x.p_sw = Vector3d(0.0, -side * 0.1, 0.15);
  reference.Update(x, false, Vector3d::Zero());
  x.p_b = reference.reference().p_b;

  const Vector3d dir = direction == "front" ? Vector3d(-1, 0, 0) : Vector3d(0, -side, 0);
  const Vector3d a_hit = dir * (impulse / (p.torso_mass * hit_duration));
  constexpr double kPlantDt = 0.001;
  const int ticks = static_cast<int>(std::lround(duration / kPlantDt));
  std::vector<double> solve_us, cpu_us;
  solve_us.reserve(static_cast<std::size_t>(ticks));
  cpu_us.reserve(static_cast<std::size_t>(ticks));
  int max_iterations = 0, failures = 0, active_ticks = 0;
  double max_com_error = 0.0;
  for (int i = 0; i < ticks; ++i) {
    const double t = i * kPlantDt;
    reference.Update(x, false, Vector3d::Zero());
    const double cpu0 = ThreadCpuUs();
    const auto& plan = planner.Plan(x, reference.reference());
    cpu_us.push_back(ThreadCpuUs() - cpu0);
    solve_us.push_back(plan.solve_time_us);
    max_iterations = std::max(max_iterations, plan.iterations);
    if (plan.iterations > 0) ++active_ticks;
    if (plan.status != stork::qp::Status::kOptimal) ++failures;
    Eigen::Matrix<double, 6, 1> u = planner.U().head<6>();
    if (t >= hit_time && t < hit_time + hit_duration) u.head<3>() += a_hit;
    const double h = kPlantDt;
    x.p_b += h * x.v_b + 0.5 * h * h * u.head<3>();
    x.p_sw += h * x.v_sw + 0.5 * h * h * u.tail<3>();
    x.v_b += h * u.head<3>();
    x.v_sw += h * u.tail<3>();
    const Vector3d com = planner.C() * x.x() + planner.D(x.p_st);
    max_com_error = std::max(max_com_error, (com - reference.reference().p_com).norm());
  }
  double mean = 0.0;
  for (double s : solve_us) mean += s / static_cast<double>(solve_us.size());
  const double p50 = Percentile(solve_us, 0.50), p99 = Percentile(solve_us, 0.99),
               max = Percentile(solve_us, 1.0);
  const double cpu_p50 = Percentile(cpu_us, 0.50), cpu_p99 = Percentile(cpu_us, 0.99),
               cpu_max = Percentile(cpu_us, 1.0);

  std::printf("TP-MPC n = %d, dt = %.3f s (%d variables, %d constraints), %s impulse %.1f N s\n",
              p.horizon, p.dt, planner.num_variables(), planner.num_constraints(),
              direction.c_str(), impulse);
  std::printf("solve time [us]: p50 %.2f  p99 %.2f  max %.2f  mean %.2f over %d ticks\n", p50,
              p99, max, mean, ticks);
  std::printf("thread CPU time of Plan() [us]: p50 %.2f  p99 %.2f  max %.2f\n", cpu_p50, cpu_p99,
              cpu_max);
  std::printf("active-set iterations: max %d, ticks with >0: %d; QP failures %d; max CoM error "
              "%.1f mm\n",
              max_iterations, active_ticks, failures, 1e3 * max_com_error);
  if (!json_path.empty()) {
    std::ofstream out(json_path);
    out << "{\"tpmpc_solve_us_p50\": " << p50 << ", \"tpmpc_solve_us_p99\": " << p99
        << ", \"tpmpc_solve_us_max\": " << max << ", \"tpmpc_solve_us_mean\": " << mean
        << ", \"tpmpc_cpu_us_p50\": " << cpu_p50 << ", \"tpmpc_cpu_us_p99\": " << cpu_p99
        << ", \"tpmpc_cpu_us_max\": " << cpu_max
        << ", \"tpmpc_qp_iterations_max\": " << max_iterations
        << ", \"tpmpc_qp_failures\": " << failures << "}\n";
    if (!out) {
      std::fprintf(stderr, "cannot write %s\n", json_path.c_str());
      return 1;
    }
  }
  return failures == 0 ? 0 : 1;
}
