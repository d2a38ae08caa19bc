#pragma once
// Configuration of the Simbody simulator core (deploy/config/sim.yaml). Every field has a default;
// LoadSimConfig validates ranges and rejects unknown keys, naming the file, line and key path.
// Units are SI: m, s, kg, N, rad.

#include <array>
#include <cstdint>
#include <string>

#include <Eigen/Core>

#include "types/robot_types.h"

namespace stork::sim {

/// Time integration of the multibody system.
struct IntegratorConfig {
  /// "symplectic_euler" (default: fixed step max_step, one force evaluation per step, see
  /// sim/integrator.h), or Simbody's "semi_explicit_euler2", "runge_kutta_merson",
  /// "runge_kutta_3", "runge_kutta_feldberg", "verlet" (error-controlled unless fixed_step).
  std::string method = "symplectic_euler";
  double accuracy = 1e-3;   ///< relative accuracy for error-controlled methods [-]
  double max_step = 5e-4;   ///< largest internal step [s]; symplectic_euler: the step (0.5 ms)
  bool fixed_step = false;  ///< Simbody methods: every internal step is max_step (no error control)
};

/// Compliant sole-ground contact: spheres on each sole against the half-space z <= 0.
/// Normal law (Hunt-Crossley with Hertz exponent): f_n = k d^1.5 (1 + 1.5 c d_dot), d = depth.
/// Friction: elastic stick-slip ("bristle", default) or Simbody's regularised Stribeck law
/// ("regularised"); sim/contact_forces.h gives both laws.
struct GroundContactConfig {
  double stiffness = 2.0e6;          ///< k [N/m^1.5]
  double dissipation = 1.0;          ///< c [s/m]
  double static_friction = 0.9;      ///< mu_s [-]
  double dynamic_friction = 0.8;     ///< mu_d [-], <= mu_s
  double viscous_friction = 0.0;     ///< mu_v [s/m]
  /// bristle: a sliding sphere sticks again below this slip speed; regularised: slip speed at
  /// which static friction peaks [m/s]
  double transition_velocity = 0.01;
  std::string friction = "bristle";  ///< "bristle" (default) | "regularised"
  /// bristle: tangential / normal contact stiffness (Mindlin 2 (1 - nu) / (2 - nu); 2/3 for
  /// rubber, nu = 0.5) [-]
  double tangential_stiffness_ratio = 2.0 / 3.0;
  /// bristle: tangential damping k_t c_t d, the normal law's c for the spring [s/m]
  double tangential_dissipation = 5.0;
  double sphere_radius = 0.01;       ///< radius of each sole sphere [m]; touches the sole plane
  int points_x = 3;                  ///< spheres along the sole length, corners included (>= 2)
  int points_y = 2;                  ///< spheres across the sole width, corners included (>= 2)
};

/// Joint damping and limits applied by the simulator (the URDF's own values where stated).
struct JointConfig {
  bool urdf_damping = true;        ///< apply each URDF joint's viscous <dynamics damping>
  double limit_stiffness = 2000;   ///< joint-limit stop stiffness [N m/rad]
  double limit_dissipation = 1.0;  ///< joint-limit stop dissipation [s/rad]
};

/// What happens with joint commands.
struct CommandConfig {
  double fallback_damping = 3.0;  ///< joint damping used when a command is missing/rejected [N m s/rad]
  /// Accepted age of a command: current_tick - command_tick <= max_age_ticks. 0 = lockstep (the
  /// command must be for the current tick); realtime runs allow a few ticks of latency.
  int max_age_ticks = 0;
};

/// The settled double-support start: knees bent, feet flat under the hips, torso upright.
/// hip_pitch = -knee/2, ankle_pitch = -knee/2 so the soles stay parallel to the ground.
struct StanceConfig {
  double knee = 0.4;           ///< knee bend [rad]
  double settle_time = 0.5;    ///< simulated settling under the PD hold before tick 0 [s]
  double kp = 600.0;           ///< PD hold stiffness used to settle (and by hold commanders) [N m/rad]
  double kd = 6.0;             ///< PD hold damping [N m s/rad]
};

/// The pendulum ball (DESIGN.md "Disturbances"). Defaults for requests that give 0.
struct BallConfig {
  double rod_length = 1.0;        ///< pivot to ball centre [m]
  double impact_height = 0.8;     ///< height of the struck point on the torso above the ground [m]
  double default_radius = 0.1;    ///< [m]
  double default_drop_height = 0.3;  ///< release height above the impact point [m]
  double stiffness = 2.0e6;       ///< sphere-box Hunt-Crossley stiffness [N/m^1.5]
  double dissipation = 0.3;       ///< sphere-box Hunt-Crossley dissipation [s/m]
};

/// Gaussian noise (std) and a constant bias of one sensor channel (every component the same).
struct NoiseConfig {
  double std = 0.0;   ///< standard deviation [unit of the channel]
  double bias = 0.0;  ///< constant offset [unit of the channel]
};

/// Sensor noise models; all zero gives exact readings.
struct SensorConfig {
  std::uint32_t seed = 1;    ///< std::mt19937 seed (re-applied at Reset)
  NoiseConfig encoder;       ///< [rad]
  NoiseConfig joint_velocity;  ///< [rad/s]
  NoiseConfig imu_orientation; ///< small-angle rotation noise about each axis [rad]
  NoiseConfig gyro;          ///< [rad/s]
  NoiseConfig accelerometer; ///< [m/s^2]
  NoiseConfig foot_force;    ///< [N]
  NoiseConfig foot_torque;   ///< [N m]
};

/// Survival criteria (DESIGN.md "Survival") and the one-foot phase detection.
struct SurvivalConfig {
  double liftoff_force = 5.0;        ///< a foot is unloaded below this normal force [N]
  double liftoff_time = 0.05;        ///< ... continuously for this long starts the one-foot phase [s]
  double touchdown_force = 20.0;     ///< swing foot above this normal force touched down [N]
  double stance_tilt_limit = 0.15;   ///< stance sole tilt limit [rad]
  double stance_slip_limit = 0.02;   ///< stance sole horizontal drift limit since lift-off [m]
  double torso_tilt_limit = 1.0;     ///< torso z axis vs world z [rad] (0.5 failed runs that recovered)
  double body_contact_margin = 0.0;  ///< a non-foot body touches when its lowest point < this [m]
  double com_recovery_time = 3.0;    ///< after a hit the CoM must be back within this [s]
  double com_recovery_tolerance = 0.05;  ///< horizontal distance to the pre-hit CoM [m]
};

/// Everything the simulator core needs.
struct SimConfig {
  std::string urdf_path;          ///< absolute, or relative to the config file's folder
  double gravity = 9.81;          ///< [m/s^2]
  double control_period = 1e-3;   ///< one tick [s]
  IntegratorConfig integrator;
  GroundContactConfig ground_contact;
  JointConfig joints;
  CommandConfig command;
  StanceConfig stance;
  BallConfig ball;
  SensorConfig sensors;
  SurvivalConfig survival;
  std::string source = "<defaults>";  ///< where this came from, for messages
};

/// Defaults with urdf_path set to the shipped robot `urdf` (no file read).
SimConfig DefaultSimConfig(const std::string& urdf);

/// Loads and validates a YAML file; absent fields keep their defaults, `urdf` resolves relative
/// to the file. Throws stork::config::ConfigError "file:line: key.path: what" on any problem.
SimConfig LoadSimConfig(const std::string& yaml_path);
/// As LoadSimConfig, from YAML text; `name` stands for the file, paths resolve from `base_dir`.
SimConfig LoadSimConfigString(const std::string& yaml, const std::string& name,
                              const std::string& base_dir);

/// Joint targets of the double-support stance in message order [rad].
JointVector StanceJointTargets(const StanceConfig& stance);
/// The PD hold of the stance: kp (q_ref - q) - kd qd [N m]. Test and demo commanders use it.
JointVector StanceHoldTorque(const StanceConfig& stance, const JointVector& q, const JointVector& qd);

}  // namespace stork::sim
