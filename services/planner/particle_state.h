#pragma once
// From the robot to the three particles (docs/planner.md, "State"): torso CoM position and
// velocity from the base pose and twist, swing and stance foot frame positions and velocities by
// forward kinematics (common/dynamics). Pure, no middleware; no allocation per call.

#include <Eigen/Core>

#include "dynamics/dynamics.h"
#include "model/model.h"
#include "tpmpc.h"
#include "types/robot_types.h"

namespace stork::planner {

/// Sets params.torso_mass (the base body), stance_leg_mass / swing_leg_mass (the bodies of each
/// leg) and hip_offset (from the base body's CoM to the hip pitch joint origin, neutral pose:
/// (l_x, l_y, l_z) with hip = p_b + (l_x, +-l_y, -l_z)) from the model, for params.stance.
/// Throws std::runtime_error if the model is not a two-legged Stork-like tree.
void ModelParamsFromUrdf(const dyn::Model& model, TpmpcParams& params);

class ParticleKinematics {
 public:
  /// `model` must outlive this object.
  ParticleKinematics(const dyn::Model& model, Foot stance);

  /// The particle state of `state` (base twist in W, docs/conventions.md): p_b = p_WT + R_WT c_T,
  /// v_b = v_WT + w_WT x (R_WT c_T), p_sw / p_st and v_sw the foot frame origins and velocity.
  const ParticleState& Compute(const FloatingBaseState& state);

  Foot stance() const { return stance_; }
  Foot swing() const { return swing_; }

 private:
  const dyn::Model& model_;
  dyn::Data data_;
  Foot stance_, swing_;
  int stance_frame_, swing_frame_;
  Eigen::Vector3d c_T_;  // torso CoM in T
  Eigen::VectorXd q_, v_;
  ParticleState x_;
};

}  // namespace stork::planner
