#pragma once
// Simbody model of a URDF robot with a floating base, shared by the simulator and by the tests
// that use Simbody as an independent oracle for common/dynamics.

#include <map>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Simbody.h>

namespace stork::sim {

/// Standard gravity used by Stork's models [m/s^2] (the same value as common/dynamics' default).
inline constexpr double kStandardGravity = 9.81;

/// Simbody model of a URDF robot with a floating base (MobilizedBody::Free) and Pin joints.
///
/// - The URDF root link (the torso) is mobilised by a Free joint from Ground with identity F and M
///   frames, so its Q = [quat_WT (w, x, y, z), p_WT] and U = [w_WT in W, v_WT in W] (v of T's
///   origin). Each revolute/continuous URDF joint is a Pin whose F frame is X_parent_joint rotated
///   so that its z axis is the URDF axis, and whose M frame is that rotation in the child link.
///   Body frames are the URDF link frames.
/// - Mass properties are converted from the URDF's inertia about the CoM (in the inertial frame) to
///   Simbody's inertia about the body origin, in the body frame.
/// - Uniform gravity (-z, magnitude given to BuildSimbodyRobot) is added to `forces` as `gravity`.
///   Joint damping and limits from the URDF are NOT applied: the simulator decides.
/// - Topology is NOT realised: callers add forces/contact to `forces` or their own subsystems,
///   then call system.realizeTopology().
///
/// The subsystems hold references to `system`, so a SimbodyRobot is neither copyable nor movable;
/// it is created on the heap by BuildSimbodyRobot. Members are constructed in declaration order.
struct SimbodyRobot {
  SimbodyRobot() = default;
  SimbodyRobot(const SimbodyRobot&) = delete;
  SimbodyRobot& operator=(const SimbodyRobot&) = delete;
  SimbodyRobot(SimbodyRobot&&) = delete;
  SimbodyRobot& operator=(SimbodyRobot&&) = delete;

  SimTK::MultibodySystem system;
  SimTK::SimbodyMatterSubsystem matter{system};
  SimTK::GeneralForceSubsystem forces{system};
  SimTK::Force::Gravity gravity;                          ///< uniform gravity along -z of Ground
  SimTK::MobilizedBody::Free base;                        ///< the URDF root link (torso)
  std::vector<SimTK::MobilizedBody::Pin> joints;          ///< actuated joints in the caller's order
  std::vector<std::string> joint_names;                   ///< names of `joints`, same order
  std::map<std::string, SimTK::MobilizedBodyIndex> link_index;  ///< by URDF link name

  /// Number of Stork generalised coordinates (7 + joints) and velocities (6 + joints).
  int nq() const { return 7 + static_cast<int>(joints.size()); }
  int nv() const { return 6 + static_cast<int>(joints.size()); }

  /// Stork q (nq) / v (nv) -> Simbody Q/U. q = [p_WT, quat_WT (w, x, y, z), joints],
  /// v = [v_WT in W, w_WT in W, joint rates] (docs/conventions.md). The quaternion is stored as
  /// given (Simbody normalises it when it realises Position). `s` must be realised to Topology.
  /// Throws std::invalid_argument on a size mismatch.
  void SetState(SimTK::State& s, const Eigen::VectorXd& q, const Eigen::VectorXd& v) const;
  /// Simbody Q/U -> Stork q (nq) / v (nv); resizes q and v if needed.
  void GetState(const SimTK::State& s, Eigen::VectorXd& q, Eigen::VectorXd& v) const;
  /// For each Stork v index, the index of the same mobility in Simbody's U (and in the rows and
  /// columns of calcM, calcFrameJacobian, ...). `s` must be realised to Model.
  std::vector<int> UIndexOfV(const SimTK::State& s) const;
};

/// Builds the Simbody model of the URDF at `urdf_path`. `joint_order` lists every movable joint
/// of the URDF (revolute or continuous) in the order used for q and v (Stork: kJointNames).
/// `gravity` is the magnitude of the uniform gravity along -z [m/s^2].
/// Throws std::runtime_error naming the file / joint on a parse error, an unsupported joint type,
/// or a joint_order that does not match the URDF's movable joints.
std::unique_ptr<SimbodyRobot> BuildSimbodyRobot(const std::string& urdf_path,
                                                const std::vector<std::string>& joint_order,
                                                double gravity = kStandardGravity);

}  // namespace stork::sim
