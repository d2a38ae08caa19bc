// sim_step_us: cost of one 1 ms simulator tick (ApplyCommand + Step + Sense/Truth) with the robot
// standing in double support under a joint PD hold, both soles in contact.
//
//   bench_sim [--json FILE] [--config sim.yaml] [--seconds S]

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <string>
#include <vector>

#include <time.h>

#include "sim/simulator.h"

namespace {

double ThreadCpuUs() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return 1e6 * static_cast<double>(ts.tv_sec) + 1e-3 * static_cast<double>(ts.tv_nsec);
}

double Percentile(std::vector<double> v, double p) {
  std::sort(v.begin(), v.end());
  const std::size_t i = static_cast<std::size_t>(p * static_cast<double>(v.size() - 1) + 0.5);
  return v[std::min(i, v.size() - 1)];
}

int DoMain(int argc, char** argv) {
  std::string json, config_path = std::string(STORK_SOURCE_DIR) + "/deploy/config/sim.yaml";
  double seconds = 3.0;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--json" && i + 1 < argc) {
      json = argv[++i];
    } else if (a == "--config" && i + 1 < argc) {
      config_path = argv[++i];
    } else if (a == "--seconds" && i + 1 < argc) {
      seconds = std::stod(argv[++i]);
    } else {
      std::fprintf(stderr, "usage: bench_sim [--json FILE] [--config sim.yaml] [--seconds S]\n");
      return a == "--help" ? 0 : 2;
    }
  }
  const stork::sim::SimConfig cfg = stork::sim::LoadSimConfig(config_path);
  stork::sim::Simulator sim(cfg);
  const int ticks = static_cast<int>(seconds / cfg.control_period);
  std::vector<double> us, cpu_us;
  us.reserve(static_cast<std::size_t>(ticks));
  cpu_us.reserve(static_cast<std::size_t>(ticks));
  const Eigen::Vector3d com0 = sim.Truth().com_position;
  double max_drift = 0.0;
  const std::uint64_t steps0 = sim.integrator_steps();
  for (int k = 0; k < ticks; ++k) {
    const double c0 = ThreadCpuUs();
    const auto t0 = std::chrono::steady_clock::now();
    const stork::SensorSample& s = sim.Sense();
    const stork::JointVector tau =
        stork::sim::StanceHoldTorque(cfg.stance, s.joint_position, s.joint_velocity);
    sim.ApplyCommand(sim.tick(), tau.data(), stork::kNumJoints);
    sim.Step();
    const auto t1 = std::chrono::steady_clock::now();
    us.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
    cpu_us.push_back(ThreadCpuUs() - c0);
    max_drift = std::max(max_drift, (sim.Truth().com_position - com0).norm());
  }
  const double steps_per_tick =
      static_cast<double>(sim.integrator_steps() - steps0) / static_cast<double>(ticks);
  const double p50 = Percentile(us, 0.5), p99 = Percentile(us, 0.99);
  // Thread CPU time per tick: the same cost without the preemption a loaded machine adds.
  const double cpu50 = Percentile(cpu_us, 0.5), cpu99 = Percentile(cpu_us, 0.99);
  const auto& gt = sim.Truth();
  std::printf("sim_step_us_p50 %.1f\nsim_step_us_p99 %.1f\nsim_step_cpu_us_p50 %.1f\n"
              "sim_step_cpu_us_p99 %.1f\n", p50, p99, cpu50, cpu99);
  std::printf("sim_integrator_steps_per_tick %.2f\n", steps_per_tick);
  std::printf("# %d ticks, integrator %s, %d x %d sole spheres; CoM height %.4f m, max CoM drift "
              "%.2f mm, foot normal forces %.1f / %.1f N, alive %d\n",
              ticks, cfg.integrator.method.c_str(), cfg.ground_contact.points_x,
              cfg.ground_contact.points_y, gt.com_position.z(), 1e3 * max_drift,
              gt.foot_normal_force[0], gt.foot_normal_force[1], gt.alive ? 1 : 0);
  if (!json.empty()) {
    std::ofstream out(json);
    out << "{\"sim_step_us_p50\": " << p50 << ", \"sim_step_us_p99\": " << p99
        << ", \"sim_step_cpu_us_p50\": " << cpu50 << ", \"sim_step_cpu_us_p99\": " << cpu99
        << ", \"sim_integrator_steps_per_tick\": " << steps_per_tick << "}\n";
    if (!out) {
      std::fprintf(stderr, "bench_sim: cannot write %s\n", json.c_str());
      return 1;
    }
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return DoMain(argc, argv);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_sim: %s\n", e.what());
    return 1;
  }
}
