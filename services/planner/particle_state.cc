#include "particle_state.h"

#include <cmath>
#include <stdexcept>
#include <string>

namespace stork::planner {
namespace {

const char* SideName(Foot foot) { return foot == Foot::kLeft ? "left" : "right"; }
Foot Other(Foot foot) { return foot == Foot::kLeft ? Foot::kRight : Foot::kLeft; }

// Total mass of the subtree below `root` (root included).
double SubtreeMass(const dyn::Model& model, int root) {
  double mass = 0.0;
  for (int b = 0; b < model.num_bodies(); ++b) {
    for (int a = b; a >= 0; a = model.bodies[static_cast<std::size_t>(a)].parent) {
      if (a == root) {
        mass += model.bodies[static_cast<std::size_t>(b)].mass;
        break;
      }
    }
  }
  return mass;
}

}  // namespace

void ModelParamsFromUrdf(const dyn::Model& model, TpmpcParams& params) {
  try {
    dyn::Data data(model);
    dyn::ForwardKinematics(model, data, model.NeutralConfiguration());  // base at W's origin
    const dyn::Body& base = model.bodies.front();
    const Eigen::Vector3d c_T = base.p_BC;
    auto leg_root = [&](Foot foot) {
      return model.joints[static_cast<std::size_t>(
                              model.JointIndex(std::string(SideName(foot)) + "_hip_yaw"))]
          .body;
    };
    auto hip = [&](Foot foot) -> Eigen::Vector3d {
      const int body = model.joints[static_cast<std::size_t>(
                                        model.JointIndex(std::string(SideName(foot)) + "_hip_pitch"))]
                           .body;
      return data.p_WB[static_cast<std::size_t>(body)];
    };
    params.torso_mass = base.mass;
    params.stance_leg_mass = SubtreeMass(model, leg_root(params.stance));
    params.swing_leg_mass = SubtreeMass(model, leg_root(Other(params.stance)));
    const Eigen::Vector3d d_left = hip(Foot::kLeft) - c_T, d_right = hip(Foot::kRight) - c_T;
    if ((d_left - Eigen::Vector3d(d_right.x(), -d_right.y(), d_right.z())).norm() > 1e-9) {
      throw std::runtime_error("the hips are not mirror images in y");
    }
    params.hip_offset = Eigen::Vector3d(d_left.x(), std::abs(d_left.y()), -d_left.z());
  } catch (const std::out_of_range& e) {
    throw std::runtime_error(std::string("ModelParamsFromUrdf: ") + e.what());
  } catch (const std::runtime_error& e) {
    throw std::runtime_error(std::string("ModelParamsFromUrdf: ") + e.what());
  }
}

ParticleKinematics::ParticleKinematics(const dyn::Model& model, Foot stance)
    : model_(model),
      data_(model),
      stance_(stance),
      swing_(Other(stance)),
      stance_frame_(model.FrameIndex(kFootLinkNames[static_cast<std::size_t>(stance)])),
      swing_frame_(model.FrameIndex(kFootLinkNames[static_cast<std::size_t>(Other(stance))])),
      c_T_(model.bodies.front().p_BC),
      q_(model.NeutralConfiguration()),
      v_(Eigen::VectorXd::Zero(model.nv)) {
  if (model.num_joints() != kNumJoints) {
    throw std::runtime_error("ParticleKinematics: the model has " +
                             std::to_string(model.num_joints()) + " joints, expected " +
                             std::to_string(kNumJoints));
  }
}

const ParticleState& ParticleKinematics::Compute(const FloatingBaseState& s) {
  const Eigen::Quaterniond quat = s.base_orientation.normalized();
  q_.head<3>() = s.base_position;
  q_(3) = quat.w();
  q_(4) = quat.x();
  q_(5) = quat.y();
  q_(6) = quat.z();
  q_.tail<kNumJoints>() = s.joint_position;
  v_.head<3>() = s.base_linear_velocity;
  v_.segment<3>(3) = s.base_angular_velocity;
  v_.tail<kNumJoints>() = s.joint_velocity;
  dyn::ForwardKinematics(model_, data_, q_);
  dyn::ForwardVelocities(model_, data_, v_);

  const Eigen::Vector3d r_TC = quat * c_T_;  // torso CoM relative to T's origin, in W
  x_.p_b = s.base_position + r_TC;
  x_.v_b = s.base_linear_velocity + s.base_angular_velocity.cross(r_TC);
  x_.p_sw = dyn::FramePose(model_, data_, swing_frame_).translation();
  x_.v_sw = dyn::FrameVelocity(model_, data_, swing_frame_).head<3>();
  x_.p_st = dyn::FramePose(model_, data_, stance_frame_).translation();
  x_.hip_rotation = quat.toRotationMatrix();
  return x_;
}

}  // namespace stork::planner
