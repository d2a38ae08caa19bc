#include "swing_planner.h"

#include <string>
#include <vector>

namespace stork::planner {
namespace {

dyn::Model LoadModel(const std::string& urdf) {
  return dyn::LoadUrdfModel(urdf, std::vector<std::string>(kJointNames.begin(), kJointNames.end()));
}

Foot Other(Foot foot) { return foot == Foot::kLeft ? Foot::kRight : Foot::kLeft; }

bool Finite(const FloatingBaseState& s) {
  return s.base_position.allFinite() && s.base_orientation.coeffs().allFinite() &&
         s.base_linear_velocity.allFinite() && s.base_angular_velocity.allFinite() &&
         s.joint_position.allFinite() && s.joint_velocity.allFinite();
}

}  // namespace

PlannerConfig SwingPlanner::Resolve(PlannerConfig config, const dyn::Model& model) {
  if (config.model_from_urdf) ModelParamsFromUrdf(model, config.tpmpc);
  config.reference.control_period = config.tpmpc.control_period;
  return config;
}

SwingPlanner::SwingPlanner(const PlannerConfig& config)
    : model_(LoadModel(config.urdf)),
      config_(Resolve(config, model_)),
      kinematics_(model_, config_.tpmpc.stance),
      tpmpc_(config_.tpmpc),
      reference_(config_.reference, tpmpc_) {}

const SwingPlanResult& SwingPlanner::Step(const PlannerInput& input) {
  const bool finite = Finite(input.state) && input.com_position.allFinite();
  if (finite) {
    particles_ = kinematics_.Compute(input.state);
  } else {
    // Leave the kinematics alone; the TP-MPC reports the non-finite state as invalid input.
    particles_.p_b.setConstant(std::numeric_limits<double>::quiet_NaN());
    return tpmpc_.Plan(particles_, reference_.reference());
  }
  Eigen::Vector3d offset = Eigen::Vector3d::Zero();
  if (config_.use_com_offset) {
    offset = input.com_position - (tpmpc_.C() * particles_.x() + tpmpc_.D(particles_));
  }
  const Foot swing = Other(config_.tpmpc.stance);
  const bool swing_contact = input.foot_contact[static_cast<std::size_t>(swing)];
  if (reference_.Update(particles_, swing_contact, offset) == StancePhase::kHold) {
    return tpmpc_.Plan(particles_, reference_.reference());
  }
  return tpmpc_.Hold(particles_, reference_.reference());
}

}  // namespace stork::planner
