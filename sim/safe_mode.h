// The realtime safe mode: the joint torques the simulator applies when no usable command arrives
// (a controller that died, or a CPU stall that held the services up). Pure: no DDS, no Simbody;
// stork-sim (sim/main.cc) and the in-process loop's command gaps (services/loop) both use it.
// docs/realtime.md "Safe mode".
#pragma once

#include <cstdint>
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

/// Ticks the simulator keeps applying the last command once commands stop (zero-order hold) before
/// the safe mode begins: the default of stork-sim's realtime_max_age_ticks and of the in-process
/// loop's command gaps. With 15 the safe mode begins on the 16th tick without a command, inside
/// issue 6's 20 ms with a margin, and short stalls of the machine are bridged by the controller's
/// own torques. `deploy/stork experiment stalls` (seeded stalls in the lift, docs/realtime.md "Safe
/// mode"): 3-25 tick stalls, 30 patterns: 15 survived with 3 hold ticks, 19 with 15, 28 with 15 and
/// the gain ramp below; 89 runs of all families: 58, 67, 75.
constexpr int kDefaultCommandHoldTicks = 15;

/// feedforward_hold: its PD gains rise linearly from 0 to kp / kd over this many ticks of the
/// episode (the last command's torques are applied in full from the first tick; full stiffness 45
/// ticks after the last command with the hold above). A step to the full PD hold brakes a leg in
/// motion (kd times its joint rates) and tipped the robot in the lift; long outages are not worse
/// (one 1000-tick stall at 13 times in the lift: 4 survived with and without it).
constexpr int kDefaultSafeModeRampTicks = 30;

/// "feedforward_hold", "hold", "damping".
const char* ToString(SafeMode mode);

/// The mode named `name`; std::invalid_argument naming `where` and the value otherwise.
SafeMode ParseSafeMode(const std::string& name, const std::string& where);

struct SafeModeGains {
  double kp = 600.0;       ///< PD hold stiffness [N m/rad] (sim.yaml stance.kp)
  double kd = 6.0;         ///< PD hold damping [N m s/rad] (sim.yaml stance.kd)
  double damping = 3.0;    ///< kDamping: joint damping [N m s/rad] (sim.yaml command.fallback_damping)
  int ramp_ticks = kDefaultSafeModeRampTicks;  ///< kFeedforwardHold: PD gain ramp (0 = none) [ticks]
};

/// The gains of `config` (stance.kp / kd, command.fallback_damping).
SafeModeGains SafeModeGainsOf(const SimConfig& config);

/// The safe-mode torque [N m] for joint angles `q` [rad] and velocities `qd` [rad/s], holding
/// `q_hold` [rad] (the angles when the safe mode began), on tick `episode_tick` of the episode (0 =
/// its first). `feedforward` [N m]: the last applied command's torques, or nullptr when there was
/// none (the PD hold alone, at full gains). kFeedforwardHold scales its PD gains by
/// min(1, (episode_tick + 1) / gains.ramp_ticks). Not clamped: the simulator clamps to the URDF
/// effort limits. Non-finite inputs give non-finite torques, which the simulator rejects (its
/// fallback damping applies).
JointVector SafeModeTorque(SafeMode mode, const SafeModeGains& gains, const JointVector& q_hold,
                           const JointVector& q, const JointVector& qd, const JointVector* feedforward,
                           std::uint64_t episode_tick);

}  // namespace stork::sim
