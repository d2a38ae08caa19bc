#pragma once
// DDS topic names of Stork (DESIGN.md, docs/dds.md). One place, so no process spells them itself.

namespace stork::dds {

inline constexpr const char* kSensorDataTopic = "stork/sensor_data";
inline constexpr const char* kGroundTruthTopic = "stork/ground_truth";
inline constexpr const char* kJointCommandTopic = "stork/joint_command";
inline constexpr const char* kRobotStateTopic = "stork/robot_state";
inline constexpr const char* kSwingPlanTopic = "stork/swing_plan";
inline constexpr const char* kWbcDiagnosticsTopic = "stork/wbc_diagnostics";
inline constexpr const char* kDisturbanceTopic = "stork/disturbance";
inline constexpr const char* kDisturbanceReportTopic = "stork/disturbance_report";

}  // namespace stork::dds
