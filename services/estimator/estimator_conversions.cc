#include "estimator_conversions.h"

namespace stork::estimator {

stork::msg::EstimatorMode ToMsg(EstimatorMode mode) {
  return mode == EstimatorMode::kPerfect ? stork::msg::ESTIMATOR_PERFECT
                                         : stork::msg::ESTIMATOR_KF;
}

void ToMsg(const RobotStateEstimate& in, stork::msg::RobotState& out) {
  stork::dds::ToMsg(in.state, out);  // header (tick, stamp) and the kinematic fields
  out.mode(ToMsg(in.mode));
  stork::dds::ToMsg(in.com_position, out.com_position());
  stork::dds::ToMsg(in.com_velocity, out.com_velocity());
  for (std::size_t f = 0; f < kNumFeet; ++f) {
    out.foot_contact()[f] = in.foot_contact[f];
    out.foot_normal_force()[f] = in.foot_normal_force[f];
  }
}

bool FromMsg(const stork::msg::GroundTruth& in, FloatingBaseState& out,
             stork::dds::RejectionCounter& counter) {
  using stork::dds::CheckFinite;
  using stork::dds::CheckQuaternion;
  if (!CheckFinite(in.base_position(), "base_position", counter) ||
      !CheckQuaternion(in.base_orientation(), "base_orientation", out.base_orientation, counter) ||
      !CheckFinite(in.base_linear_velocity(), "base_linear_velocity", counter) ||
      !CheckFinite(in.base_angular_velocity(), "base_angular_velocity", counter) ||
      !CheckFinite(in.joint_position(), "joint_position", counter) ||
      !CheckFinite(in.joint_velocity(), "joint_velocity", counter)) {
    return false;
  }
  out.stamp = stork::dds::FromMsg(in.header());
  out.base_position = stork::dds::FromMsg(in.base_position());
  out.base_linear_velocity = stork::dds::FromMsg(in.base_linear_velocity());
  out.base_angular_velocity = stork::dds::FromMsg(in.base_angular_velocity());
  out.joint_position = Eigen::Map<const JointVector>(in.joint_position().data());
  out.joint_velocity = Eigen::Map<const JointVector>(in.joint_velocity().data());
  return true;
}

}  // namespace stork::estimator
