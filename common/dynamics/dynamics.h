#pragma once
// Rigid-body dynamics of a floating-base tree (model/model.h) over a preallocated workspace.
// Free functions over a const Model and a Data sized for it at construction; no function here
// allocates on the heap (tests/unit/test_dynamics.cc proves it for Update()).
//
// Conventions (docs/dynamics.md):
//   q = [p_WB, quat_WB (w, x, y, z), joints], v = [v_WB in W, w_WB in W, joint rates], B the
//   floating base (Stork: torso T); the quaternion is normalised internally. Equations of motion
//       M(q) v-dot + h(q, v) = S^T tau + sum_i J_i^T w_i
//   with h the Coriolis, centrifugal and gravity terms (gravity g along -z of W, Model::gravity).
//   The base rows of a generalised force are [force (3); torque about B's origin (3)], in W.
//   Frame Jacobians are 6 x nv, rows [linear velocity of the frame origin; angular velocity], in W;
//   their bias J-dot v is [classical acceleration of the origin; angular acceleration] at v-dot = 0.
//   Centroidal momentum h_G = A_G v, rows [linear momentum; angular momentum about the CoM], in W
//   (Wensing & Orin 2016, "Improved computation of the humanoid centroidal dynamics and
//   application for whole-body control", eqs. 12 and 25: A_G from the CRBA, A_G-dot v from the
//   RNEA's base wrench without gravity).
//
// Internally every spatial quantity is expressed in W about a point O fixed in W that coincides
// with the base origin at the current instant (spatial vectors [angular; linear]); this keeps the
// base's motion subspace the identity and the numbers independent of where the robot stands.

#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "model/model.h"

namespace stork::dyn {

using Vector6d = Eigen::Matrix<double, 6, 1>;
using Matrix6Xd = Eigen::Matrix<double, 6, Eigen::Dynamic>;
using Matrix3Xd = Eigen::Matrix<double, 3, Eigen::Dynamic>;

/// Workspace and results for one Model. Construct once (allocates), reuse every tick.
struct Data {
  /// `task_frames` are frame indices whose Jacobians and biases Update() computes (Stork: feet).
  explicit Data(const Model& model, std::vector<int> task_frames = {});

  int nq = 0;
  int nv = 0;
  int num_bodies = 0;

  // ---- ForwardKinematics ---------------------------------------------------------------------
  std::vector<Eigen::Matrix3d> R_WB;  ///< body orientations in W, per body
  std::vector<Eigen::Vector3d> p_WB;  ///< body origins in W [m], per body
  Eigen::Vector3d p_WO = Eigen::Vector3d::Zero();  ///< reference point O (= base origin) [m]
  double total_mass = 0.0;                         ///< [kg]

  // ---- CompositeRigidBody --------------------------------------------------------------------
  Eigen::MatrixXd M;      ///< mass matrix (nv x nv), symmetric positive definite
  Matrix6Xd A_G;          ///< centroidal momentum matrix (6 x nv), rows [linear; angular about CoM]
  Eigen::Vector3d p_WCm = Eigen::Vector3d::Zero();  ///< centre of mass in W [m]
  Matrix3Xd J_Cm;         ///< CoM Jacobian (3 x nv) = A_G linear rows / total_mass
  Eigen::Matrix3d I_G = Eigen::Matrix3d::Zero();    ///< centroidal composite inertia in W

  // ---- ForwardVelocities + NonlinearEffects --------------------------------------------------
  Eigen::VectorXd h;      ///< nonlinear effects (nv): Coriolis, centrifugal, gravity
  Eigen::Vector3d v_WCm = Eigen::Vector3d::Zero();  ///< CoM velocity in W [m/s] (needs CRBA too)
  Vector6d h_G = Vector6d::Zero();        ///< centroidal momentum [p; L_G] (needs CRBA too)
  Vector6d A_G_dot_v = Vector6d::Zero();  ///< A_G-dot v (6)

  // ---- Task frames (Update) ------------------------------------------------------------------
  std::vector<int> task_frames;          ///< frame indices
  std::vector<Eigen::Isometry3d> X_WF;   ///< pose of each task frame
  std::vector<Matrix6Xd> J_F;            ///< 6 x nv Jacobian of each task frame
  std::vector<Vector6d> J_F_dot_v;       ///< bias J-dot v of each task frame

  // ---- Internal per-body workspace (spatial vectors in W about O, [angular; linear]) --------
  std::vector<Eigen::Vector3d> axis_W;   ///< joint axis in W (unused for the base)
  std::vector<Eigen::Vector3d> r_OB;     ///< p_WB - p_WO
  std::vector<Eigen::Vector3d> r_OC;     ///< body CoM - p_WO
  std::vector<Eigen::Matrix3d> I_C_W;    ///< rotational inertia about the CoM, in W
  std::vector<Eigen::Vector3d> S_lin;    ///< linear part of the joint motion subspace, r_OB x axis
  std::vector<Vector6d> V;               ///< body spatial velocity
  std::vector<Vector6d> A_bias;          ///< body spatial acceleration at v-dot = 0, no gravity
  std::vector<Vector6d> F;               ///< RNEA body wrench, accumulated over the subtree
  std::vector<double> c_mass;            ///< composite mass
  std::vector<Eigen::Vector3d> c_first;  ///< composite first moment about O
  std::vector<Eigen::Matrix3d> c_I_O;    ///< composite rotational inertia about O, in W
  std::vector<Vector6d> c_F;             ///< composite inertia times the joint motion subspace
  bool velocities_valid = false;
};

/// Body poses and world inertias at q (nq). Everything else needs this first.
void ForwardKinematics(const Model& model, Data& data, const Eigen::Ref<const Eigen::VectorXd>& q);

/// Body spatial velocities and velocity-product accelerations at v (nv). Needs ForwardKinematics.
void ForwardVelocities(const Model& model, Data& data, const Eigen::Ref<const Eigen::VectorXd>& v);

/// CRBA: data.M, data.A_G, data.I_G, data.p_WCm, data.J_Cm. Needs ForwardKinematics.
void CompositeRigidBody(const Model& model, Data& data);

/// RNEA at v-dot = 0: data.h, data.A_G_dot_v; and, if CompositeRigidBody ran for the same q,
/// data.h_G and data.v_WCm. Needs ForwardVelocities.
void NonlinearEffects(const Model& model, Data& data);

/// Pose of frame `frame` in W. Needs ForwardKinematics.
Eigen::Isometry3d FramePose(const Model& model, const Data& data, int frame);

/// 6 x nv Jacobian of `frame` ([linear; angular] in W) into J (resized only if its size differs).
/// Needs ForwardKinematics.
void FrameJacobian(const Model& model, const Data& data, int frame, Matrix6Xd& J);

/// Frame velocity [linear velocity of the origin; angular velocity] in W. Needs ForwardVelocities.
Vector6d FrameVelocity(const Model& model, const Data& data, int frame);

/// Bias J-dot v of `frame`: [classical acceleration of its origin; angular acceleration] in W at
/// v-dot = 0 (no gravity). Needs ForwardVelocities.
Vector6d FrameBias(const Model& model, const Data& data, int frame);

/// Everything the WBC needs for one tick: ForwardKinematics, ForwardVelocities,
/// CompositeRigidBody, NonlinearEffects, and pose, Jacobian and bias of every task frame.
/// Throws std::invalid_argument on a q, v or data size mismatch.
void Update(const Model& model, Data& data, const Eigen::Ref<const Eigen::VectorXd>& q,
            const Eigen::Ref<const Eigen::VectorXd>& v);

}  // namespace stork::dyn
