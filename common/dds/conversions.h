#pragma once
// The one place where shared IDL messages become core types (common/types/robot_types.h) and back.
// Inputs are checked: a message with a non-finite number or a non-unit quaternion is rejected and
// counted, so no core ever sees NaN from the wire. Outputs are converted as they are.

#include <array>
#include <cmath>
#include <cstdint>
#include <string>

#include <joint_command.h>
#include <robot_state.h>
#include <sensor_data.h>

#include "types/robot_types.h"

namespace stork::dds {

/// Largest accepted | |q| - 1 | of a received quaternion; accepted ones are renormalised.
inline constexpr double kUnitQuaternionTolerance = 1e-6;

/// Why an input message was rejected.
enum class Rejection { kNone, kNonFinite, kNonUnitQuaternion };

/// Rejection counts of one input stream, and the last reason (for logs and summaries).
struct RejectionCounter {
  std::uint64_t non_finite = 0;
  std::uint64_t non_unit_quaternion = 0;
  std::string last_field;  ///< field of the last rejection, e.g. "joint_position[3]"
  std::uint64_t total() const { return non_finite + non_unit_quaternion; }
};

// ---- Input (message -> core): false = rejected, `out` unspecified, `counter` updated ----------

/// SensorData -> SensorSample (IMU orientation must be a unit quaternion).
bool FromMsg(const stork::msg::SensorData& in, SensorSample& out, RejectionCounter& counter);
/// JointCommand -> TorqueCommand (every torque finite).
bool FromMsg(const stork::msg::JointCommand& in, TorqueCommand& out, RejectionCounter& counter);
/// RobotState -> FloatingBaseState (the kinematic part; base orientation a unit quaternion).
bool FromMsg(const stork::msg::RobotState& in, FloatingBaseState& out, RejectionCounter& counter);

// ---- Output (core -> message); header.sent_ns is left for the Writer to stamp ---------------

void ToMsg(const SensorSample& in, stork::msg::SensorData& out);
void ToMsg(const TorqueCommand& in, stork::msg::JointCommand& out);
/// Fills header and the kinematic fields of RobotState; other fields are left unchanged.
void ToMsg(const FloatingBaseState& in, stork::msg::RobotState& out);

// ---- Small pieces shared by the per-process conversion files --------------------------------

void ToMsg(const TickStamp& in, stork::msg::MsgHeader& out);
TickStamp FromMsg(const stork::msg::MsgHeader& in);
void ToMsg(const Eigen::Vector3d& in, stork::msg::Vector3& out);
Eigen::Vector3d FromMsg(const stork::msg::Vector3& in);
void ToMsg(const Eigen::Quaterniond& in, stork::msg::Quaternion& out);
/// Checks finiteness of a vector field; on failure counts and records `field`.
bool CheckFinite(const stork::msg::Vector3& v, const char* field, RejectionCounter& counter);
/// Checks a quaternion field (finite, unit within tolerance) and writes it normalised to `out`.
bool CheckQuaternion(const stork::msg::Quaternion& q, const char* field, Eigen::Quaterniond& out,
                     RejectionCounter& counter);
/// Counts a non-finite rejection of `field`; returns false.
bool RejectNonFinite(const std::string& field, RejectionCounter& counter);
/// Checks a scalar field.
bool CheckFinite(double v, const char* field, RejectionCounter& counter);
/// Checks every element of a fixed array field.
template <std::size_t N>
bool CheckFinite(const std::array<double, N>& a, const char* field, RejectionCounter& counter) {
  for (std::size_t i = 0; i < N; ++i) {
    if (!std::isfinite(a[i])) {
      return RejectNonFinite(std::string(field) + "[" + std::to_string(i) + "]", counter);
    }
  }
  return true;
}

}  // namespace stork::dds
