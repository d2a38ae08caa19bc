#pragma once
// Plain core-side types shared by the simulator and the controller cores. They mirror the IDL
// messages in idl/ but carry no middleware dependency; each process converts at its DDS boundary.
// Units are SI, angles in radians, world frame W: z up, x forward.

#include <array>
#include <cstdint>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace stork {

/// Actuated joints of the Stork biped, in message order.
inline constexpr int kNumJoints = 10;
/// Feet, indexed by Foot.
inline constexpr int kNumFeet = 2;

enum class Foot : int { kLeft = 0, kRight = 1 };

/// Joint names in message order (the URDF's names).
inline constexpr std::array<const char*, kNumJoints> kJointNames = {
    "left_hip_yaw",  "left_hip_roll",  "left_hip_pitch",  "left_knee",  "left_ankle_pitch",
    "right_hip_yaw", "right_hip_roll", "right_hip_pitch", "right_knee", "right_ankle_pitch"};
/// Foot link names, indexed by Foot.
inline constexpr std::array<const char*, kNumFeet> kFootLinkNames = {"left_foot", "right_foot"};
inline constexpr const char* kBaseLinkName = "torso";

using JointVector = Eigen::Matrix<double, kNumJoints, 1>;

/// Control tick index and simulation time of that tick.
struct TickStamp {
  std::uint64_t tick = 0;
  std::int64_t stamp_ns = 0;
};

/// Force [N] and torque [N m]; frame and reference point given where used.
struct Wrench {
  Eigen::Vector3d force = Eigen::Vector3d::Zero();
  Eigen::Vector3d torque = Eigen::Vector3d::Zero();
};

/// What the robot's sensors report for one tick (mirrors msg::SensorData).
struct SensorSample {
  TickStamp stamp;
  JointVector joint_position = JointVector::Zero();  ///< [rad]
  JointVector joint_velocity = JointVector::Zero();  ///< [rad/s]
  JointVector joint_torque = JointVector::Zero();    ///< applied during the previous tick [N m]
  Eigen::Quaterniond imu_orientation = Eigen::Quaterniond::Identity();  ///< torso T in W
  Eigen::Vector3d imu_angular_velocity = Eigen::Vector3d::Zero();       ///< in T [rad/s]
  Eigen::Vector3d imu_linear_acceleration = Eigen::Vector3d::Zero();    ///< specific force in T [m/s^2]
  /// Ground wrench on each foot, in the foot frame F, about F's origin (ankle axis).
  std::array<Wrench, kNumFeet> foot_wrench{};
};

/// Joint torques for one tick (mirrors msg::JointCommand). stamp is that of the sensor sample used.
struct TorqueCommand {
  TickStamp stamp;
  JointVector torque = JointVector::Zero();  ///< [N m]
};

/// Floating-base state: base pose and twist plus joints (mirrors msg::RobotState and the
/// kinematic part of msg::GroundTruth). Base twist is expressed in W (see docs/conventions.md).
struct FloatingBaseState {
  TickStamp stamp;
  Eigen::Vector3d base_position = Eigen::Vector3d::Zero();                 ///< p_WT [m]
  Eigen::Quaterniond base_orientation = Eigen::Quaterniond::Identity();    ///< R_WT
  Eigen::Vector3d base_linear_velocity = Eigen::Vector3d::Zero();          ///< v_WT in W [m/s]
  Eigen::Vector3d base_angular_velocity = Eigen::Vector3d::Zero();         ///< w_WT in W [rad/s]
  JointVector joint_position = JointVector::Zero();                        ///< [rad]
  JointVector joint_velocity = JointVector::Zero();                        ///< [rad/s]
};

}  // namespace stork
