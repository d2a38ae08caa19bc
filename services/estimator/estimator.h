#pragma once
// The floating-base state estimator of Stork (docs/estimator.md). A pure core: no middleware.
//
//   Estimator est(config, model);                      // allocates its workspace once
//   const RobotStateEstimate& e = est.Update(sample);  // every SensorSample, allocation-free
//
// Orientation is the IMU's quaternion R_WT, the base angular velocity R_WT * gyro. Base position
// and velocity come from a linear Kalman filter (after MIT Cheetah-Software's
// PositionVelocityEstimator) with state
//     x = [p_WT (3), v_WT (3), p_WS_left (3), p_WS_right (3)]        (all in W)
// where S is the sole point of each foot (EstimatorConfig::geometry.sole_point_F). Process model
// over dt with a = R_WT * f_imu + g (f_imu the accelerometer's specific force):
//     p += v dt + a dt^2 / 2,   v += a dt,   p_WS constant (random walk; large when not in contact)
// Measurements, per foot:
//     p_WS - p_WT = R_WT fk_S(q)                       (always; a swing sole just follows it)
//     v_WT = -(w_WT x r_C + R_WT J_C(q) qd)            (in contact: the foot point C under the
//                                                        centre of pressure does not move)
//     z of p_WS = ground_height                        (in contact)
// fk, J and the CoM come from common/dynamics on the configuration with the base at the origin,
// which is exact because they are invariant under a translation of the base.

#include <array>
#include <cstdint>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "dynamics/dynamics.h"
#include "estimator_config.h"
#include "model/model.h"
#include "types/robot_types.h"

namespace stork::estimator {

/// Which estimator produced a RobotStateEstimate (values match msg::EstimatorMode).
enum class EstimatorMode : int { kKalmanFilter = 0, kPerfect = 1 };
/// "kf" or "perfect".
const char* ToString(EstimatorMode mode);

/// The estimator's output for one sample (mirrors msg::RobotState).
struct RobotStateEstimate {
  FloatingBaseState state;  ///< base pose, base twist in W, joints; stamp of the sample
  Eigen::Vector3d com_position = Eigen::Vector3d::Zero();  ///< whole-body CoM in W [m]
  Eigen::Vector3d com_velocity = Eigen::Vector3d::Zero();  ///< in W [m/s]
  std::array<bool, kNumFeet> foot_contact{};               ///< indexed by Foot
  std::array<double, kNumFeet> foot_normal_force{};        ///< F/T force along F's z [N]
  EstimatorMode mode = EstimatorMode::kKalmanFilter;
  bool valid = false;  ///< false until the first accepted sample
};

/// Why a sample was rejected.
enum class SampleRejection : int { kNone = 0, kNonFinite, kNonUnitQuaternion };

/// Counters since construction (or Reset).
struct EstimatorStats {
  std::uint64_t accepted = 0;             ///< samples that updated the estimate
  std::uint64_t rejected_non_finite = 0;  ///< a NaN or infinity anywhere in the sample / truth
  std::uint64_t rejected_non_unit_quaternion = 0;  ///< | |q| - 1 | > quaternion_tolerance
  std::uint64_t bad_period = 0;  ///< stamp gap <= 0 or > max_period: nominal_period used
  std::uint64_t rejected() const { return rejected_non_finite + rejected_non_unit_quaternion; }
};

/// Checks a sample: finite everywhere, IMU quaternion unit within `tolerance`.
SampleRejection CheckSample(const SensorSample& sample, double quaternion_tolerance);
/// Checks a ground-truth state likewise.
SampleRejection CheckState(const FloatingBaseState& state, double quaternion_tolerance);

/// Contact detection with hysteresis on the normal force: on above on_force, off below
/// off_force, unchanged in between.
class ContactDetector {
 public:
  explicit ContactDetector(const ContactConfig& config) : config_(config) {}
  /// Updates and returns the contact state from a normal force [N].
  bool Update(double normal_force);
  bool in_contact() const { return in_contact_; }
  void Reset(bool in_contact = false) { in_contact_ = in_contact; }

 private:
  ContactConfig config_;
  bool in_contact_ = false;
};

class Estimator {
 public:
  static constexpr int kStateSize = 12;
  using StateVector = Eigen::Matrix<double, kStateSize, 1>;
  using StateMatrix = Eigen::Matrix<double, kStateSize, kStateSize>;
  /// Index of each block in the filter state.
  static constexpr int kPosition = 0;
  static constexpr int kVelocity = 3;
  static constexpr int FootIndex(int foot) { return 6 + 3 * foot; }

  /// Copies the model (adding a sole frame per foot) and sizes every workspace. Throws
  /// std::invalid_argument on an invalid config, std::out_of_range if a foot link is missing.
  Estimator(const EstimatorConfig& config, const dyn::Model& model);

  /// Kalman-filter estimate from one sensor sample. A sample with a non-finite value or a
  /// non-unit quaternion is rejected and counted, and the previous estimate returned unchanged.
  /// The first accepted sample initialises the filter (both soles flat on the ground).
  const RobotStateEstimate& Update(const SensorSample& sample);

  /// Ablation: forwards `truth` (stamped with the sample's stamp), contacts from `sample`'s F/T
  /// sensors, CoM from the dynamics on `truth`. Rejects like Update (either input).
  const RobotStateEstimate& UpdatePerfect(const FloatingBaseState& truth,
                                          const SensorSample& sample);

  /// Forgets everything: the next sample initialises again. Counters are zeroed.
  void Reset();

  const RobotStateEstimate& estimate() const { return estimate_; }
  const EstimatorStats& stats() const { return stats_; }
  const EstimatorConfig& config() const { return config_; }
  bool initialised() const { return initialised_; }
  /// Filter state and covariance (for diagnostics and tests).
  const StateVector& filter_state() const { return x_; }
  const StateMatrix& filter_covariance() const { return P_; }
  /// Estimated sole point of `foot` in W [m].
  Eigen::Vector3d sole_position(Foot foot) const {
    return x_.segment<3>(FootIndex(static_cast<int>(foot)));
  }

 private:
  /// Contacts, forces and the joint filters from an accepted sample.
  void UpdateContactsAndJoints(const SensorSample& sample, double dt);
  /// Kinematics with the base at the origin: sole offsets r, contact-point velocities, CoM
  /// offset, J_Cm.
  void RelativeKinematics(const SensorSample& sample, const Eigen::Quaterniond& q_WT,
                          const Eigen::Vector3d& w_WT);
  /// Foot point that does not move in contact, in F: under the centre of pressure, or the sole
  /// point.
  Eigen::Vector3d ContactPoint(const Wrench& wrench_F) const;
  void Initialise();
  void Predict(const Eigen::Vector3d& a_WT, double dt);
  void Correct();
  /// Scalar measurement y = x[a] - x[b] (b < 0: y = x[a]) with variance r.
  void ScalarUpdate(int a, int b, double y, double r);
  double PeriodFrom(const TickStamp& stamp);
  bool Reject(SampleRejection why);

  EstimatorConfig config_;
  dyn::Model model_;
  dyn::Data data_;
  std::array<int, kNumFeet> sole_frames_{};
  std::array<int, kNumFeet> foot_frames_{};
  std::array<ContactDetector, kNumFeet> contacts_;

  // Workspace (sized at construction).
  Eigen::VectorXd q_rel_;  ///< q with p_WT = 0
  Eigen::VectorXd v_rel_;  ///< v with v_WT = 0
  Eigen::VectorXd v_full_;
  std::array<Eigen::Vector3d, kNumFeet> r_sole_{};      ///< p_WS - p_WT in W [m]
  std::array<Eigen::Vector3d, kNumFeet> v_contact_rel_{};  ///< w x r + R J qd in W [m/s]
  Eigen::Vector3d com_offset_ = Eigen::Vector3d::Zero();  ///< p_WCm - p_WT [m]

  // Filter.
  StateVector x_ = StateVector::Zero();
  StateMatrix P_ = StateMatrix::Identity();
  StateVector ph_ = StateVector::Zero();  ///< P H^T of a scalar update

  // Joint low-pass state.
  JointVector joint_position_ = JointVector::Zero();
  JointVector joint_velocity_ = JointVector::Zero();

  bool initialised_ = false;
  bool have_stamp_ = false;
  std::int64_t last_stamp_ns_ = 0;
  RobotStateEstimate estimate_;
  EstimatorStats stats_;
};

}  // namespace stork::estimator
