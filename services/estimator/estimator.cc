#include "estimator.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace stork::estimator {
namespace {

constexpr double kTwoPi = 6.283185307179586;

bool Finite(const Eigen::Quaterniond& q) { return q.coeffs().allFinite(); }

SampleRejection CheckQuaternion(const Eigen::Quaterniond& q, double tolerance) {
  if (!Finite(q)) return SampleRejection::kNonFinite;
  if (std::abs(q.norm() - 1.0) > tolerance) return SampleRejection::kNonUnitQuaternion;
  return SampleRejection::kNone;
}

/// Smoothing factor of a first-order low-pass with cut-off fc over dt; 1 = pass through.
double LowPassAlpha(double cutoff_hz, double dt) {
  if (cutoff_hz <= 0.0) return 1.0;
  return 1.0 - std::exp(-kTwoPi * cutoff_hz * dt);
}

/// Writes q = [p, quat (w, x, y, z), joints] into `q`.
void FillConfiguration(const Eigen::Vector3d& p, const Eigen::Quaterniond& quat,
                       const JointVector& joints, Eigen::VectorXd& q) {
  q.head<3>() = p;
  q[3] = quat.w();
  q[4] = quat.x();
  q[5] = quat.y();
  q[6] = quat.z();
  q.segment<kNumJoints>(7) = joints;
}

void FillVelocity(const Eigen::Vector3d& v, const Eigen::Vector3d& w, const JointVector& qd,
                  Eigen::VectorXd& out) {
  out.head<3>() = v;
  out.segment<3>(3) = w;
  out.segment<kNumJoints>(6) = qd;
}

const EstimatorConfig& Validated(const EstimatorConfig& config) {
  Validate(config);
  return config;
}

}  // namespace

const char* ToString(EstimatorMode mode) {
  return mode == EstimatorMode::kPerfect ? "perfect" : "kf";
}

SampleRejection CheckSample(const SensorSample& s, double quaternion_tolerance) {
  if (!s.joint_position.allFinite() || !s.joint_velocity.allFinite() ||
      !s.joint_torque.allFinite() || !s.imu_angular_velocity.allFinite() ||
      !s.imu_linear_acceleration.allFinite()) {
    return SampleRejection::kNonFinite;
  }
  for (const Wrench& w : s.foot_wrench) {
    if (!w.force.allFinite() || !w.torque.allFinite()) return SampleRejection::kNonFinite;
  }
  return CheckQuaternion(s.imu_orientation, quaternion_tolerance);
}

SampleRejection CheckState(const FloatingBaseState& s, double quaternion_tolerance) {
  if (!s.base_position.allFinite() || !s.base_linear_velocity.allFinite() ||
      !s.base_angular_velocity.allFinite() || !s.joint_position.allFinite() ||
      !s.joint_velocity.allFinite()) {
    return SampleRejection::kNonFinite;
  }
  return CheckQuaternion(s.base_orientation, quaternion_tolerance);
}

bool ContactDetector::Update(double normal_force) {
  if (in_contact_) {
    if (normal_force < config_.off_force) in_contact_ = false;
  } else if (normal_force > config_.on_force) {
    in_contact_ = true;
  }
  return in_contact_;
}

Estimator::Estimator(const EstimatorConfig& config, const dyn::Model& model)
    : config_(Validated(config)),
      model_(model),
      data_(model_),
      contacts_{ContactDetector(config.contact), ContactDetector(config.contact)} {
  if (model_.num_joints() != kNumJoints) {
    throw std::invalid_argument("Estimator: the model has " + std::to_string(model_.num_joints()) +
                                " joints, expected " + std::to_string(kNumJoints));
  }
  Eigen::Isometry3d X_FS = Eigen::Isometry3d::Identity();
  X_FS.translation() = config_.geometry.sole_point_F;
  for (int f = 0; f < kNumFeet; ++f) {
    const std::string foot = kFootLinkNames[static_cast<std::size_t>(f)];
    sole_frames_[static_cast<std::size_t>(f)] = model_.AddFrame(foot + "_estimator_sole", foot, X_FS);
    foot_frames_[static_cast<std::size_t>(f)] = model_.FrameIndex(foot);
  }
  data_ = dyn::Data(model_);
  q_rel_ = model_.NeutralConfiguration();
  v_rel_ = Eigen::VectorXd::Zero(model_.nv);
  v_full_ = Eigen::VectorXd::Zero(model_.nv);
  Reset();
}

void Estimator::Reset() {
  initialised_ = false;
  have_stamp_ = false;
  last_stamp_ns_ = 0;
  x_.setZero();
  P_.setIdentity();
  for (ContactDetector& c : contacts_) c.Reset(false);
  joint_position_.setZero();
  joint_velocity_.setZero();
  estimate_ = RobotStateEstimate{};
  stats_ = EstimatorStats{};
}

bool Estimator::Reject(SampleRejection why) {
  if (why == SampleRejection::kNone) return false;
  if (why == SampleRejection::kNonFinite) {
    ++stats_.rejected_non_finite;
  } else {
    ++stats_.rejected_non_unit_quaternion;
  }
  return true;
}

double Estimator::PeriodFrom(const TickStamp& stamp) {
  double dt = config_.nominal_period;
  if (have_stamp_) {
    const double gap = static_cast<double>(stamp.stamp_ns - last_stamp_ns_) * 1e-9;
    if (gap > 0.0 && gap <= config_.max_period) {
      dt = gap;
    } else {
      ++stats_.bad_period;
    }
  }
  have_stamp_ = true;
  last_stamp_ns_ = stamp.stamp_ns;
  return dt;
}

void Estimator::UpdateContactsAndJoints(const SensorSample& sample, double dt) {
  for (std::size_t f = 0; f < kNumFeet; ++f) {
    const double fz = sample.foot_wrench[f].force.z();
    estimate_.foot_normal_force[f] = fz;
    estimate_.foot_contact[f] = contacts_[f].Update(fz);
  }
  if (!initialised_) {
    joint_position_ = sample.joint_position;
    joint_velocity_ = sample.joint_velocity;
  } else {
    joint_position_ += LowPassAlpha(config_.joints.position_cutoff_hz, dt) *
                       (sample.joint_position - joint_position_);
    joint_velocity_ += LowPassAlpha(config_.joints.velocity_cutoff_hz, dt) *
                       (sample.joint_velocity - joint_velocity_);
  }
}

Eigen::Vector3d Estimator::ContactPoint(const Wrench& w) const {
  const ContactGeometryConfig& g = config_.geometry;
  const Eigen::Vector3d& s = g.sole_point_F;
  const double fz = w.force.z();
  if (!g.velocity_at_cop || !(fz > config_.contact.off_force)) return s;
  // Centre of pressure on the sole plane z = s.z of F, from the wrench about F's origin:
  // tau = c x f  =>  c_x = (s_z f_x - tau_y) / f_z,  c_y = (tau_x + s_z f_y) / f_z.
  const double cx = (s.z() * w.force.x() - w.torque.y()) / fz;
  const double cy = (w.torque.x() + s.z() * w.force.y()) / fz;
  return {std::clamp(cx, s.x() - 0.5 * g.sole_length, s.x() + 0.5 * g.sole_length),
          std::clamp(cy, s.y() - 0.5 * g.sole_width, s.y() + 0.5 * g.sole_width), s.z()};
}

void Estimator::RelativeKinematics(const SensorSample& sample, const Eigen::Quaterniond& q_WT,
                                   const Eigen::Vector3d& w_WT) {
  FillConfiguration(Eigen::Vector3d::Zero(), q_WT, joint_position_, q_rel_);
  FillVelocity(Eigen::Vector3d::Zero(), w_WT, joint_velocity_, v_rel_);
  dyn::ForwardKinematics(model_, data_, q_rel_);
  dyn::ForwardVelocities(model_, data_, v_rel_);
  dyn::CompositeRigidBody(model_, data_);
  for (std::size_t f = 0; f < kNumFeet; ++f) {
    r_sole_[f] = dyn::FramePose(model_, data_, sole_frames_[f]).translation();
    // Velocity of the foot's material point C: v_F + w_F x (R_WF p_FC).
    const Eigen::Matrix3d R_WF = dyn::FramePose(model_, data_, foot_frames_[f]).linear();
    const dyn::Vector6d V_F = dyn::FrameVelocity(model_, data_, foot_frames_[f]);
    v_contact_rel_[f] = V_F.head<3>() +
                        V_F.tail<3>().cross(R_WF * ContactPoint(sample.foot_wrench[f]));
  }
  com_offset_ = data_.p_WCm;
}

void Estimator::Initialise() {
  // Both soles flat on the ground: their height is ground_height.
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  p.z() = config_.geometry.ground_height - 0.5 * (r_sole_[0].z() + r_sole_[1].z());
  if (config_.init_xy_origin == "feet_midpoint") {
    p.head<2>() = -0.5 * (r_sole_[0].head<2>() + r_sole_[1].head<2>());
  }
  x_.setZero();
  x_.segment<3>(kPosition) = p;
  for (int f = 0; f < kNumFeet; ++f) {
    x_.segment<3>(FootIndex(f)) = p + r_sole_[static_cast<std::size_t>(f)];
  }
  const KalmanConfig& k = config_.kalman;
  P_.setZero();
  P_.diagonal().segment<3>(kPosition).setConstant(k.initial_position_std * k.initial_position_std);
  P_.diagonal().segment<3>(kVelocity).setConstant(k.initial_velocity_std * k.initial_velocity_std);
  P_.diagonal().tail<6>().setConstant(k.initial_foot_std * k.initial_foot_std);
  initialised_ = true;
}

void Estimator::Predict(const Eigen::Vector3d& a_WT, double dt) {
  x_.segment<3>(kPosition) += x_.segment<3>(kVelocity) * dt + 0.5 * dt * dt * a_WT;
  x_.segment<3>(kVelocity) += a_WT * dt;

  // P = F P F^T + Q with F = [I I dt; 0 I] on the base block, identity on the feet.
  StateMatrix F = StateMatrix::Identity();
  F.block<3, 3>(kPosition, kVelocity).diagonal().setConstant(dt);
  P_ = (F * P_ * F.transpose()).eval();

  const KalmanConfig& k = config_.kalman;
  const double qa = k.acceleration_process * k.acceleration_process;
  const double qp = k.position_process * k.position_process * dt + qa * dt * dt * dt / 3.0;
  const double qpv = qa * dt * dt / 2.0;
  const double qv = qa * dt;
  for (int i = 0; i < 3; ++i) {
    P_(kPosition + i, kPosition + i) += qp;
    P_(kPosition + i, kVelocity + i) += qpv;
    P_(kVelocity + i, kPosition + i) += qpv;
    P_(kVelocity + i, kVelocity + i) += qv;
  }
  for (std::size_t f = 0; f < kNumFeet; ++f) {
    const double s = contacts_[f].in_contact() ? k.stance_foot_process : k.swing_foot_process;
    P_.diagonal().segment<3>(FootIndex(static_cast<int>(f))).array() += s * s * dt;
  }
}

void Estimator::ScalarUpdate(int a, int b, double y, double r) {
  double predicted = x_[a];
  if (b >= 0) {
    ph_ = P_.col(a) - P_.col(b);
    predicted -= x_[b];
  } else {
    ph_ = P_.col(a);
  }
  const double s = (b >= 0 ? ph_[a] - ph_[b] : ph_[a]) + r;
  const double innovation = y - predicted;
  x_.noalias() += (innovation / s) * ph_;
  P_.noalias() -= (1.0 / s) * ph_ * ph_.transpose();
}

void Estimator::Correct() {
  const KalmanConfig& k = config_.kalman;
  const double r_pos = k.foot_position_noise * k.foot_position_noise;
  const double r_vel = k.foot_velocity_noise * k.foot_velocity_noise;
  const double r_height = k.foot_height_noise * k.foot_height_noise;
  // Diagonal measurement noise: sequential scalar updates equal the batch update.
  for (std::size_t f = 0; f < kNumFeet; ++f) {
    const int foot = FootIndex(static_cast<int>(f));
    for (int i = 0; i < 3; ++i) ScalarUpdate(foot + i, kPosition + i, r_sole_[f][i], r_pos);
    if (!contacts_[f].in_contact()) continue;
    for (int i = 0; i < 3; ++i) ScalarUpdate(kVelocity + i, -1, -v_contact_rel_[f][i], r_vel);
    ScalarUpdate(foot + 2, -1, config_.geometry.ground_height, r_height);
  }
  P_ = (0.5 * (P_ + P_.transpose())).eval();
}

const RobotStateEstimate& Estimator::Update(const SensorSample& sample) {
  if (Reject(CheckSample(sample, config_.quaternion_tolerance))) return estimate_;
  const double dt = PeriodFrom(sample.stamp);
  UpdateContactsAndJoints(sample, dt);

  const Eigen::Quaterniond q_WT = sample.imu_orientation.normalized();
  const Eigen::Matrix3d R_WT = q_WT.toRotationMatrix();
  const Eigen::Vector3d w_WT = R_WT * sample.imu_angular_velocity;
  RelativeKinematics(sample, q_WT, w_WT);

  if (!initialised_) {
    Initialise();
  } else {
    const Eigen::Vector3d a_WT =
        R_WT * sample.imu_linear_acceleration - Eigen::Vector3d(0.0, 0.0, model_.gravity);
    Predict(a_WT, dt);
    Correct();
  }

  FloatingBaseState& st = estimate_.state;
  st.stamp = sample.stamp;
  st.base_position = x_.segment<3>(kPosition);
  st.base_orientation = q_WT;
  st.base_linear_velocity = x_.segment<3>(kVelocity);
  st.base_angular_velocity = w_WT;
  st.joint_position = joint_position_;
  st.joint_velocity = joint_velocity_;
  estimate_.com_position = st.base_position + com_offset_;
  FillVelocity(st.base_linear_velocity, w_WT, joint_velocity_, v_full_);
  estimate_.com_velocity.noalias() = data_.J_Cm * v_full_;
  estimate_.mode = EstimatorMode::kKalmanFilter;
  estimate_.valid = true;
  ++stats_.accepted;
  return estimate_;
}

const RobotStateEstimate& Estimator::UpdatePerfect(const FloatingBaseState& truth,
                                                   const SensorSample& sample) {
  if (Reject(CheckSample(sample, config_.quaternion_tolerance))) return estimate_;
  if (Reject(CheckState(truth, config_.quaternion_tolerance))) return estimate_;
  const double dt = PeriodFrom(sample.stamp);
  UpdateContactsAndJoints(sample, dt);
  initialised_ = true;

  FloatingBaseState& st = estimate_.state;
  st = truth;
  st.stamp = sample.stamp;
  st.base_orientation = truth.base_orientation.normalized();
  FillConfiguration(st.base_position, st.base_orientation, st.joint_position, q_rel_);
  dyn::ForwardKinematics(model_, data_, q_rel_);
  dyn::CompositeRigidBody(model_, data_);
  estimate_.com_position = data_.p_WCm;
  FillVelocity(st.base_linear_velocity, st.base_angular_velocity, st.joint_velocity, v_full_);
  estimate_.com_velocity.noalias() = data_.J_Cm * v_full_;
  estimate_.mode = EstimatorMode::kPerfect;
  estimate_.valid = true;
  ++stats_.accepted;
  return estimate_;
}

}  // namespace stork::estimator
