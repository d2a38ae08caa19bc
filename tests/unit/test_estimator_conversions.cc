// stork-estimator's IDL <-> core conversions: the estimate goes out with every field, GroundTruth
// comes in checked.

#include <limits>

#include <catch2/catch.hpp>

#include "dds/conversions.h"
#include "estimator_conversions.h"

namespace {

using stork::estimator::EstimatorMode;
using stork::estimator::RobotStateEstimate;

RobotStateEstimate SomeEstimate() {
  RobotStateEstimate e;
  e.state.stamp = {1234, 1'234'000'000};
  e.state.base_position = {0.1, -0.2, 0.7};
  e.state.base_orientation = Eigen::Quaterniond(0.9, 0.1, -0.2, 0.3).normalized();
  e.state.base_linear_velocity = {0.01, 0.02, -0.03};
  e.state.base_angular_velocity = {-0.1, 0.2, 0.3};
  for (int j = 0; j < stork::kNumJoints; ++j) {
    e.state.joint_position[j] = 0.1 * j;
    e.state.joint_velocity[j] = -0.2 * j;
  }
  e.com_position = {0.02, 0.01, 0.6};
  e.com_velocity = {0.3, -0.1, 0.05};
  e.foot_contact = {true, false};
  e.foot_normal_force = {430.5, 3.25};
  e.mode = EstimatorMode::kPerfect;
  e.valid = true;
  return e;
}

}  // namespace

TEST_CASE("estimator conversions: RobotStateEstimate -> RobotState carries every field", "[unit]") {
  const RobotStateEstimate e = SomeEstimate();
  stork::msg::RobotState m;
  stork::estimator::ToMsg(e, m);
  CHECK(m.header().tick() == 1234);
  CHECK(m.header().stamp_ns() == 1'234'000'000);
  CHECK(m.mode() == stork::msg::ESTIMATOR_PERFECT);
  CHECK(stork::dds::FromMsg(m.com_position()) == e.com_position);
  CHECK(stork::dds::FromMsg(m.com_velocity()) == e.com_velocity);
  CHECK(m.foot_contact()[0]);
  CHECK_FALSE(m.foot_contact()[1]);
  CHECK(m.foot_normal_force()[0] == 430.5);
  CHECK(m.foot_normal_force()[1] == 3.25);
  // The kinematic part round-trips through common/dds.
  stork::FloatingBaseState back;
  stork::dds::RejectionCounter counter;
  REQUIRE(stork::dds::FromMsg(m, back, counter));
  CHECK(back.base_position == e.state.base_position);
  CHECK(back.base_orientation.isApprox(e.state.base_orientation, 1e-15));
  CHECK(back.base_linear_velocity == e.state.base_linear_velocity);
  CHECK(back.base_angular_velocity == e.state.base_angular_velocity);
  CHECK(back.joint_position == e.state.joint_position);
  CHECK(back.joint_velocity == e.state.joint_velocity);

  RobotStateEstimate kf = e;
  kf.mode = EstimatorMode::kKalmanFilter;
  stork::estimator::ToMsg(kf, m);
  CHECK(m.mode() == stork::msg::ESTIMATOR_KF);
}

TEST_CASE("estimator conversions: GroundTruth -> FloatingBaseState, checked", "[unit]") {
  stork::msg::GroundTruth g;
  g.header().tick(77);
  g.header().stamp_ns(77'000'000);
  stork::dds::ToMsg(Eigen::Vector3d(0.0, 0.01, 0.68), g.base_position());
  stork::dds::ToMsg(Eigen::Quaterniond(Eigen::AngleAxisd(0.1, Eigen::Vector3d::UnitZ())),
                    g.base_orientation());
  stork::dds::ToMsg(Eigen::Vector3d(0.1, 0.0, 0.0), g.base_linear_velocity());
  stork::dds::ToMsg(Eigen::Vector3d(0.0, 0.0, 0.2), g.base_angular_velocity());
  for (std::size_t j = 0; j < 10; ++j) {
    g.joint_position()[j] = 0.05 * static_cast<double>(j);
    g.joint_velocity()[j] = 0.5;
  }
  stork::FloatingBaseState s;
  stork::dds::RejectionCounter counter;
  REQUIRE(stork::estimator::FromMsg(g, s, counter));
  CHECK(s.stamp.tick == 77);
  CHECK(s.stamp.stamp_ns == 77'000'000);
  CHECK(s.base_position == Eigen::Vector3d(0.0, 0.01, 0.68));
  CHECK(s.base_linear_velocity == Eigen::Vector3d(0.1, 0.0, 0.0));
  CHECK(s.base_angular_velocity == Eigen::Vector3d(0.0, 0.0, 0.2));
  CHECK(s.joint_position[9] == 0.45);
  CHECK(s.joint_velocity[3] == 0.5);
  CHECK(counter.total() == 0);

  stork::msg::GroundTruth bad = g;
  bad.joint_velocity()[4] = std::numeric_limits<double>::quiet_NaN();
  CHECK_FALSE(stork::estimator::FromMsg(bad, s, counter));
  CHECK(counter.non_finite == 1);
  bad = g;
  bad.base_orientation().w(2.0);
  CHECK_FALSE(stork::estimator::FromMsg(bad, s, counter));
  CHECK(counter.non_unit_quaternion == 1);
}
