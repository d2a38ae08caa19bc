#pragma once
// Kinematic tree of a floating-base robot with revolute joints, built from a URDF. The model is
// constant after construction; the algorithms in dynamics/ take it by const reference together
// with a preallocated dynamics::Data workspace.
//
// Floating-base convention (docs/conventions.md, docs/dynamics.md):
//   q = [p_WB (3), quat_WB (w, x, y, z) (4), joint angles (nj)]          nq = 7 + nj
//   v = [v_WB in W (3), w_WB in W (3), joint rates (nj)]                nv = 6 + nj
// where B is the URDF root link (Stork: the torso T), v_WB is the velocity of B's origin and w_WB
// B's angular velocity, both expressed in the world frame W (Pinocchio's LOCAL_WORLD_ALIGNED).
// Accelerations are the time derivatives of v. Joint k of the caller's joint order sits at
// q[7 + k] and v[6 + k].

#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace stork::dyn {

/// Standard gravity [m/s^2]; the same value as sim::kStandardGravity used by the Simbody oracle.
inline constexpr double kStandardGravity = 9.81;

/// A rigid body (one per URDF link). Bodies are stored parents-first (index 0 is the base).
struct Body {
  std::string name;   ///< URDF link name
  int parent = -1;    ///< index of the parent body; -1 for the floating base
  int joint = -1;     ///< index into Model::joints of the joint from the parent; -1 for the base
  /// Placement of the joint frame J in the parent body P (URDF joint origin). At a zero joint
  /// angle the body frame coincides with J.
  Eigen::Matrix3d R_PJ = Eigen::Matrix3d::Identity();
  Eigen::Vector3d p_PJ = Eigen::Vector3d::Zero();  ///< [m]
  double mass = 0.0;                                ///< [kg]
  Eigen::Vector3d p_BC = Eigen::Vector3d::Zero();   ///< centre of mass C in B [m]
  /// Rotational inertia about C, expressed in B [kg m^2] (URDF inertia re-expressed in B).
  Eigen::Matrix3d I_C_B = Eigen::Matrix3d::Zero();
};

/// An actuated revolute joint.
struct Joint {
  std::string name;
  int body = -1;       ///< the child body it moves
  int q_index = -1;    ///< index into q (7 + joint index)
  int v_index = -1;    ///< index into v (6 + joint index)
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();  ///< unit rotation axis in J (= child frame)
  bool continuous = false;    ///< URDF "continuous": no position limits
  double lower = 0.0;         ///< position limits [rad] (meaningless if continuous)
  double upper = 0.0;
  double effort_limit = 0.0;    ///< [N m]
  double velocity_limit = 0.0;  ///< [rad/s]
  double damping = 0.0;         ///< URDF viscous damping [N m s/rad] (not used by dynamics/)
};

/// A frame fixed to a body: every link has one of the link's name (X_BF = identity); more can be
/// added with Model::AddFrame (e.g. sole points).
struct Frame {
  std::string name;
  int body = -1;
  Eigen::Matrix3d R_BF = Eigen::Matrix3d::Identity();
  Eigen::Vector3d p_BF = Eigen::Vector3d::Zero();  ///< [m]
};

struct Model {
  int nq = 7;
  int nv = 6;
  /// Magnitude of gravity along -z of W [m/s^2].
  double gravity = kStandardGravity;
  std::vector<Body> bodies;    ///< parents first; bodies[0] is the floating base
  std::vector<Joint> joints;   ///< in the caller's (message) order
  std::vector<Frame> frames;   ///< frames[i] for i < bodies.size() is body i's own frame

  int num_bodies() const { return static_cast<int>(bodies.size()); }
  int num_joints() const { return static_cast<int>(joints.size()); }
  /// Indices by name; throw std::out_of_range naming what was not found.
  int JointIndex(std::string_view name) const;
  int FrameIndex(std::string_view name) const;
  int BodyIndex(std::string_view name) const;
  /// Adds a frame fixed to the body or frame `parent_frame`, at X_PF relative to it. Returns its
  /// index. Throws std::invalid_argument if the name is taken, std::out_of_range if no parent.
  int AddFrame(const std::string& name, const std::string& parent_frame,
               const Eigen::Isometry3d& X_PF);
  /// Sum of the body masses [kg].
  double TotalMass() const;
  /// A neutral configuration: base at the origin, identity orientation, joints at zero.
  Eigen::VectorXd NeutralConfiguration() const;
};

/// Whether `text` is well-formed UTF-8 (no truncated, overlong or surrogate sequences). TinyXML,
/// which urdfdom parses with, reads past the end of its buffer on some invalid sequences (found by
/// fuzz_urdf), so LoadUrdfModel refuses such a file before any XML parser sees it.
bool IsValidUtf8(const std::string& text);

/// Builds the model of the URDF at `urdf_path`. The root link is the floating base; every other
/// joint must be revolute or continuous, and `joint_order` must list each of them exactly once
/// (Stork: kJointNames). Throws std::runtime_error naming the file, or the offending joint for an
/// unsupported type, a zero axis or a joint_order mismatch.
Model LoadUrdfModel(const std::string& urdf_path, const std::vector<std::string>& joint_order,
                    double gravity = kStandardGravity);

}  // namespace stork::dyn
