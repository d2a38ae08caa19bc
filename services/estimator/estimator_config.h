#pragma once
// Configuration of the state estimator (deploy/config/estimator.yaml, docs/estimator.md). Every
// field has a default; LoadEstimatorConfig validates ranges and rejects unknown keys, naming the
// file, line and key path. Units are SI: m, s, N, rad.

#include <string>

#include <Eigen/Core>

namespace stork::estimator {

/// Contact detection from the F/T normal force (z of the foot frame F) with hysteresis.
struct ContactConfig {
  double on_force = 40.0;   ///< a foot enters contact when its normal force rises above this [N]
  double off_force = 20.0;  ///< ... and leaves it when the force falls below this [N], < on_force
};

/// Noise of the linear Kalman filter over [p_WT, v_WT, p_W(sole left), p_W(sole right)].
/// Process noises are continuous-time white-noise densities (discrete Q = sigma^2 dt, and the
/// integrated-acceleration form for the base); measurement noises are standard deviations of one
/// sample at the control rate.
struct KalmanConfig {
  double acceleration_process = 0.1;  ///< base acceleration model error [m/s^2/sqrt(Hz)]
  double position_process = 0.001;    ///< extra base position random walk [m/sqrt(s)]
  double stance_foot_process = 0.001; ///< sole of a foot in contact [m/sqrt(s)]
  double swing_foot_process = 10.0;   ///< sole of a foot not in contact [m/sqrt(s)]
  double foot_position_noise = 0.002; ///< p_sole - p_base = R_WT fk(q) per axis [m]
  double foot_velocity_noise = 0.03;  ///< v_base = -(w x r + R_WT J qd) per axis [m/s]
  double foot_height_noise = 0.001;   ///< height of a sole in contact per sample [m]
  double initial_position_std = 0.005;  ///< base position at initialisation [m]
  double initial_velocity_std = 0.05;   ///< base velocity at initialisation [m/s]
  double initial_foot_std = 0.005;      ///< sole positions at initialisation [m]
};

/// Where the feet touch the ground.
struct ContactGeometryConfig {
  /// Point of each foot held fixed in contact, in the foot frame F [m] (sole centre: 0.02 m ahead
  /// of the ankle axis, 0.05 m below it).
  Eigen::Vector3d sole_point_F = Eigen::Vector3d(0.02, 0.0, -0.05);
  double ground_height = 0.0;  ///< height of that point in W when in contact [m]
  double sole_length = 0.22;   ///< sole extent along F's x, centred on sole_point_F [m]
  double sole_width = 0.10;    ///< sole extent along F's y [m]
  /// true: the no-slip velocity measurement uses the foot point under the centre of pressure
  /// (from the F/T wrench, clamped to the sole), which stays still also while the foot rolls
  /// over an edge; false: the sole point.
  bool velocity_at_cop = true;
};

/// Optional first-order low-pass filters of the joint signals; 0 = pass through (default: the
/// controllers would otherwise see the filter's lag).
struct JointFilterConfig {
  double position_cutoff_hz = 0.0;  ///< [Hz], 0 = off
  double velocity_cutoff_hz = 0.0;  ///< [Hz], 0 = off
};

struct EstimatorConfig {
  ContactConfig contact;
  KalmanConfig kalman;
  ContactGeometryConfig geometry;
  JointFilterConfig joints;
  /// First sample: the base's horizontal position is chosen so that this point is at x = y = 0:
  /// "base" (the torso origin; stork-sim starts the robot there) or "feet_midpoint" (midpoint of
  /// the two soles).
  std::string init_xy_origin = "base";
  double nominal_period = 1e-3;  ///< dt used when sample stamps are unusable [s]
  double max_period = 0.05;      ///< larger stamp gaps (or <= 0) use nominal_period [s]
  double quaternion_tolerance = 1e-6;  ///< largest | |q| - 1 | of an accepted IMU quaternion [-]
};

/// What the stork-estimator process reads: the core's config plus the robot model's file.
struct EstimatorFileConfig {
  std::string urdf_path;  ///< absolute, or relative to the config file's folder
  EstimatorConfig estimator;
  std::string qos_file;   ///< empty: the DDS library's default lookup
  std::string source = "<defaults>";
};

/// Validates a config (ranges and relations); throws std::invalid_argument naming the field.
void Validate(const EstimatorConfig& config);

/// Loads and validates a YAML file; absent fields keep their defaults. Throws
/// stork::config::ConfigError "file:line: key.path: what" on any problem.
EstimatorFileConfig LoadEstimatorConfig(const std::string& yaml_path);
/// As LoadEstimatorConfig, from YAML text; `name` stands for the file, paths resolve from base_dir.
EstimatorFileConfig LoadEstimatorConfigString(const std::string& yaml, const std::string& name,
                                              const std::string& base_dir);

}  // namespace stork::estimator
