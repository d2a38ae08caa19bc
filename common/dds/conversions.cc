#include "dds/conversions.h"

#include <cmath>

namespace stork::dds {
namespace {

JointVector ToJoints(const std::array<double, kNumJoints>& a) {
  return Eigen::Map<const JointVector>(a.data());
}

void FromJoints(const JointVector& v, std::array<double, kNumJoints>& a) {
  Eigen::Map<JointVector>(a.data()) = v;
}

}  // namespace

bool RejectNonFinite(const std::string& field, RejectionCounter& counter) {
  ++counter.non_finite;
  counter.last_field = field;
  return false;
}

bool CheckFinite(double v, const char* field, RejectionCounter& counter) {
  return std::isfinite(v) ? true : RejectNonFinite(field, counter);
}

bool CheckFinite(const stork::msg::Vector3& v, const char* field, RejectionCounter& counter) {
  if (std::isfinite(v.x()) && std::isfinite(v.y()) && std::isfinite(v.z())) return true;
  return RejectNonFinite(field, counter);
}

bool CheckQuaternion(const stork::msg::Quaternion& q, const char* field, Eigen::Quaterniond& out,
                     RejectionCounter& counter) {
  if (!(std::isfinite(q.w()) && std::isfinite(q.x()) && std::isfinite(q.y()) &&
        std::isfinite(q.z()))) {
    return RejectNonFinite(field, counter);
  }
  const Eigen::Quaterniond e(q.w(), q.x(), q.y(), q.z());
  if (std::abs(e.norm() - 1.0) > kUnitQuaternionTolerance) {
    ++counter.non_unit_quaternion;
    counter.last_field = field;
    return false;
  }
  // Within tolerance the quaternion is passed on bit for bit: renormalising an already-unit
  // quaternion changes its last bits, and a DDS hop must not change what the cores compute
  // (the lockstep stack is tested to reproduce the in-process loop exactly).
  out = e;
  return true;
}

void ToMsg(const TickStamp& in, stork::msg::MsgHeader& out) {
  out.tick(in.tick);
  out.stamp_ns(in.stamp_ns);
}

TickStamp FromMsg(const stork::msg::MsgHeader& in) {
  TickStamp s;
  s.tick = in.tick();
  s.stamp_ns = in.stamp_ns();
  return s;
}

void ToMsg(const Eigen::Vector3d& in, stork::msg::Vector3& out) {
  out.x(in.x());
  out.y(in.y());
  out.z(in.z());
}

Eigen::Vector3d FromMsg(const stork::msg::Vector3& in) { return {in.x(), in.y(), in.z()}; }

void ToMsg(const Eigen::Quaterniond& in, stork::msg::Quaternion& out) {
  out.w(in.w());
  out.x(in.x());
  out.y(in.y());
  out.z(in.z());
}

bool FromMsg(const stork::msg::SensorData& in, SensorSample& out, RejectionCounter& counter) {
  if (!CheckFinite(in.joint_position(), "joint_position", counter) ||
      !CheckFinite(in.joint_velocity(), "joint_velocity", counter) ||
      !CheckFinite(in.joint_torque(), "joint_torque", counter) ||
      !CheckQuaternion(in.imu().orientation(), "imu.orientation", out.imu_orientation, counter) ||
      !CheckFinite(in.imu().angular_velocity(), "imu.angular_velocity", counter) ||
      !CheckFinite(in.imu().linear_acceleration(), "imu.linear_acceleration", counter)) {
    return false;
  }
  for (int f = 0; f < kNumFeet; ++f) {
    if (!CheckFinite(in.foot_wrench()[f].force(), "foot_wrench.force", counter) ||
        !CheckFinite(in.foot_wrench()[f].torque(), "foot_wrench.torque", counter)) {
      return false;
    }
  }
  out.stamp = FromMsg(in.header());
  out.joint_position = ToJoints(in.joint_position());
  out.joint_velocity = ToJoints(in.joint_velocity());
  out.joint_torque = ToJoints(in.joint_torque());
  out.imu_angular_velocity = FromMsg(in.imu().angular_velocity());
  out.imu_linear_acceleration = FromMsg(in.imu().linear_acceleration());
  for (int f = 0; f < kNumFeet; ++f) {
    out.foot_wrench[f].force = FromMsg(in.foot_wrench()[f].force());
    out.foot_wrench[f].torque = FromMsg(in.foot_wrench()[f].torque());
  }
  return true;
}

bool FromMsg(const stork::msg::JointCommand& in, TorqueCommand& out, RejectionCounter& counter) {
  if (!CheckFinite(in.torque(), "torque", counter)) return false;
  out.stamp = FromMsg(in.header());
  out.torque = ToJoints(in.torque());
  return true;
}

bool FromMsg(const stork::msg::RobotState& in, FloatingBaseState& out, RejectionCounter& counter) {
  if (!CheckFinite(in.base_position(), "base_position", counter) ||
      !CheckQuaternion(in.base_orientation(), "base_orientation", out.base_orientation, counter) ||
      !CheckFinite(in.base_linear_velocity(), "base_linear_velocity", counter) ||
      !CheckFinite(in.base_angular_velocity(), "base_angular_velocity", counter) ||
      !CheckFinite(in.joint_position(), "joint_position", counter) ||
      !CheckFinite(in.joint_velocity(), "joint_velocity", counter)) {
    return false;
  }
  out.stamp = FromMsg(in.header());
  out.base_position = FromMsg(in.base_position());
  out.base_linear_velocity = FromMsg(in.base_linear_velocity());
  out.base_angular_velocity = FromMsg(in.base_angular_velocity());
  out.joint_position = ToJoints(in.joint_position());
  out.joint_velocity = ToJoints(in.joint_velocity());
  return true;
}

void ToMsg(const SensorSample& in, stork::msg::SensorData& out) {
  ToMsg(in.stamp, out.header());
  FromJoints(in.joint_position, out.joint_position());
  FromJoints(in.joint_velocity, out.joint_velocity());
  FromJoints(in.joint_torque, out.joint_torque());
  ToMsg(in.imu_orientation, out.imu().orientation());
  ToMsg(in.imu_angular_velocity, out.imu().angular_velocity());
  ToMsg(in.imu_linear_acceleration, out.imu().linear_acceleration());
  for (int f = 0; f < kNumFeet; ++f) {
    ToMsg(in.foot_wrench[f].force, out.foot_wrench()[f].force());
    ToMsg(in.foot_wrench[f].torque, out.foot_wrench()[f].torque());
  }
}

void ToMsg(const TorqueCommand& in, stork::msg::JointCommand& out) {
  ToMsg(in.stamp, out.header());
  FromJoints(in.torque, out.torque());
}

void ToMsg(const FloatingBaseState& in, stork::msg::RobotState& out) {
  ToMsg(in.stamp, out.header());
  ToMsg(in.base_position, out.base_position());
  ToMsg(in.base_orientation, out.base_orientation());
  ToMsg(in.base_linear_velocity, out.base_linear_velocity());
  ToMsg(in.base_angular_velocity, out.base_angular_velocity());
  FromJoints(in.joint_position, out.joint_position());
  FromJoints(in.joint_velocity, out.joint_velocity());
}

}  // namespace stork::dds
