#pragma once
// The stand planner of the WBC (DESIGN.md "Control"): double support -> shift the CoM over the
// stance foot -> lift the swing foot -> hold the one-foot stance. It gives the CoM and torso
// targets of level 2, the swing-foot hold reference and the posture target of level 3, the contact
// mode of each foot for level 1, and a desired load share for the wrench regulariser (76)-(77).
//
// Why the swing foot rolls during the shift: each leg has no ankle-roll joint, so with both soles
// flat every hip stays in its foot's x-z plane; the hip-to-hip distance equals the feet's distance,
// which fixes the torso's roll, yaw and lateral position: the CoM cannot move sideways in flat
// double support (docs/wbc.md). During the shift the swing foot is therefore a line contact on its
// inner sole edge (free to roll about it), which lets the torso roll and the CoM travel towards the
// stance foot while the swing foot still carries load; the lift follows.
//
// Pure, time-driven; no allocation in Update().

#include <algorithm>
#include <array>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "types/robot_types.h"
#include "wbc_config.h"

namespace stork::wbc {

/// Values match msg::StandPhase (idl/wbc_diagnostics.idl).
enum class StandPhase : int { kDoubleSupport = 0, kShift = 1, kLift = 2, kHold = 3, kSafe = 4 };
const char* ToString(StandPhase phase);

/// How level 1 treats a foot.
enum class FootMode : int {
  kFlat,   ///< sole contact: J qdd + Jdot v = 0, wrench in ZMP / friction limits
  kEdge,   ///< line contact on the inner sole edge: free to roll about it, CoP on the edge
  kSwing,  ///< no contact: zero wrench
};

struct StandTargets {
  StandPhase phase = StandPhase::kDoubleSupport;
  std::array<FootMode, kNumFeet> mode{{FootMode::kFlat, FootMode::kFlat}};
  Eigen::Vector3d com_p = Eigen::Vector3d::Zero();  ///< CoM target in W [m]
  Eigen::Vector3d com_v = Eigen::Vector3d::Zero();  ///< [m/s]
  Eigen::Vector3d com_a = Eigen::Vector3d::Zero();  ///< [m/s^2]
  Eigen::Matrix3d R_torso = Eigen::Matrix3d::Identity();  ///< torso orientation target
  /// Per-axis (W) scale of the CoM task weight [-].
  Eigen::Vector3d com_weight = Eigen::Vector3d::Ones();
  Eigen::Vector3d w_torso = Eigen::Vector3d::Zero();      ///< in W [rad/s]
  Eigen::Vector3d dw_torso = Eigen::Vector3d::Zero();     ///< in W [rad/s^2]
  bool swing_active = false;  ///< the swing-foot task is on (lift and hold)
  Eigen::Vector3d swing_p = Eigen::Vector3d::Zero();  ///< swing foot frame origin target in W [m]
  Eigen::Vector3d swing_v = Eigen::Vector3d::Zero();
  Eigen::Vector3d swing_a = Eigen::Vector3d::Zero();
  Eigen::Matrix3d R_swing = Eigen::Matrix3d::Identity();
  Eigen::Vector3d w_swing = Eigen::Vector3d::Zero();   ///< in W [rad/s]
  Eigen::Vector3d dw_swing = Eigen::Vector3d::Zero();  ///< in W [rad/s^2]
  /// Per-axis scale of the swing-foot position weight (lift: height only; hold: all) [-].
  Eigen::Vector3d swing_weight = Eigen::Vector3d::Ones();
  /// Desired share of the weight on each foot (wrench regulariser) [-].
  std::array<double, kNumFeet> load_share{{0.5, 0.5}};
  JointVector posture = JointVector::Zero();  ///< joint posture target [rad]
  /// Lower bound of each loaded foot's normal force [N].
  std::array<double, kNumFeet> min_force{{5.0, 5.0}};
};

/// What a start-up state says about where the robot is in the stand sequence (StandPlanner::Assess).
struct StartAssessment {
  bool on_one_foot = false;  ///< resume in the hold; false: the full sequence from double support
  /// Lowest corner of the swing sole above the stance sole's plane [m].
  double swing_clearance = 0.0;
  bool contacts_known = false;  ///< `contact` came from the estimator
  std::array<bool, kNumFeet> contact{{false, false}};  ///< estimator's foot contacts (Foot order)
  const char* reason = "";  ///< why, for the log (static text)
};

class StandPlanner {
 public:
  explicit StandPlanner(const StandConfig& stand, const ContactConfig& contact);

  /// Back to "not started": the next Update captures the initial state.
  void Reset();

  /// @param t      time since the controller started [s]
  /// @param X_WF   foot frame poses (Foot order)
  /// @param com    measured CoM in W [m]
  /// @param R_WT   measured torso orientation
  /// @param q      measured joint angles [rad]
  const StandTargets& Update(double t, const std::array<Eigen::Isometry3d, kNumFeet>& X_WF,
                             const Eigen::Vector3d& com, const Eigen::Matrix3d& R_WT,
                             const JointVector& q);

  /// Start-up assessment (no state change): on one foot when the swing sole's lowest corner is at
  /// least stand.resume_min_clearance above the stance sole's plane and, if `contact` (the
  /// estimator's, Foot order) is given, the stance foot is loaded and the swing foot is not.
  StartAssessment Assess(const std::array<Eigen::Isometry3d, kNumFeet>& X_WF,
                         const std::array<bool, kNumFeet>* contact) const;

  /// Enters the one-foot hold from the current state instead of the double-support start (a
  /// restarted controller with the robot on one foot). Captures what Update's first call would
  /// (stance sole, hold CoM and torso targets, swing-leg hold posture), then holds the swing foot
  /// where it is and blends the CoM and torso from where they are, and the swing-leg posture from
  /// its current angles, to the hold targets over stand.resume_blend_time (quintic, t = 0 at the
  /// next Update). Reset() returns to the normal start.
  void ResumeHold(const std::array<Eigen::Isometry3d, kNumFeet>& X_WF, const Eigen::Vector3d& com,
                  const Eigen::Matrix3d& R_WT, const JointVector& q);
  /// ResumeHold was called (since the last Reset).
  bool resumed() const { return resumed_; }

  const StandTargets& targets() const { return targets_; }
  Foot stance() const { return stance_; }
  Foot swing() const { return swing_; }
  /// The stance sole centre in W (after the first Update) [m].
  const Eigen::Vector3d& stance_sole_centre() const { return sole_centre_; }
  /// Inner sole edge midpoint of the swing foot, in its foot frame [m].
  Eigen::Vector3d SwingEdgePoint() const;
  /// The final CoM target in W (after the first Update) [m].
  const Eigen::Vector3d& com_hold() const { return com_hold_; }
  /// Time at which the hold starts [s].
  double hold_start_time() const {
    return std::max(stand_.settle_time + stand_.shift_time,
                    stand_.settle_time + stand_.lift_fraction * stand_.shift_time +
                        stand_.lift_time);
  }

 private:
  void Capture(const std::array<Eigen::Isometry3d, kNumFeet>& X_WF, const Eigen::Vector3d& com,
               const Eigen::Matrix3d& R_WT, const JointVector& q);
  /// Update's targets after ResumeHold.
  void UpdateResumed(double t, const Eigen::Vector3d& drift);

  StandConfig stand_;
  ContactConfig contact_;
  Foot stance_, swing_;
  double side_;  // +1: stance foot on the +y side (left stance), -1 otherwise
  bool started_ = false;
  bool lift_captured_ = false;
  bool hold_captured_ = false;
  bool resumed_ = false;

  Eigen::Vector3d com0_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d com_hold_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d sole_centre_ = Eigen::Vector3d::Zero();
  Eigen::Matrix3d R0_ = Eigen::Matrix3d::Identity();
  Eigen::Vector3d torso_rotvec_ = Eigen::Vector3d::Zero();  // log(R0' R_shift), in T0
  Eigen::Matrix3d R_shift_ = Eigen::Matrix3d::Identity();   // torso target at the end of the shift
  Eigen::Vector3d hold_rotvec_ = Eigen::Vector3d::Zero();   // log(R_shift' R_hold), in T_shift
  Eigen::Vector3d com_lift_ = Eigen::Vector3d::Zero();      // CoM target at lift-off
  JointVector q0_ = JointVector::Zero();
  JointVector q_hold_ = JointVector::Zero();
  JointVector q_lift_ = JointVector::Zero();
  Eigen::Vector3d swing_p0_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d swing_p1_ = Eigen::Vector3d::Zero();
  Eigen::Matrix3d R_swing0_ = Eigen::Matrix3d::Identity();
  Eigen::Vector3d swing_rotvec_ = Eigen::Vector3d::Zero();  // log(R_swing0' R_swing1), in F0
  // Resume: torso at the resume and log(R_resume' R_hold), in T_resume.
  Eigen::Matrix3d R_resume_ = Eigen::Matrix3d::Identity();
  Eigen::Vector3d resume_rotvec_ = Eigen::Vector3d::Zero();
  StandTargets targets_;
};

}  // namespace stork::wbc
