// The Simbody model builder: mass, frame placement against an independent URDF chain, and the
// Stork <-> Simbody state mapping.

#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <random>
#include <string>
#include <vector>

#include <catch2/catch.hpp>
#include <Eigen/Geometry>
#include <urdf_parser/urdf_parser.h>

#include "model/model.h"
#include "simbody_model.h"
#include "types/robot_types.h"

namespace {

std::vector<std::string> StorkJointOrder() {
  return std::vector<std::string>(stork::kJointNames.begin(), stork::kJointNames.end());
}

Eigen::Isometry3d ToIsometry(const urdf::Pose& pose) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = Eigen::Quaterniond(pose.rotation.w, pose.rotation.x, pose.rotation.y,
                                  pose.rotation.z).toRotationMatrix();
  X.translation() << pose.position.x, pose.position.y, pose.position.z;
  return X;
}

// X_WL of `link` by composing the URDF chain directly: X_WT * prod(X_PJ * Rot(axis, q_j)).
Eigen::Isometry3d UrdfChainPose(const urdf::ModelInterface& model, const std::string& link,
                                const Eigen::VectorXd& q) {
  const auto order = StorkJointOrder();
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  urdf::LinkConstSharedPtr l = model.getLink(link);
  while (l->parent_joint) {
    const urdf::Joint& j = *l->parent_joint;
    const auto it = std::find(order.begin(), order.end(), j.name);
    const double angle = q[7 + static_cast<int>(it - order.begin())];
    const Eigen::Vector3d axis(j.axis.x, j.axis.y, j.axis.z);
    X = ToIsometry(j.parent_to_joint_origin_transform) *
        Eigen::Isometry3d(Eigen::AngleAxisd(angle, axis.normalized())) * X;
    l = model.getLink(j.parent_link_name);
  }
  Eigen::Isometry3d X_WT = Eigen::Isometry3d::Identity();
  X_WT.linear() = Eigen::Quaterniond(q[3], q[4], q[5], q[6]).normalized().toRotationMatrix();
  X_WT.translation() = q.head<3>();
  return X_WT * X;
}

Eigen::VectorXd RandomQ(std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Eigen::VectorXd q(17);
  for (int i = 0; i < 17; ++i) q[i] = u(rng);
  q.segment<4>(3).normalize();
  return q;
}

}  // namespace

TEST_CASE("Simbody model of the Stork URDF has the robot's mass", "[unit]") {
  auto robot = stork::sim::BuildSimbodyRobot(STORK_URDF, StorkJointOrder());
  robot->system.realizeTopology();
  SimTK::State s = robot->system.getDefaultState();
  robot->system.realize(s, SimTK::Stage::Position);
  CHECK(robot->matter.calcSystemMass(s) == Approx(45.0).epsilon(1e-12));
  CHECK(robot->joints.size() == stork::kNumJoints);
  CHECK(robot->link_index.size() == 11);
  CHECK(robot->nq() == 17);
  CHECK(robot->nv() == 16);
}

TEST_CASE("Simbody body frames match the URDF chain", "[unit]") {
  auto robot = stork::sim::BuildSimbodyRobot(STORK_URDF, StorkJointOrder());
  const urdf::ModelInterfaceSharedPtr urdf_model = urdf::parseURDFFile(STORK_URDF);
  REQUIRE(urdf_model);
  robot->system.realizeTopology();
  SimTK::State s = robot->system.getDefaultState();

  std::mt19937 rng(7);
  for (int trial = 0; trial < 20; ++trial) {
    Eigen::VectorXd q = Eigen::VectorXd::Zero(17);
    q[3] = 1.0;  // q = 0 first, then random configurations
    if (trial > 0) q = RandomQ(rng);
    robot->SetState(s, q, Eigen::VectorXd::Zero(16));
    robot->system.realize(s, SimTK::Stage::Position);
    for (const auto& [name, index] : robot->link_index) {
      const SimTK::Transform& X = robot->matter.getMobilizedBody(index).getBodyTransform(s);
      const Eigen::Isometry3d expected = UrdfChainPose(*urdf_model, name, q);
      for (int r = 0; r < 3; ++r) {
        CHECK(X.p()[r] == Approx(expected.translation()[r]).margin(1e-12));
        for (int c = 0; c < 3; ++c) CHECK(X.R()[r][c] == Approx(expected.linear()(r, c)).margin(1e-12));
      }
    }
  }
  // At q = 0 the soles are 0.65 m below the torso origin (hip 0.05 + thigh 0.30 + shank 0.30).
  Eigen::VectorXd q0 = Eigen::VectorXd::Zero(17);
  q0[3] = 1.0;
  robot->SetState(s, q0, Eigen::VectorXd::Zero(16));
  robot->system.realize(s, SimTK::Stage::Position);
  for (const char* foot : stork::kFootLinkNames) {
    const SimTK::Vec3 p = robot->matter.getMobilizedBody(robot->link_index.at(foot))
                              .getBodyOriginLocation(s);
    CHECK(p[2] == Approx(-0.65).margin(1e-12));
  }
}

TEST_CASE("SetState/GetState round-trip and the base velocity is expressed in W", "[unit]") {
  auto robot = stork::sim::BuildSimbodyRobot(STORK_URDF, StorkJointOrder());
  robot->system.realizeTopology();
  SimTK::State s = robot->system.getDefaultState();
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-2.0, 2.0);
  for (int trial = 0; trial < 50; ++trial) {
    const Eigen::VectorXd q = RandomQ(rng);
    Eigen::VectorXd v(16);
    for (int i = 0; i < 16; ++i) v[i] = u(rng);
    robot->SetState(s, q, v);
    Eigen::VectorXd q2, v2;
    robot->GetState(s, q2, v2);
    CHECK((q2 - q).cwiseAbs().maxCoeff() == 0.0);
    CHECK((v2 - v).cwiseAbs().maxCoeff() == 0.0);

    robot->system.realize(s, SimTK::Stage::Velocity);
    const SimTK::SpatialVec& V_WT = robot->base.getBodyVelocity(s);
    const SimTK::Vec3& p_WT = robot->base.getBodyOriginLocation(s);
    for (int i = 0; i < 3; ++i) {
      CHECK(V_WT[0][i] == Approx(v[3 + i]).margin(1e-14));  // w_WT in W
      CHECK(V_WT[1][i] == Approx(v[i]).margin(1e-14));      // v_WT in W
      CHECK(p_WT[i] == Approx(q[i]).margin(1e-14));
    }
  }
  Eigen::VectorXd q_bad(16), v_ok(16);
  CHECK_THROWS_AS(robot->SetState(s, q_bad, v_ok), std::invalid_argument);
}

TEST_CASE("BuildSimbodyRobot rejects a joint_order that does not match the URDF", "[unit]") {
  auto order = StorkJointOrder();
  order.pop_back();
  CHECK_THROWS_WITH(stork::sim::BuildSimbodyRobot(STORK_URDF, order),
                    Catch::Contains("right_ankle_pitch"));
  CHECK_THROWS_WITH(stork::sim::BuildSimbodyRobot("/nonexistent.urdf", StorkJointOrder()),
                    Catch::Contains("/nonexistent.urdf"));
}

/// The robot's URDF with the first `from` after `after` replaced by `to`, written to a file of
/// its own; returns the path.
std::string EditedUrdf(const std::string& after, const std::string& from, const std::string& to) {
  std::ifstream in(STORK_URDF);
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::size_t start = text.find(after);
  REQUIRE(start != std::string::npos);
  const std::size_t at = text.find(from, start);
  REQUIRE(at != std::string::npos);
  text.replace(at, from.size(), to);
  static int n = 0;
  const std::string path =
      "/tmp/stork_test_urdf_" + std::to_string(::getpid()) + "_" + std::to_string(n++) + ".urdf";
  std::ofstream(path) << text;
  return path;
}

TEST_CASE("BuildSimbodyRobot refuses a URDF with a kinematic loop, naming the file and the link",
          "[unit]") {
  // left_hip_yaw hung from left_foot: the left leg is a loop no longer reached from the torso;
  // the same on the right.
  for (const std::string side : {"left", "right"}) {
    INFO(side);
    const std::string path = EditedUrdf("<joint name=\"" + side + "_hip_yaw\"", "<parent link=\"torso\"/>",
                                        "<parent link=\"" + side + "_foot\"/>");
    CHECK_THROWS_WITH(stork::sim::BuildSimbodyRobot(path, StorkJointOrder()),
                      Catch::Contains(path) && Catch::Contains("loop"));
    std::remove(path.c_str());
  }
}

TEST_CASE("both robot builders refuse non-physical masses, inertias and joint limits, naming them",
          "[unit]") {
  struct Edit {
    std::string after, from, to, names;
  };
  const std::vector<Edit> edits = {
      {"<link name=\"torso\"", "<mass value=\"22.0\"/>", "<mass value=\"-1\"/>", "mass"},
      {"<link name=\"torso\"", "<mass value=\"22.0\"/>", "<mass value=\"0\"/>", "mass"},
      {"<link name=\"torso\"", "ixx=\"0.4884\"", "ixx=\"-1\"", "positive definite"},
      {"<link name=\"torso\"", "ixx=\"0.4884\"", "ixx=\"2.0\"", "triangle"},
      {"<joint name=\"left_hip_roll\"", "lower=\"-0.35\" upper=\"0.6\"",
       "lower=\"1\" upper=\"-1\"", "lower"},
      {"<joint name=\"left_hip_roll\"", "effort=\"150\"", "effort=\"-5\"", "effort"},
      {"<joint name=\"left_hip_roll\"", "velocity=\"12\"", "velocity=\"-12\"", "velocity"},
  };
  for (const Edit& e : edits) {
    INFO(e.to);
    const std::string path = EditedUrdf(e.after, e.from, e.to);
    const std::string who = e.after.substr(e.after.find('"') + 1);  // the link or joint name
    const std::string name = "'" + who.substr(0, who.size() - 1) + "'";
    // (Catch's combined matchers hold their parts by reference: built inside each check.)
    CHECK_THROWS_WITH(stork::sim::BuildSimbodyRobot(path, StorkJointOrder()),
                      Catch::Contains(path) && Catch::Contains(e.names) && Catch::Contains(name));
    CHECK_THROWS_WITH(stork::dyn::LoadUrdfModel(path, StorkJointOrder()),
                      Catch::Contains(path) && Catch::Contains(e.names) && Catch::Contains(name));
    std::remove(path.c_str());
  }
  // The robot itself passes both.
  CHECK_NOTHROW(stork::sim::BuildSimbodyRobot(STORK_URDF, StorkJointOrder()));
  CHECK_NOTHROW(stork::dyn::LoadUrdfModel(STORK_URDF, StorkJointOrder()));
}
