// bench_planner: TP-MPC solve time (services/planner/tpmpc.h) over an impact scenario.
//
// Until a recorded full-robot impact scenario exists, the scenario is the closed loop of the
// three-particle model itself at 1 kHz (u_0 applied each tick): the one-foot hold of
// deploy/config/planner.yaml, a ball-like impulse on the torso at t = 0.5 s (a constant force over
// 10 ms), 3 s in all. The solve time is SwingPlanResult::solve_time_us: building g and the bounds,
// the QP solve and the rollout, i.e. everything Plan() does (wall time). Like a real-time
// controller thread the benchmark runs under SCHED_FIFO with its memory locked when it may
// (--no-realtime to not try); on 2 shared cores the tail is otherwise other processes' time.
//
//   bench_planner [--json FILE] [--config FILE] [--impulse NS] [--direction front|side]
//                 [--no-realtime]

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

#include <sched.h>
#include <sys/mman.h>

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

// SCHED_FIFO at a middle priority and locked memory; false if not permitted.
bool EnterRealtime() {
  sched_param param{};
  param.sched_priority = 50;
  if (sched_setscheduler(0, SCHED_FIFO, &param) != 0) return false;
  mlockall(MCL_CURRENT | MCL_FUTURE);
  return true;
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
  bool no_realtime = false;
  app.add_flag("--no-realtime", no_realtime, "do not try SCHED_FIFO");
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
  std::vector<double> solve_us;
  solve_us.reserve(static_cast<std::size_t>(ticks));
  const bool realtime = !no_realtime && EnterRealtime();
  int max_iterations = 0, failures = 0, active_ticks = 0;
  double max_com_error = 0.0, max_swing = 0.0, recovered_at = -1.0;
  for (int i = 0; i < ticks; ++i) {
    const double t = i * kPlantDt;
    reference.Update(x, false, Vector3d::Zero());
    const auto& plan = planner.Plan(x, reference.reference());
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
    const double com_error = (com - reference.reference().p_com).norm();
    max_com_error = std::max(max_com_error, com_error);
    max_swing = std::max(max_swing, (x.p_sw - reference.reference().p_sw).norm());
    if (t > hit_time && com_error > 0.005) recovered_at = -1.0;
    if (t > hit_time && com_error <= 0.005 && recovered_at < 0.0) recovered_at = t - hit_time;
  }
  double mean = 0.0;
  for (double s : solve_us) mean += s / static_cast<double>(solve_us.size());
  const double p50 = Percentile(solve_us, 0.50), p99 = Percentile(solve_us, 0.99),
               max = Percentile(solve_us, 1.0);

  std::printf("TP-MPC n = %d, dt = %.3f s (%d variables, %d constraints), %s impulse %.1f N s\n",
              p.horizon, p.dt, planner.num_variables(), planner.num_constraints(),
              direction.c_str(), impulse);
  std::printf("solve time [us]: p50 %.2f  p99 %.2f  max %.2f  mean %.2f over %d ticks (%s)\n",
              p50, p99, max, mean, ticks, realtime ? "SCHED_FIFO" : "normal scheduling");
  std::printf("active-set iterations: max %d, ticks with >0: %d; QP failures %d\n", max_iterations,
              active_ticks, failures);
  std::printf("plant: max CoM error %.1f mm, back within 5 mm %.3f s after the hit, max swing "
              "excursion %.1f mm\n",
              1e3 * max_com_error, recovered_at, 1e3 * max_swing);
  if (!json_path.empty()) {
    std::ofstream out(json_path);
    out << "{\"tpmpc_solve_us_p50\": " << p50 << ", \"tpmpc_solve_us_p99\": " << p99
        << ", \"tpmpc_solve_us_max\": " << max << ", \"tpmpc_solve_us_mean\": " << mean
        << ", \"tpmpc_bench_sched_fifo\": " << (realtime ? 1 : 0)
        << ", \"tpmpc_qp_iterations_max\": " << max_iterations
        << ", \"tpmpc_qp_failures\": " << failures << "}\n";
    if (!out) {
      std::fprintf(stderr, "cannot write %s\n", json_path.c_str());
      return 1;
    }
  }
  return failures == 0 ? 0 : 1;
}
