// The estimator core on synthetic, kinematically consistent data: a base moving at constant
// velocity (and turning at a constant rate) over feet fixed on the ground, joint angles from an
// inverse kinematics of the sole points. The filter must converge to the truth; contacts follow
// the force with hysteresis; bad samples are rejected without touching the estimate; Update does
// not allocate.

#include <cmath>
#include <filesystem>
#include <limits>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include <catch2/catch.hpp>
#include <Eigen/Cholesky>

#include "alloc_counter.h"
#include "config/config.h"
#include "dynamics/dynamics.h"
#include "estimator.h"
#include "estimator_config.h"
#include "model/model.h"
#include "types/robot_types.h"

namespace {

using stork::FloatingBaseState;
using stork::Foot;
using stork::JointVector;
using stork::kNumFeet;
using stork::kNumJoints;
using stork::SensorSample;
using stork::estimator::ContactDetector;
using stork::estimator::Estimator;
using stork::estimator::EstimatorConfig;
using stork::estimator::EstimatorMode;
using stork::estimator::RobotStateEstimate;

constexpr double kDt = 1e-3;
constexpr double kGravity = 9.81;

stork::dyn::Model LoadModel() {
  return stork::dyn::LoadUrdfModel(
      STORK_URDF, std::vector<std::string>(stork::kJointNames.begin(), stork::kJointNames.end()));
}

JointVector StancePosture() {
  JointVector q = JointVector::Zero();
  for (int leg = 0; leg < 2; ++leg) {
    q[5 * leg + 2] = -0.2;  // hip pitch
    q[5 * leg + 3] = 0.4;   // knee
    q[5 * leg + 4] = -0.2;  // ankle pitch
  }
  return q;
}

// Synthetic robot: base pose p(t) = p0 + v0 t, R(t) = exp([w0] t) R0; soles at given points (a
// sole may move at a constant velocity, e.g. a lifting swing foot). Joint angles solve the sole
// positions by damped Newton steps; joint rates solve the sole velocities exactly.
class SyntheticRobot {
 public:
  // `held_point_F`: the foot point that stays on the ground (default: the estimator's sole point);
  // the F/T wrench puts the centre of pressure there.
  SyntheticRobot(const stork::dyn::Model& model, const EstimatorConfig& config,
                 std::optional<Eigen::Vector3d> held_point_F = std::nullopt)
      : model_(model),
        data_(model_),
        J_(6, model.nv),
        held_F_(held_point_F.value_or(config.geometry.sole_point_F)) {
    Eigen::Isometry3d X_FS = Eigen::Isometry3d::Identity();
    X_FS.translation() = held_F_;
    for (int f = 0; f < kNumFeet; ++f) {
      const std::string foot = stork::kFootLinkNames[static_cast<std::size_t>(f)];
      sole_[static_cast<std::size_t>(f)] = model_.AddFrame(foot + "_test_sole", foot, X_FS);
    }
    data_ = stork::dyn::Data(model_);
  }

  // Places the robot at its stance posture with orientation R0, the base at x = y = 0 and the
  // sole points' midpoint at height `ground` (both soles at that height only if R0 has no roll).
  void Start(const Eigen::Quaterniond& R0, const Eigen::Vector3d& v0, const Eigen::Vector3d& w0,
             double ground) {
    R0_ = R0;
    v0_ = v0;
    w0_ = w0;
    q_joints_ = StancePosture();
    Kinematics(Eigen::Vector3d::Zero(), R0_, q_joints_);
    Eigen::Vector3d mid = Eigen::Vector3d::Zero();
    std::array<Eigen::Vector3d, kNumFeet> r{};
    for (std::size_t f = 0; f < kNumFeet; ++f) {
      r[f] = stork::dyn::FramePose(model_, data_, sole_[f]).translation();
      mid += 0.5 * r[f];
    }
    p0_ = Eigen::Vector3d(0.0, 0.0, ground - mid.z());
    for (std::size_t f = 0; f < kNumFeet; ++f) {
      sole_start_[f] = p0_ + r[f];
      sole_velocity_[f].setZero();
    }
  }
  void SetSoleVelocity(Foot foot, const Eigen::Vector3d& v) {
    const auto f = static_cast<std::size_t>(foot);
    sole_start_[f] += (sole_velocity_[f] - v) * time_;  // keep the current position continuous
    sole_velocity_[f] = v;
  }

  // Truth and a consistent sensor sample at tick k.
  void At(std::uint64_t k, FloatingBaseState& truth, SensorSample& s,
          const std::array<double, kNumFeet>& normal_force) {
    time_ = static_cast<double>(k) * kDt;
    const Eigen::Vector3d p = p0_ + v0_ * time_;
    const double angle = w0_.norm() * time_;
    Eigen::Quaterniond R = R0_;
    if (angle > 0.0) R = Eigen::Quaterniond(Eigen::AngleAxisd(angle, w0_.normalized())) * R0_;
    R.normalize();
    // Newton on the sole positions.
    for (int it = 0; it < 20; ++it) {
      Kinematics(p, R, q_joints_);
      double worst = 0.0;
      for (std::size_t f = 0; f < kNumFeet; ++f) {
        const Eigen::Vector3d target = sole_start_[f] + sole_velocity_[f] * time_;
        const Eigen::Vector3d e = target - stork::dyn::FramePose(model_, data_, sole_[f]).translation();
        worst = std::max(worst, e.norm());
        stork::dyn::FrameJacobian(model_, data_, sole_[f], J_);
        const Eigen::Matrix<double, 3, 5> Jl = J_.block<3, 5>(0, 6 + 5 * static_cast<int>(f));
        const Eigen::Matrix3d A = Jl * Jl.transpose() + 1e-9 * Eigen::Matrix3d::Identity();
        q_joints_.segment<5>(5 * static_cast<int>(f)) += Jl.transpose() * A.ldlt().solve(e);
      }
      if (worst < 1e-12) break;
      if (it == 19) FAIL("synthetic IK did not converge: residual " << worst << " at t " << time_);
    }
    Kinematics(p, R, q_joints_);
    JointVector qd = JointVector::Zero();
    for (std::size_t f = 0; f < kNumFeet; ++f) {
      stork::dyn::FrameJacobian(model_, data_, sole_[f], J_);
      const Eigen::Vector3d r = stork::dyn::FramePose(model_, data_, sole_[f]).translation() - p;
      const Eigen::Vector3d rhs = sole_velocity_[f] - v0_ - w0_.cross(r);
      const Eigen::Matrix<double, 3, 5> Jl = J_.block<3, 5>(0, 6 + 5 * static_cast<int>(f));
      const Eigen::Matrix3d A = Jl * Jl.transpose();
      qd.segment<5>(5 * static_cast<int>(f)) = Jl.transpose() * A.ldlt().solve(rhs);
    }

    truth.stamp.tick = k;
    truth.stamp.stamp_ns = static_cast<std::int64_t>(k) * 1'000'000;
    truth.base_position = p;
    truth.base_orientation = R;
    truth.base_linear_velocity = v0_;
    truth.base_angular_velocity = w0_;
    truth.joint_position = q_joints_;
    truth.joint_velocity = qd;

    s.stamp = truth.stamp;
    s.joint_position = q_joints_;
    s.joint_velocity = qd;
    s.joint_torque.setZero();
    s.imu_orientation = R;
    s.imu_angular_velocity = R.conjugate() * w0_;
    // Constant base velocity: a = 0, the accelerometer reads R^T (a - g) = R^T (0, 0, g).
    s.imu_linear_acceleration = R.conjugate() * Eigen::Vector3d(0.0, 0.0, kGravity);
    for (std::size_t f = 0; f < kNumFeet; ++f) {
      // The ground pushes up at the held point: torque about F's origin = p_FC x f.
      s.foot_wrench[f].force = Eigen::Vector3d(0.0, 0.0, normal_force[f]);
      s.foot_wrench[f].torque = held_F_.cross(s.foot_wrench[f].force);
    }
  }

  Eigen::Vector3d Com(const FloatingBaseState& st) {
    Kinematics(st.base_position, st.base_orientation, st.joint_position);
    stork::dyn::CompositeRigidBody(model_, data_);
    return data_.p_WCm;
  }
  Eigen::Vector3d SolePosition(Foot foot) const {
    const auto f = static_cast<std::size_t>(foot);
    return sole_start_[f] + sole_velocity_[f] * time_;
  }

 private:
  void Kinematics(const Eigen::Vector3d& p, const Eigen::Quaterniond& R, const JointVector& qj) {
    Eigen::VectorXd q(model_.nq);
    q.head<3>() = p;
    q.segment<4>(3) << R.w(), R.x(), R.y(), R.z();
    q.tail<kNumJoints>() = qj;
    stork::dyn::ForwardKinematics(model_, data_, q);
  }

  stork::dyn::Model model_;
  stork::dyn::Data data_;
  stork::dyn::Matrix6Xd J_;
  Eigen::Vector3d held_F_;
  std::array<int, kNumFeet> sole_{};
  Eigen::Vector3d p0_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d v0_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d w0_ = Eigen::Vector3d::Zero();
  Eigen::Quaterniond R0_ = Eigen::Quaterniond::Identity();
  JointVector q_joints_ = JointVector::Zero();
  std::array<Eigen::Vector3d, kNumFeet> sole_start_{};
  std::array<Eigen::Vector3d, kNumFeet> sole_velocity_{};
  double time_ = 0.0;
};

Eigen::Quaterniond Rpy(double roll, double pitch, double yaw) {
  return Eigen::Quaterniond(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
                            Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
                            Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()));
}

constexpr std::array<double, kNumFeet> kBothLoaded = {220.0, 220.0};

}  // namespace

TEST_CASE("estimator: converges to a constant-velocity base over fixed feet", "[unit]") {
  const auto model = LoadModel();
  const EstimatorConfig config;
  SyntheticRobot robot(model, config);
  Estimator est(config, model);

  struct Case {
    const char* name;
    Eigen::Quaterniond R0;
    Eigen::Vector3d v0;
    Eigen::Vector3d w0;
  };
  const std::vector<Case> cases = {
      {"level, translating", Eigen::Quaterniond::Identity(), {0.05, -0.03, -0.02}, {0, 0, 0}},
      {"pitched and yawed, translating", Rpy(0.0, -0.06, 0.3), {-0.06, 0.08, -0.03}, {0, 0, 0}},
      {"turning about z and translating", Rpy(0.0, 0.05, -0.2), {0.04, 0.03, 0.0}, {0.0, 0.0, 0.2}},
      {"rocking in pitch", Eigen::Quaterniond::Identity(), {0.02, 0.0, 0.0}, {0.0, 0.1, 0.0}},
  };
  for (const Case& c : cases) {
    SECTION(c.name) {
      robot.Start(c.R0, c.v0, c.w0, config.geometry.ground_height);
      FloatingBaseState truth;
      SensorSample s;
      double first_velocity_error = -1.0;
      for (std::uint64_t k = 0; k <= 1500; ++k) {
        robot.At(k, truth, s, kBothLoaded);
        const RobotStateEstimate& e = est.Update(s);
        REQUIRE(e.valid);
        REQUIRE(e.mode == EstimatorMode::kKalmanFilter);
        if (k == 0) {
          // Initialisation from the feet: exact here, because the soles are at the ground height
          // and the base at x = y = 0, as the estimator assumes by default.
          CHECK((e.state.base_position - truth.base_position).norm() < 1e-9);
          first_velocity_error = (e.state.base_linear_velocity - truth.base_linear_velocity).norm();
        }
      }
      const RobotStateEstimate& e = est.estimate();
      INFO("velocity error at start " << first_velocity_error);
      CHECK(first_velocity_error > 0.01);  // the filter starts at rest, the base does not
      CHECK((e.state.base_linear_velocity - truth.base_linear_velocity).norm() < 1e-4);
      CHECK((e.state.base_position - truth.base_position).norm() < 1e-4);
      CHECK((e.state.base_angular_velocity - truth.base_angular_velocity).norm() < 1e-12);
      CHECK(e.state.base_orientation.angularDistance(truth.base_orientation) < 1e-12);
      CHECK((e.com_position - robot.Com(truth)).norm() < 1e-4);
      for (Foot f : {Foot::kLeft, Foot::kRight}) {
        INFO("sole error " << (est.sole_position(f) - robot.SolePosition(f)).transpose());
        CHECK((est.sole_position(f) - robot.SolePosition(f)).norm() < 1e-4);
        CHECK(e.foot_contact[static_cast<std::size_t>(f)]);
      }
      // CoM velocity: the dynamics library's CoM Jacobian on the estimated state; compare with a
      // finite difference of the true CoM.
      FloatingBaseState later;
      SensorSample unused;
      robot.At(1501, later, unused, kBothLoaded);
      const Eigen::Vector3d com_rate = (robot.Com(later) - robot.Com(truth)) / kDt;
      robot.At(1500, truth, unused, kBothLoaded);
      CHECK((e.com_velocity - com_rate).norm() < 2e-3);
    }
  }
}

TEST_CASE("estimator: a lifted swing foot does not disturb the base estimate", "[unit]") {
  const auto model = LoadModel();
  const EstimatorConfig config;
  SyntheticRobot robot(model, config);
  Estimator est(config, model);
  robot.Start(Eigen::Quaterniond::Identity(), {0.03, 0.0, 0.0}, {0, 0, 0},
              config.geometry.ground_height);
  FloatingBaseState truth;
  SensorSample s;
  double worst_after = 0.0;
  for (std::uint64_t k = 0; k <= 2000; ++k) {
    std::array<double, kNumFeet> force = kBothLoaded;
    if (k >= 500) {
      force = {440.0, 0.0};
      // The right sole lifts and moves forward: its kinematics say nothing about the base.
      if (k == 500) robot.SetSoleVelocity(Foot::kRight, {0.1, 0.0, 0.08});
      if (k == 1000) robot.SetSoleVelocity(Foot::kRight, {0.0, 0.0, 0.0});
    }
    robot.At(k, truth, s, force);
    const RobotStateEstimate& e = est.Update(s);
    if (k > 400) {
      worst_after = std::max(worst_after,
                             (e.state.base_linear_velocity - truth.base_linear_velocity).norm());
    }
    if (k > 500) {
      REQUIRE(e.foot_contact[0]);
      REQUIRE_FALSE(e.foot_contact[1]);
    }
  }
  INFO("worst base velocity error after convergence " << worst_after);
  CHECK(worst_after < 2e-3);
  CHECK((est.estimate().state.base_position - truth.base_position).norm() < 2e-3);
  // The swing sole is tracked by the kinematics.
  CHECK((est.sole_position(Foot::kRight) - robot.SolePosition(Foot::kRight)).norm() < 1e-3);
}

TEST_CASE("estimator: contact detection has hysteresis", "[unit]") {
  stork::estimator::ContactConfig cc;
  cc.on_force = 40.0;
  cc.off_force = 20.0;
  ContactDetector d(cc);
  CHECK_FALSE(d.in_contact());
  CHECK_FALSE(d.Update(30.0));  // between the thresholds: stays off
  CHECK_FALSE(d.Update(40.0));  // at the on threshold: not above it
  CHECK(d.Update(40.1));
  CHECK(d.Update(25.0));  // between the thresholds: stays on
  CHECK(d.Update(20.0));  // at the off threshold: not below it
  CHECK_FALSE(d.Update(19.9));
  CHECK_FALSE(d.Update(39.0));
  CHECK(d.Update(100.0));
  CHECK_FALSE(d.Update(-5.0));

  // Through the estimator, from the F/T sensors' normal force (z of the foot frame).
  const auto model = LoadModel();
  EstimatorConfig config;
  config.contact = cc;
  SyntheticRobot robot(model, config);
  Estimator est(config, model);
  robot.Start(Eigen::Quaterniond::Identity(), {0, 0, 0}, {0, 0, 0}, 0.0);
  FloatingBaseState truth;
  SensorSample s;
  const std::vector<double> right = {220.0, 30.0, 19.0, 30.0, 41.0, 21.0, 10.0};
  const std::vector<bool> expected = {true, true, false, false, true, true, false};
  for (std::size_t k = 0; k < right.size(); ++k) {
    robot.At(k, truth, s, {220.0, right[k]});
    const RobotStateEstimate& e = est.Update(s);
    INFO("tick " << k << " force " << right[k]);
    CHECK(e.foot_contact[0]);
    CHECK(e.foot_contact[1] == expected[k]);
    CHECK(e.foot_normal_force[1] == right[k]);
  }
}

TEST_CASE("estimator: non-finite samples and non-unit quaternions are rejected", "[unit]") {
  const auto model = LoadModel();
  const EstimatorConfig config;
  SyntheticRobot robot(model, config);
  Estimator est(config, model);
  robot.Start(Eigen::Quaterniond::Identity(), {0.05, 0, 0}, {0, 0, 0}, 0.0);
  FloatingBaseState truth;
  SensorSample good;

  // Rejected before the first good sample: still not valid.
  robot.At(0, truth, good, kBothLoaded);
  SensorSample bad = good;
  bad.joint_position[3] = std::numeric_limits<double>::quiet_NaN();
  CHECK_FALSE(est.Update(bad).valid);
  CHECK_FALSE(est.initialised());
  CHECK(est.stats().rejected_non_finite == 1);

  for (std::uint64_t k = 0; k < 100; ++k) {
    robot.At(k, truth, good, kBothLoaded);
    est.Update(good);
  }
  const RobotStateEstimate before = est.estimate();
  const auto x_before = est.filter_state();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  robot.At(100, truth, good, kBothLoaded);

  std::vector<SensorSample> non_finite(7, good);
  non_finite[0].joint_position[0] = nan;
  non_finite[1].joint_velocity[9] = inf;
  non_finite[2].imu_linear_acceleration.y() = nan;
  non_finite[3].imu_angular_velocity.z() = -inf;
  non_finite[4].foot_wrench[1].force.z() = nan;
  non_finite[5].imu_orientation.coeffs()[0] = nan;
  non_finite[6].joint_torque[4] = nan;
  std::vector<SensorSample> non_unit(3, good);
  non_unit[0].imu_orientation.coeffs() *= 1.01;
  non_unit[1].imu_orientation.coeffs().setZero();
  non_unit[2].imu_orientation = Eigen::Quaterniond(0.9, 0.1, 0.0, 0.0);

  for (const SensorSample& s : non_finite) {
    const RobotStateEstimate& e = est.Update(s);
    CHECK(e.state.stamp.tick == before.state.stamp.tick);
    CHECK(e.state.base_position == before.state.base_position);
    CHECK(e.state.base_linear_velocity == before.state.base_linear_velocity);
    CHECK(e.com_position == before.com_position);
    CHECK(e.state.joint_position == before.state.joint_position);
    CHECK(e.foot_contact == before.foot_contact);
    CHECK(est.filter_state() == x_before);
  }
  for (const SensorSample& s : non_unit) {
    const RobotStateEstimate& e = est.Update(s);
    CHECK(e.state.base_position == before.state.base_position);
    CHECK(e.state.base_orientation.coeffs() == before.state.base_orientation.coeffs());
    CHECK(est.filter_state() == x_before);
  }
  CHECK(est.stats().rejected_non_finite == 1 + non_finite.size());
  CHECK(est.stats().rejected_non_unit_quaternion == non_unit.size());
  CHECK(est.stats().accepted == 100);

  // A good sample after the bad ones is used, and the estimate is finite.
  const RobotStateEstimate& e = est.Update(good);
  CHECK(e.state.stamp.tick == 100);
  CHECK(e.state.base_position.allFinite());
  CHECK(e.state.base_linear_velocity.allFinite());
  CHECK(est.stats().accepted == 101);
  // A quaternion within tolerance is accepted (and normalised).
  robot.At(101, truth, good, kBothLoaded);
  good.imu_orientation.coeffs() *= 1.0 + 0.5 * config.quaternion_tolerance;
  CHECK(est.Update(good).state.stamp.tick == 101);
  CHECK(std::abs(est.estimate().state.base_orientation.norm() - 1.0) < 1e-12);

  // Perfect mode rejects a bad ground truth as well.
  FloatingBaseState bad_truth = truth;
  bad_truth.base_linear_velocity.x() = nan;
  robot.At(102, truth, good, kBothLoaded);
  CHECK(est.UpdatePerfect(bad_truth, good).state.stamp.tick == 101);
  CHECK(est.stats().rejected_non_finite == 2 + non_finite.size());
}

TEST_CASE("estimator: perfect mode forwards the ground truth", "[unit]") {
  const auto model = LoadModel();
  const EstimatorConfig config;
  SyntheticRobot robot(model, config);
  Estimator est(config, model);
  robot.Start(Rpy(0.02, 0.03, 0.1), {0.05, 0.01, 0}, {0, 0, 0.1}, 0.0);
  FloatingBaseState truth;
  SensorSample s;
  for (std::uint64_t k = 0; k < 50; ++k) {
    robot.At(k, truth, s, {300.0, 10.0});
    const RobotStateEstimate& e = est.UpdatePerfect(truth, s);
    REQUIRE(e.mode == EstimatorMode::kPerfect);
    CHECK(e.state.base_position == truth.base_position);
    CHECK(e.state.base_linear_velocity == truth.base_linear_velocity);
    CHECK(e.state.joint_velocity == truth.joint_velocity);
    CHECK((e.com_position - robot.Com(truth)).norm() < 1e-12);
    CHECK(e.foot_contact[0]);
    CHECK_FALSE(e.foot_contact[1]);
  }
}

TEST_CASE("estimator: Update and UpdatePerfect do not allocate", "[unit]") {
  const auto model = LoadModel();
  const EstimatorConfig config;
  SyntheticRobot robot(model, config);
  Estimator est(config, model);
  robot.Start(Rpy(0.01, 0.02, 0.0), {0.02, 0.0, 0.0}, {0, 0, 0.05}, 0.0);
  std::vector<SensorSample> samples(40);
  std::vector<FloatingBaseState> truths(40);
  for (std::size_t k = 0; k < samples.size(); ++k) {
    robot.At(k, truths[k], samples[k], k < 20 ? kBothLoaded : std::array<double, 2>{440.0, 0.0});
  }
  SensorSample bad = samples[30];
  bad.imu_linear_acceleration.x() = std::numeric_limits<double>::quiet_NaN();

  stork::test::AllocationCounter counter;
  for (std::size_t k = 0; k < 35; ++k) est.Update(samples[k]);  // includes initialisation
  est.Update(bad);
  for (std::size_t k = 35; k < samples.size(); ++k) est.UpdatePerfect(truths[k], samples[k]);
  CHECK(counter.count() == 0);
  CHECK(est.stats().accepted == samples.size());
}

TEST_CASE("estimator: an irregular stamp gap falls back to the nominal period", "[unit]") {
  const auto model = LoadModel();
  const EstimatorConfig config;
  SyntheticRobot robot(model, config);
  Estimator est(config, model);
  robot.Start(Eigen::Quaterniond::Identity(), {0.02, 0, 0}, {0, 0, 0}, 0.0);
  FloatingBaseState truth;
  SensorSample s;
  for (std::uint64_t k = 0; k < 10; ++k) {
    robot.At(k, truth, s, kBothLoaded);
    est.Update(s);
  }
  CHECK(est.stats().bad_period == 0);
  est.Update(s);  // same stamp again: gap 0
  CHECK(est.stats().bad_period == 1);
  robot.At(5000, truth, s, kBothLoaded);  // 4.99 s gap > max_period
  est.Update(s);
  CHECK(est.stats().bad_period == 2);
  CHECK(est.estimate().state.base_linear_velocity.allFinite());
}

TEST_CASE("estimator: the shipped config loads and bad configs are refused", "[unit]") {
  using stork::config::ConfigError;
  using stork::estimator::LoadEstimatorConfig;
  using stork::estimator::LoadEstimatorConfigString;
  const auto shipped = LoadEstimatorConfig(STORK_SOURCE_DIR "/deploy/config/estimator.yaml");
  CHECK(std::filesystem::equivalent(shipped.urdf_path, STORK_URDF));
  // The shipped values are the documented defaults.
  const EstimatorConfig d;
  const EstimatorConfig& c = shipped.estimator;
  CHECK(c.contact.on_force == d.contact.on_force);
  CHECK(c.contact.off_force == d.contact.off_force);
  CHECK(c.kalman.acceleration_process == d.kalman.acceleration_process);
  CHECK(c.kalman.foot_velocity_noise == d.kalman.foot_velocity_noise);
  CHECK(c.kalman.foot_position_noise == d.kalman.foot_position_noise);
  CHECK(c.kalman.swing_foot_process == d.kalman.swing_foot_process);
  CHECK(c.geometry.sole_point_F == d.geometry.sole_point_F);
  CHECK(c.geometry.sole_length == d.geometry.sole_length);
  CHECK(c.geometry.sole_width == d.geometry.sole_width);
  CHECK(c.geometry.velocity_at_cop == d.geometry.velocity_at_cop);
  CHECK(c.init_xy_origin == d.init_xy_origin);

  CHECK_THROWS_AS(LoadEstimatorConfigString("kalman: {}\n", "x.yaml", "."), ConfigError);  // no urdf
  CHECK_THROWS_AS(LoadEstimatorConfigString("urdf: a.urdf\nkalman: {foot_velocty_noise: 1}\n",
                                            "x.yaml", "."),
                  ConfigError);
  CHECK_THROWS_AS(LoadEstimatorConfigString("urdf: a.urdf\ncontact: {on_force: 10, off_force: 20}\n",
                                            "x.yaml", "."),
                  ConfigError);
  CHECK_THROWS_AS(LoadEstimatorConfigString("urdf: a.urdf\nkalman: {foot_height_noise: 0}\n",
                                            "x.yaml", "."),
                  ConfigError);
  CHECK_THROWS_AS(LoadEstimatorConfigString("urdf: a.urdf\ninit_xy_origin: left\n", "x.yaml", "."),
                  ConfigError);
  const auto ok = LoadEstimatorConfigString("urdf: /r.urdf\ncontact: {on_force: 60, off_force: 30}\n",
                                            "x.yaml", ".");
  CHECK(ok.estimator.contact.on_force == 60.0);
  CHECK(ok.urdf_path == "/r.urdf");

  EstimatorConfig bad;
  bad.kalman.foot_velocity_noise = 0.0;
  CHECK_THROWS_AS(Estimator(bad, LoadModel()), std::invalid_argument);
}

TEST_CASE("estimator: initialisation puts the soles on the ground", "[unit]") {
  const auto model = LoadModel();
  EstimatorConfig config;
  config.geometry.ground_height = -0.001;
  SyntheticRobot robot(model, config);
  robot.Start(Rpy(0.0, 0.05, 0.4), {0, 0, 0}, {0, 0, 0}, config.geometry.ground_height);
  FloatingBaseState truth;
  SensorSample s;
  robot.At(0, truth, s, kBothLoaded);
  for (const char* origin : {"base", "feet_midpoint"}) {
    config.init_xy_origin = origin;
    Estimator est(config, model);
    const RobotStateEstimate& e = est.Update(s);
    INFO(origin);
    for (Foot f : {Foot::kLeft, Foot::kRight}) {
      CHECK(std::abs(est.sole_position(f).z() - config.geometry.ground_height) < 1e-12);
    }
    const Eigen::Vector3d mid =
        0.5 * (est.sole_position(Foot::kLeft) + est.sole_position(Foot::kRight));
    const Eigen::Vector2d origin_xy =
        std::string(origin) == "base" ? Eigen::Vector2d(e.state.base_position.head<2>()) : Eigen::Vector2d(mid.head<2>());
    CHECK(origin_xy.norm() < 1e-12);
    CHECK(e.state.base_linear_velocity.norm() == 0.0);
  }
}

TEST_CASE("estimator: a foot rolling over its toe edge, velocity at the centre of pressure", "[unit]") {
  // Both feet pivot about their toe edge (the held point, where the F/T wrench puts the centre
  // of pressure) while the base moves: the sole centre moves, the toe does not.
  const auto model = LoadModel();
  EstimatorConfig config;
  const Eigen::Vector3d toe_F = config.geometry.sole_point_F + Eigen::Vector3d(0.11, 0.0, 0.0);
  double worst[2] = {0.0, 0.0};
  for (int use_cop = 0; use_cop < 2; ++use_cop) {
    config.geometry.velocity_at_cop = use_cop == 1;
    SyntheticRobot robot(model, config, toe_F);
    Estimator est(config, model);
    robot.Start(Eigen::Quaterniond::Identity(), {0.04, 0.0, -0.02}, {0, 0, 0}, 0.0);
    FloatingBaseState truth;
    SensorSample s;
    for (std::uint64_t k = 0; k <= 1500; ++k) {
      robot.At(k, truth, s, kBothLoaded);
      const RobotStateEstimate& e = est.Update(s);
      if (k >= 500) {
        worst[use_cop] = std::max(worst[use_cop],
                                  (e.state.base_linear_velocity - truth.base_linear_velocity).norm());
      }
    }
  }
  INFO("worst velocity error: sole point " << worst[0] << ", centre of pressure " << worst[1]);
  CHECK(worst[1] < 0.5 * worst[0]);
  CHECK(worst[1] < 5e-3);
}
