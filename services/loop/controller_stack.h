#pragma once
// The controller side of one 1 ms tick, the single copy used by the in-process loop (stork-loop,
// pushes included), the golden recording and its replay (tests/integration/test_golden_replay.cc):
//   SensorData k -> estimator -> RobotState k -> planner (TP-MPC) -> SwingPlan k -> WBC ->
//   JointCommand k,
// in the order of the DDS lockstep pipeline. No middleware, no allocation per tick.

#include <memory>
#include <optional>
#include <string>

#include "estimator.h"
#include "swing_planner.h"
#include "whole_body_controller.h"

namespace stork::loop {

class ControllerStack {
 public:
  /// Loads estimator.yaml, wbc.yaml (or the default WBC config for sim.yaml's URDF) and, for the
  /// TP-MPC scheme, planner.yaml from `config_dir`; `wbc_config` / `planner_config` replace the
  /// files (sweeps, tests). The planner's CoM reference is tied to the WBC's (stance foot, target).
  ControllerStack(const std::string& config_dir, wbc::Scheme scheme,
                  const std::optional<wbc::WbcConfig>& wbc_config = std::nullopt,
                  const std::optional<planner::PlannerConfig>& planner_config = std::nullopt);
  ~ControllerStack();

  /// Estimator and WBC forget everything (the planner is not reset).
  void Reset();

  /// One tick. `perfect_state` null: the Kalman filter on `sense`; otherwise that state goes
  /// through the estimator's perfect-state path (contacts still from `sense`).
  const wbc::WbcOutput& Step(const SensorSample& sense,
                             const FloatingBaseState* perfect_state = nullptr);

  const estimator::RobotStateEstimate& estimate() const { return *estimate_; }
  /// The last tick's TP-MPC solve time [us] (0 without planner).
  double mpc_time_us() const { return mpc_time_us_; }
  /// Whether the last tick's planner was in its hold (one-foot) phase.
  bool planner_in_hold() const;
  bool has_planner() const { return planner_ != nullptr; }
  const wbc::WholeBodyController& wbc() const { return *wbc_; }
  /// The last tick's SwingPlan (null without planner or before the first valid plan).
  const planner::SwingPlanResult* last_plan() const { return last_plan_; }
  /// The planner core (null for wbc-only).
  const planner::SwingPlanner* planner() const { return planner_.get(); }
  /// The swing reference sampled from it for the WBC (zero without a plan).
  const wbc::SwingReference& last_swing_reference() const { return last_ref_; }

 private:
  dyn::Model model_;
  std::unique_ptr<estimator::Estimator> estimator_;
  std::unique_ptr<planner::SwingPlanner> planner_;
  std::unique_ptr<wbc::WholeBodyController> wbc_;
  const estimator::RobotStateEstimate* estimate_ = nullptr;
  double mpc_time_us_ = 0.0;
  const planner::SwingPlanResult* last_plan_ = nullptr;
  wbc::SwingReference last_ref_;
};

}  // namespace stork::loop
