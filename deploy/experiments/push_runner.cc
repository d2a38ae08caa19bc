// stork-exp-push: one push experiment in the in-process loop. The tick is the one of
// services/loop/in_process_loop.cc (SensorData k -> RobotState k -> SwingPlan k -> JointCommand k,
// applied at tick k), with a constant-force push on the torso (sim::PushSpec) instead of the ball;
// stork-loop has no push option and its files belong to the loop's owner. Writes the same summary
// keys as stork-loop --json for the fields the experiments use.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "estimator.h"
#include "estimator_config.h"
#include "in_process_loop.h"
#include "planner_config.h"
#include "sim/simulator.h"
#include "swing_planner.h"
#include "whole_body_controller.h"

namespace {

using namespace stork;

double Percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0.0;
  const std::size_t k = std::min(v.size() - 1, static_cast<std::size_t>(p * static_cast<double>(v.size())));
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
  return v[k];
}

int DoMain(int argc, char** argv) {
  CLI::App app{"stork-exp-push: in-process loop with a push on the torso"};
  std::string scheme = "tpmpc", estimator = "perfect", from = "front", json, dir = "deploy/config";
  double force = 100.0, push_duration = 0.1, push_time = 6.0, duration = 10.0, height = 0.8;
  app.add_option("--scheme", scheme)->check(CLI::IsMember({"tpmpc", "wbc-only"}));
  app.add_option("--estimator", estimator)->check(CLI::IsMember({"kf", "perfect"}));
  app.add_option("--from", from, "front: force along -x; side: along -y (as the ball)")
      ->check(CLI::IsMember({"front", "side"}));
  app.add_option("--force", force, "[N]")->check(CLI::NonNegativeNumber);
  app.add_option("--push-duration", push_duration, "[s]")->check(CLI::PositiveNumber);
  app.add_option("--push-time", push_time, "push start [s]")->check(CLI::NonNegativeNumber);
  app.add_option("--height", height, "application point height above the ground at push start [m]");
  app.add_option("--duration", duration, "simulated time [s]")->check(CLI::PositiveNumber);
  app.add_option("--config-dir", dir);
  app.add_option("--json", json);
  CLI11_PARSE(app, argc, argv);

  // Same construction as InProcessLoop.
  const sim::SimConfig scfg = sim::LoadSimConfig(dir + "/sim.yaml");
  sim::Simulator simulator(scfg);
  const estimator::EstimatorFileConfig est_cfg = estimator::LoadEstimatorConfig(dir + "/estimator.yaml");
  const dyn::Model model = dyn::LoadUrdfModel(est_cfg.urdf_path, {kJointNames.begin(), kJointNames.end()});
  estimator::Estimator est(est_cfg.estimator, model);
  wbc::WbcConfig wcfg = std::ifstream(dir + "/wbc.yaml").good() ? wbc::LoadWbcConfig(dir + "/wbc.yaml")
                                                                : wbc::DefaultWbcConfig(scfg.urdf_path);
  wcfg.scheme = wbc::ParseScheme(scheme);
  wbc::WholeBodyController wbc(wcfg);
  std::unique_ptr<planner::SwingPlanner> planner;
  if (wcfg.scheme == wbc::Scheme::kTpmpc) {
    planner::PlannerConfig pcfg = planner::LoadPlannerConfig(dir + "/planner.yaml");
    const double side = wcfg.stand.stance == Foot::kLeft ? 1.0 : -1.0;
    pcfg.tpmpc.stance = wcfg.stand.stance;
    pcfg.reference.sole_centre_in_foot =
        Eigen::Vector3d(wcfg.contact.sole_centre_x + wcfg.stand.com_offset.x(),
                        -side * wcfg.stand.com_offset.y(), -wcfg.contact.sole_depth);
    pcfg.reference.com_height = wcfg.stand.com_offset.z();
    planner = std::make_unique<planner::SwingPlanner>(pcfg);
  }
  const bool kf = estimator == "kf";
  simulator.Reset();
  est.Reset();
  wbc.Reset();

  const double period = scfg.control_period;
  const auto n = static_cast<std::uint64_t>(std::llround(duration / period));
  std::vector<double> wbc_us, mpc_us;
  bool pushed = false;
  double one_foot = -1.0, max_exc = 0.0, last_out = -1.0;
  const auto wall0 = std::chrono::steady_clock::now();
  for (std::uint64_t k = 0; k < n; ++k) {
    const double t = simulator.time();
    const sim::GroundTruthSample& truth = simulator.Truth();
    if (!pushed && t >= push_time) {
      sim::PushSpec p;
      p.force = force;
      p.duration = push_duration;
      p.direction = from == "side" ? -Eigen::Vector3d::UnitY() : -Eigen::Vector3d::UnitX();
      p.body = "torso";
      // The point of the torso `height` above the ground, on its frame's vertical (as the ball).
      const Eigen::Vector3d offset_W(0.0, 0.0, height - truth.state.base_position.z());
      p.point = truth.state.base_orientation.conjugate() * offset_W;
      const sim::DisturbanceOutcome o = simulator.StartPush(p);
      if (o.state == sim::DisturbanceState::kRejected) {
        std::cerr << "stork-exp-push: push rejected: " << o.message << "\n";
        return 2;
      }
      pushed = true;
    }
    const SensorSample& sense = simulator.Sense();
    const estimator::RobotStateEstimate& e = kf ? est.Update(sense) : est.UpdatePerfect(truth.state, sense);
    const planner::SwingPlanResult* plan = nullptr;
    wbc::SwingReference ref;
    if (planner) {
      planner::PlannerInput in;
      in.state = e.state;
      in.foot_contact = e.foot_contact;
      in.com_position = e.com_position;
      plan = &planner->Step(in);
      if (planner->phase() == planner::StancePhase::kHold) mpc_us.push_back(plan->solve_time_us);
      if (plan->valid) {
        ref = loop::SampleSwingPlan(*plan, wbc.config().plan_lookahead);
      } else {
        plan = nullptr;
      }
    }
    const wbc::WbcOutput& out = wbc.Step(e.state, plan ? &ref : nullptr, !e.valid);
    wbc_us.push_back(out.solve_time_us);
    simulator.ApplyCommand(out.command);
    if (truth.one_foot_phase && one_foot < 0.0) one_foot = t;
    const auto& dist = simulator.CurrentDisturbance();
    if (dist && dist->contact_start_time >= 0.0) {
      max_exc = std::max(max_exc, truth.com_excursion);
      if (truth.com_excursion > 0.01) last_out = t;
    }
    try {
      simulator.Step();
    } catch (const std::exception& ex) {
      std::cerr << "stork-exp-push: simulator stopped: " << ex.what() << "\n";
      break;
    }
    if (!simulator.verdict().alive) break;
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  const sim::Verdict& verdict = simulator.verdict();
  bool survived = verdict.alive;
  std::string failure = sim::ToString(verdict.failure);
  double impulse = 0.0, peak = 0.0, contact = -1.0, recovery = -1.0;
  if (const auto& dist = simulator.CurrentDisturbance()) {
    impulse = dist->impulse_norm;
    peak = dist->peak_force;
    contact = dist->contact_start_time;
    if (dist->done && !dist->survived) {
      survived = false;
      if (failure == "none") failure = sim::ToString(dist->failure);
    }
    if (contact >= 0.0) recovery = last_out >= 0.0 ? last_out + period - contact : 0.0;
  } else {
    survived = false;
    if (failure == "none") failure = "push_not_started";
  }
  if (one_foot < 0.0 && survived) {
    survived = false;
    failure = "no_one_foot_stance";
  }
  char buf[2048];
  std::snprintf(buf, sizeof buf,
                "{\n  \"survived\": %s,\n  \"failure\": \"%s\",\n  \"failure_time\": %.6g,\n"
                "  \"one_foot_time\": %.6g,\n  \"impulse\": %.9g,\n  \"peak_force\": %.9g,\n"
                "  \"contact_time\": %.6g,\n  \"max_com_excursion\": %.9g,\n  \"recovery_time\": %.6g,\n"
                "  \"simulated_s\": %.6g,\n  \"wall_s\": %.6g,\n  \"wbc_us_p50\": %.6g,\n"
                "  \"wbc_us_p99\": %.6g,\n  \"wbc_us_max\": %.6g,\n  \"mpc_us_p50\": %.6g,\n"
                "  \"mpc_us_p99\": %.6g,\n  \"mpc_us_max\": %.6g,\n  \"force\": %.6g,\n"
                "  \"push_duration\": %.6g\n}\n",
                survived ? "true" : "false", failure.c_str(), verdict.failure_time, one_foot, impulse,
                peak, contact, max_exc, recovery, simulator.time(), wall, Percentile(wbc_us, 0.5),
                Percentile(wbc_us, 0.99),
                wbc_us.empty() ? 0.0 : *std::max_element(wbc_us.begin(), wbc_us.end()),
                Percentile(mpc_us, 0.5), Percentile(mpc_us, 0.99),
                mpc_us.empty() ? 0.0 : *std::max_element(mpc_us.begin(), mpc_us.end()), force,
                push_duration);
  std::cout << buf;
  if (!json.empty()) std::ofstream(json) << buf;
  return survived ? 0 : 3;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return DoMain(argc, argv);
  } catch (const std::exception& e) {
    std::cerr << "stork-exp-push: " << e.what() << "\n";
    return 1;
  }
}
