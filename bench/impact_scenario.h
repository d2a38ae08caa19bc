#pragma once
// A recorded ball-impact scenario for the controller benchmarks (bench_wbc, bench_planner).
//
// RecordImpactScenario runs the in-process closed loop (simulator -> estimator -> planner -> WBC
// cores, one call each per 1 ms tick, in the order of stork_loop's InProcessLoop and the DDS
// lockstep pipeline) from the double-support start through the one-foot stance and a ball hit,
// and keeps, per tick, what each controller core was given: the RobotState (planner and WBC
// input) and the swing reference sampled from the plan (WBC input), plus the command the WBC
// produced. A benchmark then replays these inputs into a fresh core and times it, so that its
// figures are over a real impact scenario but measure the core alone (no simulator in the way).
// `CheckAgainstLoop` compares the recorded command stream with InProcessLoop's (bit for bit).

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sched.h>
#include <sys/mman.h>
#include <cstdint>
#include <ctime>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "estimator.h"
#include "estimator_config.h"
#include "in_process_loop.h"
#include "planner_config.h"
#include "sim/sim_config.h"
#include "sim/simulator.h"
#include "stand_reference.h"
#include "swing_plan_sampling.h"
#include "swing_planner.h"
#include "wbc_config.h"
#include "whole_body_controller.h"

namespace stork::bench {

struct ScenarioSpec {
  std::string config_dir;  ///< sim.yaml, estimator.yaml, planner.yaml, wbc.yaml
  wbc::Scheme scheme = wbc::Scheme::kTpmpc;
  bool kalman_filter = false;
  double ball_mass = 4.5;  ///< [kg]
  sim::BallFrom from = sim::BallFrom::kFront;
  double hit_time = 4.0;   ///< ball release [s] (contact ~0.5 s later)
  double duration = 7.0;   ///< [s]
};

struct ScenarioTick {
  double t = 0.0;                       ///< simulated time [s]
  planner::PlannerInput planner_input;  ///< the RobotState as the planner reads it
  bool stale = false;                   ///< the estimate was not valid (WBC safe torque)
  bool has_swing = false;               ///< a swing reference from a valid plan
  wbc::SwingReference swing;
  bool planner_hold = false;            ///< the planner ran the TP-MPC (hold phase)
  wbc::StandPhase phase = wbc::StandPhase::kDoubleSupport;
  JointVector command = JointVector::Zero();  ///< the WBC's torques
};

/// Thread CPU time of each part of the recorded run's ticks, summed [us] (the recording's clock
/// reads add ~1 us a tick; the loop's own run has none).
struct ScenarioCost {
  double sim = 0.0, estimator = 0.0, planner = 0.0, wbc = 0.0, total = 0.0;
};

inline double ThreadCpuMicros() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return 1e6 * static_cast<double>(ts.tv_sec) + 1e-3 * static_cast<double>(ts.tv_nsec);
}

struct Scenario {
  ScenarioSpec spec;
  ScenarioCost cost;
  wbc::WbcConfig wbc_config;
  planner::PlannerConfig planner_config;
  std::vector<ScenarioTick> ticks;
  bool alive = true;
  double impulse = 0.0;       ///< [N s]
  double contact_time = -1.0; ///< [s]
};

inline std::string ScenarioName(const ScenarioSpec& s) {
  return std::string(wbc::ToString(s.scheme)) + ", " + (s.kalman_filter ? "kf" : "perfect") +
         ", " + (s.from == sim::BallFrom::kFront ? "front" : "side") + " ball " +
         std::to_string(s.ball_mass).substr(0, 4) + " kg released at " +
         std::to_string(s.hit_time).substr(0, 4) + " s";
}

inline Scenario RecordImpactScenario(const ScenarioSpec& spec) {
  Scenario sc;
  sc.spec = spec;
  const std::string& dir = spec.config_dir;
  const sim::SimConfig sim_config = sim::LoadSimConfig(dir + "/sim.yaml");
  sim::Simulator sim(sim_config);
  const estimator::EstimatorFileConfig est_cfg = estimator::LoadEstimatorConfig(dir + "/estimator.yaml");
  const dyn::Model est_model =
      dyn::LoadUrdfModel(est_cfg.urdf_path, {kJointNames.begin(), kJointNames.end()});
  estimator::Estimator est(est_cfg.estimator, est_model);
  sc.wbc_config = wbc::LoadWbcConfig(dir + "/wbc.yaml");
  sc.wbc_config.scheme = spec.scheme;
  wbc::WholeBodyController wbc(sc.wbc_config);
  std::unique_ptr<planner::SwingPlanner> planner;
  if (spec.scheme == wbc::Scheme::kTpmpc) {
    sc.planner_config = planner::LoadPlannerConfig(dir + "/planner.yaml");
    planner::ApplyStandReference(sc.wbc_config, sc.planner_config);  // as the loop does
    planner = std::make_unique<planner::SwingPlanner>(sc.planner_config);
  }
  const double period = sim_config.control_period;
  const auto n = static_cast<std::size_t>(std::llround(spec.duration / period));
  sc.ticks.reserve(n);
  const double lookahead = sc.wbc_config.plan_lookahead;
  bool ball_started = false;
  for (std::size_t k = 0; k < n; ++k) {
    ScenarioTick rec;
    rec.t = sim.time();
    if (!ball_started && rec.t >= spec.hit_time) {
      sim::BallSpec b;
      b.mass = spec.ball_mass;
      b.from = spec.from;
      const sim::DisturbanceOutcome o = sim.StartBall(b);
      if (o.state == sim::DisturbanceState::kRejected) {
        throw std::runtime_error("ball rejected: " + o.message);
      }
      ball_started = true;
    }
    const double c0 = ThreadCpuMicros();
    const SensorSample& sense = sim.Sense();
    const estimator::RobotStateEstimate& e =
        spec.kalman_filter ? est.Update(sense) : est.UpdatePerfect(sim.Truth().state, sense);
    rec.planner_input.state = e.state;
    rec.planner_input.foot_contact = e.foot_contact;
    rec.planner_input.com_position = e.com_position;
    rec.stale = !e.valid;
    const double c1 = ThreadCpuMicros();
    if (planner) {
      const planner::SwingPlanResult& plan = planner->Step(rec.planner_input);
      rec.planner_hold = planner->phase() == planner::StancePhase::kHold;
      if (plan.valid) {
        rec.swing = wbc::SampleSwingPlan(plan, lookahead);
        rec.has_swing = true;
      }
    }
    const double c2 = ThreadCpuMicros();
    const wbc::WbcOutput& out =
        wbc.Step(e.state, rec.has_swing ? &rec.swing : nullptr, rec.stale);
    const double c3 = ThreadCpuMicros();
    rec.phase = out.phase;
    rec.command = out.command.torque;
    sim.ApplyCommand(out.command);
    sc.ticks.push_back(rec);
    sim.Step();
    const double c4 = ThreadCpuMicros();
    sc.cost.estimator += c1 - c0;
    sc.cost.planner += c2 - c1;
    sc.cost.wbc += c3 - c2;
    sc.cost.sim += c4 - c3;
    sc.cost.total += c4 - c0;
    if (!sim.verdict().alive) break;
  }
  sc.alive = sim.verdict().alive;
  if (const auto& d = sim.CurrentDisturbance()) {
    sc.impulse = d->impulse_norm;
    sc.contact_time = d->contact_start_time;
    if (d->done && !d->survived) sc.alive = false;
  }
  return sc;
}

/// Number of ticks whose recorded command differs from InProcessLoop's on the same scenario
/// (0: the recording is the in-process loop's run), or -1 if the lengths differ.
inline long CheckAgainstLoop(const Scenario& sc) {
  loop::LoopOptions o;
  o.config_dir = sc.spec.config_dir;
  o.scheme = sc.spec.scheme;
  o.kalman_filter = sc.spec.kalman_filter;
  o.ball = true;
  o.ball_mass = sc.spec.ball_mass;
  o.ball_from = sc.spec.from;
  o.hit_time = sc.spec.hit_time;
  o.duration = sc.spec.duration;
  loop::InProcessLoop l(o);
  l.set_record_commands(true);
  l.Run();
  const std::vector<JointVector>& c = l.commands();
  if (c.size() != sc.ticks.size()) return -1;
  long diff = 0;
  for (std::size_t k = 0; k < c.size(); ++k) {
    if (c[k] != sc.ticks[k].command) ++diff;
  }
  return diff;
}

/// The two recorded runs both benchmarks replay: a front ball and a side ball, TP-MPC, perfect
/// state. Throws what RecordImpactScenario throws (ConfigError for a bad config).
inline std::vector<Scenario> RecordFrontAndSide(const std::string& config_dir, double front_mass,
                                                double side_mass, double hit_time, double duration) {
  std::vector<Scenario> scenarios;
  for (int s = 0; s < 2; ++s) {
    ScenarioSpec spec;
    spec.config_dir = config_dir;
    spec.scheme = wbc::Scheme::kTpmpc;
    spec.from = s == 0 ? sim::BallFrom::kFront : sim::BallFrom::kSide;
    spec.ball_mass = s == 0 ? front_mass : side_mass;
    spec.hit_time = hit_time;
    spec.duration = duration;
    scenarios.push_back(RecordImpactScenario(spec));
  }
  return scenarios;
}

/// Prints one line per scenario (ticks, outcome, impulse, recording vs InProcessLoop) and returns
/// the number of mismatching ticks summed over them (a length mismatch counts 1).
inline long ReportAgainstLoop(const Scenario& sc) {
  const long d = CheckAgainstLoop(sc);
  std::printf("scenario: %s: %zu ticks, %s, impulse %.2f N s; recording vs InProcessLoop: %s\n",
              ScenarioName(sc.spec).c_str(), sc.ticks.size(), sc.alive ? "survived" : "FAILED",
              sc.impulse, d == 0 ? "identical" : (d < 0 ? "different length" : "DIFFERENT"));
  return d == 0 ? 0 : (d < 0 ? 1 : d);
}

/// The CPU the replays are pinned to by default: none (-1). Measured on the 2-vCPU development VM
/// (docs/realtime.md, "Interference"): pinned to CPU 0 the solve max was 79, 110, 1985 and 2124 us
/// in four runs, pinned to CPU 1 1976 and 1238 us, unpinned 987 and 411 us. The max is one
/// hypervisor stall of the vCPU during a solve whichever CPU it runs on, so pinning is left to
/// `--cpu` (bench_planner) for such experiments.
constexpr int kBenchCpu = -1;

/// SCHED_FIFO at a middle priority, locked memory and, for cpu >= 0 (if the machine has it), the
/// calling thread pinned to that CPU for the replay; false if SCHED_FIFO is not permitted.
inline bool EnterRealtime(int cpu = kBenchCpu) {
  sched_param param{};
  param.sched_priority = 50;
  if (sched_setscheduler(0, SCHED_FIFO, &param) != 0) return false;
  mlockall(MCL_CURRENT | MCL_FUTURE);
  if (cpu >= 0 && cpu < CPU_SETSIZE) {
    cpu_set_t set;
    CPU_ZERO(&set);
    CPU_SET(cpu, &set);
    sched_setaffinity(0, sizeof set, &set);  // a CPU that does not exist: refused, left unpinned
  }
  return true;
}

/// Nearest-rank percentile p in [0, 1] (0 for an empty sample).
inline double Percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const auto rank = static_cast<std::size_t>(std::ceil(p * static_cast<double>(v.size())));
  return v[std::min(v.size() - 1, rank == 0 ? 0 : rank - 1)];
}

}  // namespace stork::bench
