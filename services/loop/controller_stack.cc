#include "controller_stack.h"

#include <fstream>

#include "estimator_config.h"
#include "in_process_loop.h"
#include "stand_reference.h"
#include "swing_plan_sampling.h"
#include "planner_config.h"
#include "sim/sim_config.h"

namespace stork::loop {
namespace {

std::string Join(const std::string& dir, const std::string& file) {
  return dir.empty() ? file : dir + "/" + file;
}

}  // namespace

ControllerStack::ControllerStack(const std::string& dir, wbc::Scheme scheme,
                                 const std::optional<wbc::WbcConfig>& wbc_config,
                                 const std::optional<planner::PlannerConfig>& planner_config) {
  const estimator::EstimatorFileConfig est =
      estimator::LoadEstimatorConfig(Join(dir, "estimator.yaml"));
  model_ = dyn::LoadUrdfModel(est.urdf_path, {kJointNames.begin(), kJointNames.end()});
  estimator_ = std::make_unique<estimator::Estimator>(est.estimator, model_);

  wbc::WbcConfig wcfg;
  if (wbc_config) {
    wcfg = *wbc_config;
  } else if (std::ifstream(Join(dir, "wbc.yaml")).good()) {
    wcfg = wbc::LoadWbcConfig(Join(dir, "wbc.yaml"));
  } else {
    wcfg = wbc::DefaultWbcConfig(sim::LoadSimConfig(Join(dir, "sim.yaml")).urdf_path);
  }
  wcfg.scheme = scheme;
  wbc_ = std::make_unique<wbc::WholeBodyController>(wcfg);

  if (scheme == wbc::Scheme::kTpmpc) {
    planner::PlannerConfig pcfg =
        planner_config ? *planner_config : planner::LoadPlannerConfig(Join(dir, "planner.yaml"));
    // The planner's CoM reference must be the WBC's: the same stance foot and CoM target.
    planner::ApplyStandReference(wcfg, pcfg);
    planner_ = std::make_unique<planner::SwingPlanner>(pcfg);
  }
  Reset();
}

ControllerStack::~ControllerStack() = default;

void ControllerStack::Reset() {
  estimator_->Reset();
  wbc_->Reset();
  estimate_ = nullptr;
  mpc_time_us_ = 0.0;
  last_plan_ = nullptr;
}

bool ControllerStack::planner_in_hold() const {
  return planner_ && planner_->phase() == planner::StancePhase::kHold;
}

const wbc::WbcOutput& ControllerStack::Step(const SensorSample& sense,
                                            const FloatingBaseState* perfect_state) {
  // SensorData k -> RobotState k.
  const estimator::RobotStateEstimate& est =
      perfect_state ? estimator_->UpdatePerfect(*perfect_state, sense) : estimator_->Update(sense);
  estimate_ = &est;
  // -> SwingPlan k.
  const planner::SwingPlanResult* plan = nullptr;
  wbc::SwingReference ref;
  mpc_time_us_ = 0.0;
  if (planner_) {
    planner::PlannerInput in;
    in.state = est.state;
    in.foot_contact = est.foot_contact;
    in.com_position = est.com_position;
    plan = &planner_->Step(in);
    mpc_time_us_ = plan->solve_time_us;
    if (plan->valid) {
      ref = SampleSwingPlan(*plan, wbc_->config().plan_lookahead);
    } else {
      plan = nullptr;
    }
  }
  last_plan_ = plan;
  last_ref_ = ref;
  // -> JointCommand k.
  return wbc_->Step(est.state, plan ? &ref : nullptr, !est.valid);
}

}  // namespace stork::loop
