// The realtime safe mode: the joint torques the simulator applies when no usable command arrives
// (a controller that died, or a CPU stall that held the services up). Pure: no DDS, no Simbody;
// stork-sim (sim/main.cc) and the in-process loop's command gaps (services/loop) both use it.
// docs/realtime.md "Safe mode".
#pragma once

#include <string>

#include "sim/sim_config.h"
#include "types/robot_types.h"

namespace stork::sim {

enum class SafeMode {
  /// PD hold of the joint angles measured when the safe mode began plus the last applied
  /// command's torques, held: through a short gap the robot keeps the gravity and contact
  /// torques the controller last asked for (a lifted foot stays up). The default.
  kFeedforwardHold,
  /// The PD hold alone: no gravity compensation, a lifted foot sags (~2 cm in 0.2 s).
  kHold,
  /// Joint damping only (sim.yaml command.fallback_damping).
  kDamping,
};

/// "feedforward_hold", "hold", "damping".
const char* ToString(SafeMode mode);

/// The mode named `name`; std::invalid_argument naming `where` and the value otherwise.
SafeMode ParseSafeMode(const std::string& name, const std::string& where);

struct SafeModeGains {
  double kp = 600.0;       ///< PD hold stiffness [N m/rad] (sim.yaml stance.kp)
  double kd = 6.0;         ///< PD hold damping [N m s/rad] (sim.yaml stance.kd)
  double damping = 3.0;    ///< kDamping: joint damping [N m s/rad] (sim.yaml command.fallback_damping)
};

/// The gains of `config` (stance.kp / kd, command.fallback_damping).
SafeModeGains SafeModeGainsOf(const SimConfig& config);

/// The safe-mode torque [N m] for joint angles `q` [rad] and velocities `qd` [rad/s], holding
/// `q_hold` [rad] (the angles when the safe mode began). `feedforward` [N m]: the last applied
/// command's torques, or nullptr when there was none (the PD hold alone). Not clamped: the
/// simulator clamps to the URDF effort limits. Non-finite inputs give non-finite torques, which
/// the simulator rejects (its fallback damping applies).
JointVector SafeModeTorque(SafeMode mode, const SafeModeGains& gains, const JointVector& q_hold,
                           const JointVector& q, const JointVector& qd, const JointVector* feedforward);

}  // namespace stork::sim
