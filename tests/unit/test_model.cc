// common/model: URDF loading, lookup by name, errors, and the facts the rest of Stork relies on
// about the shipped robot (sim/models/stork_biped.urdf).

#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include <catch2/catch.hpp>
#include <Eigen/Eigenvalues>
#include <urdf_parser/urdf_parser.h>

#include "dynamics/dynamics.h"
#include "model/model.h"
#include "types/robot_types.h"

namespace {

std::vector<std::string> StorkJointOrder() {
  return std::vector<std::string>(stork::kJointNames.begin(), stork::kJointNames.end());
}

// Writes `text` to a file in the system temp directory and returns its path.
std::string WriteTempUrdf(const std::string& name, const std::string& text) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / "stork_test_model";
  std::filesystem::create_directories(dir);
  const std::filesystem::path path = dir / name;
  std::ofstream(path) << text;
  return path.string();
}

std::string TwoLinkUrdf(const std::string& joint_type) {
  return R"(<?xml version="1.0"?>
<robot name="two_link">
  <link name="base"><inertial><mass value="1"/><inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial></link>
  <link name="arm"><inertial><mass value="1"/><inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial></link>
  <joint name="slider_joint" type=")" + joint_type + R"(">
    <parent link="base"/><child link="arm"/>
    <origin xyz="0 0 -0.1" rpy="0 0 0"/><axis xyz="1 0 0"/>
    <limit lower="-1" upper="1" effort="10" velocity="1"/>
  </joint>
</robot>
)";
}

// Nominal one-foot stance on the left foot: knees slightly bent, stance sole flat (pitch angles
// sum to zero), right foot lifted. The base is placed so that the stance sole is at z = 0.
Eigen::VectorXd OneFootStance(const stork::dyn::Model& model) {
  Eigen::VectorXd q = model.NeutralConfiguration();
  auto set = [&](const char* joint, double angle) {
    q[model.joints[static_cast<std::size_t>(model.JointIndex(joint))].q_index] = angle;
  };
  set("left_hip_pitch", -0.25);
  set("left_knee", 0.5);
  set("left_ankle_pitch", -0.25);
  set("right_hip_pitch", -0.64);
  set("right_knee", 1.28);
  set("right_ankle_pitch", -0.64);
  stork::dyn::Data data(model);
  stork::dyn::ForwardKinematics(model, data, q);
  const double sole_z =
      stork::dyn::FramePose(model, data, model.FrameIndex("left_foot")).translation().z() - 0.05;
  q[2] -= sole_z;
  return q;
}

}  // namespace

TEST_CASE("The Stork URDF loads with 10 revolute joints in message order", "[unit]") {
  const stork::dyn::Model model = stork::dyn::LoadUrdfModel(STORK_URDF, StorkJointOrder());
  REQUIRE(model.num_joints() == stork::kNumJoints);
  CHECK(model.nq == 17);
  CHECK(model.nv == 16);
  CHECK(model.num_bodies() == 11);
  CHECK(model.bodies[0].name == stork::kBaseLinkName);
  CHECK(model.gravity == stork::dyn::kStandardGravity);
  for (int k = 0; k < stork::kNumJoints; ++k) {
    const stork::dyn::Joint& joint = model.joints[static_cast<std::size_t>(k)];
    CHECK(joint.name == stork::kJointNames[static_cast<std::size_t>(k)]);
    CHECK(model.JointIndex(stork::kJointNames[static_cast<std::size_t>(k)]) == k);
    CHECK(joint.q_index == 7 + k);
    CHECK(joint.v_index == 6 + k);
    CHECK_FALSE(joint.continuous);
    CHECK(std::abs(joint.axis.norm() - 1.0) < 1e-15);
  }
  for (std::size_t i = 1; i < model.bodies.size(); ++i) CHECK(model.bodies[i].parent < static_cast<int>(i));
  for (const char* foot : stork::kFootLinkNames) {
    const int f = model.FrameIndex(foot);
    CHECK(model.frames[static_cast<std::size_t>(f)].body == model.BodyIndex(foot));
  }
  CHECK_THROWS_WITH(model.FrameIndex("nose"), Catch::Contains("nose"));
  CHECK_THROWS_WITH(model.JointIndex("left_elbow"), Catch::Contains("left_elbow"));
}

TEST_CASE("Frames can be added relative to a link and found by name", "[unit]") {
  stork::dyn::Model model = stork::dyn::LoadUrdfModel(STORK_URDF, StorkJointOrder());
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() << 0.02, 0.0, -0.05;
  const int sole = model.AddFrame("left_sole", "left_foot", X);
  CHECK(model.FrameIndex("left_sole") == sole);
  X.translation() << 0.11, 0.05, 0.0;
  const int corner = model.AddFrame("left_sole_corner", "left_sole", X);
  const stork::dyn::Frame& f = model.frames[static_cast<std::size_t>(corner)];
  CHECK(f.body == model.BodyIndex("left_foot"));
  CHECK((f.p_BF - Eigen::Vector3d(0.13, 0.05, -0.05)).norm() < 1e-15);
  CHECK_THROWS_AS(model.AddFrame("left_sole", "left_foot", X), std::invalid_argument);
  CHECK_THROWS_AS(model.AddFrame("x", "no_such_link", X), std::out_of_range);
}

TEST_CASE("Unsupported joints and bad joint orders are errors naming the joint", "[unit]") {
  for (const char* type : {"prismatic", "fixed", "floating", "planar"}) {
    const std::string path = WriteTempUrdf(std::string("two_link_") + type + ".urdf", TwoLinkUrdf(type));
    CHECK_THROWS_WITH(stork::dyn::LoadUrdfModel(path, {"slider_joint"}), Catch::Contains("slider_joint"));
  }
  const std::string revolute = WriteTempUrdf("two_link_revolute.urdf", TwoLinkUrdf("revolute"));
  CHECK(stork::dyn::LoadUrdfModel(revolute, {"slider_joint"}).nv == 7);
  CHECK_THROWS_WITH(stork::dyn::LoadUrdfModel(revolute, {}), Catch::Contains("slider_joint"));
  CHECK_THROWS_WITH(stork::dyn::LoadUrdfModel(revolute, {"slider_joint", "ghost"}),
                    Catch::Contains("ghost"));
  CHECK_THROWS_WITH(stork::dyn::LoadUrdfModel("/no/such/robot.urdf", {}),
                    Catch::Contains("/no/such/robot.urdf"));
}

TEST_CASE("Stork robot facts: masses, sole, limits, inertias", "[unit]") {
  const stork::dyn::Model model = stork::dyn::LoadUrdfModel(STORK_URDF, StorkJointOrder());
  CHECK(model.TotalMass() == Approx(45.0).epsilon(1e-12));
  double left = 0.0, right = 0.0;
  for (const stork::dyn::Body& b : model.bodies) {
    if (b.name.rfind("left_", 0) == 0) left += b.mass;
    if (b.name.rfind("right_", 0) == 0) right += b.mass;
  }
  CHECK(model.bodies[0].mass == Approx(22.0).epsilon(1e-12));
  CHECK(left == Approx(11.5).epsilon(1e-12));
  CHECK(right == Approx(11.5).epsilon(1e-12));

  for (const stork::dyn::Joint& j : model.joints) {
    INFO(j.name);
    CHECK(j.effort_limit > 0.0);
    CHECK(j.velocity_limit > 0.0);
    CHECK(j.lower < j.upper);
  }
  for (const stork::dyn::Body& b : model.bodies) {
    INFO(b.name);
    CHECK(b.mass > 0.0);
    const Eigen::Vector3d moments = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(b.I_C_B).eigenvalues();
    CHECK(moments.minCoeff() > 0.0);
    CHECK(moments[0] + moments[1] >= moments[2]);  // eigenvalues are sorted ascending
  }

  // Sole: the foot's collision box, 0.22 x 0.10 m, bottom 0.05 m below the ankle axis.
  const urdf::ModelInterfaceSharedPtr urdf_model = urdf::parseURDFFile(STORK_URDF);
  REQUIRE(urdf_model);
  for (const char* foot : stork::kFootLinkNames) {
    const urdf::LinkConstSharedPtr link = urdf_model->getLink(foot);
    REQUIRE(link->collision);
    REQUIRE(link->collision->geometry->type == urdf::Geometry::BOX);
    const auto& box = static_cast<const urdf::Box&>(*link->collision->geometry);
    CHECK(box.dim.x == Approx(0.22));
    CHECK(box.dim.y == Approx(0.10));
    CHECK(link->collision->origin.position.z - 0.5 * box.dim.z == Approx(-0.05));
  }
}

TEST_CASE("Stork robot facts: CoM height and torso reach in a one-foot stance", "[unit]") {
  const stork::dyn::Model model = stork::dyn::LoadUrdfModel(STORK_URDF, StorkJointOrder());
  const Eigen::VectorXd q = OneFootStance(model);
  for (const stork::dyn::Joint& j : model.joints) {
    CHECK(q[j.q_index] >= j.lower);
    CHECK(q[j.q_index] <= j.upper);
  }
  stork::dyn::Data data(model);
  stork::dyn::ForwardKinematics(model, data, q);
  stork::dyn::CompositeRigidBody(model, data);
  const Eigen::Isometry3d X_WL = stork::dyn::FramePose(model, data, model.FrameIndex("left_foot"));
  const Eigen::Isometry3d X_WR = stork::dyn::FramePose(model, data, model.FrameIndex("right_foot"));
  CHECK(X_WL.translation().z() - 0.05 == Approx(0.0).margin(1e-12));     // stance sole on the ground
  CHECK((X_WL.linear() - Eigen::Matrix3d::Identity()).norm() < 1e-12);  // and flat
  const double swing_clearance = X_WR.translation().z() - 0.05;
  INFO("swing sole height " << swing_clearance << " m, CoM height " << data.p_WCm.z() << " m");
  CHECK(swing_clearance == Approx(0.1).margin(0.02));
  CHECK(data.p_WCm.z() == Approx(0.60).margin(0.02));

  // Top edge of the torso's front face (collision box: x = +0.10 m, z = 0.42 m in T).
  const Eigen::Isometry3d X_WT = stork::dyn::FramePose(model, data, model.FrameIndex("torso"));
  const Eigen::Vector3d p_WTop = X_WT * Eigen::Vector3d(0.10, 0.0, 0.42);
  INFO("torso front face top at " << p_WTop.z() << " m");
  CHECK(p_WTop.z() >= 0.8);
}
