#pragma once
// Configuration of the whole-body controller and its stand planner (deploy/config/wbc.yaml
// documents every field with its default and unit). Loaded and validated at start-up; an unknown
// or out-of-range field is a config::ConfigError naming the file, the line and the key.

#include <string>

#include <Eigen/Core>

#include "types/robot_types.h"

namespace stork::wbc {

/// Swing-foot reference source (DESIGN.md "Schemes").
enum class Scheme { kTpmpc, kWbcOnly };
const char* ToString(Scheme scheme);
/// "tpmpc" | "wbc-only"; throws std::invalid_argument otherwise.
Scheme ParseScheme(const std::string& name);

/// PD gains of the task accelerations (paper (66), (69), (72)); per axis x, y, z of W.
struct WbcGains {
  Eigen::Vector3d com_kp{60.0, 60.0, 100.0};       ///< (66) K_p,0 [1/s^2]
  Eigen::Vector3d com_kd{16.0, 16.0, 20.0};        ///< (66) K_d,0 [1/s]
  Eigen::Vector3d torso_kp{150.0, 150.0, 100.0};   ///< (69) K_p,1 [1/s^2]
  Eigen::Vector3d torso_kd{25.0, 25.0, 20.0};      ///< (69) K_d,1 [1/s]
  Eigen::Vector3d swing_kp{150.0, 150.0, 150.0};   ///< (72) K_p,2, position [1/s^2]
  Eigen::Vector3d swing_kd{25.0, 25.0, 25.0};      ///< (72) K_d,2, position [1/s]
  Eigen::Vector3d swing_rot_kp{100.0, 100.0, 100.0};  ///< (72) K_p,2, orientation [1/s^2]
  Eigen::Vector3d swing_rot_kd{20.0, 20.0, 20.0};     ///< (72) K_d,2, orientation [1/s]
  double posture_kp = 30.0;   ///< joint-posture regulariser (level 3) [1/s^2]
  double posture_kd = 8.0;    ///< [1/s]
  double contact_kd = 10.0;   ///< stance-foot velocity damping in the contact row (level 1) [1/s]
};

/// Task weights inside a level (the diagonal Q_i of (62)).
struct WbcWeights {
  double com = 10.0;              ///< level 2: CoM (66)-(68) [-]
  double torso = 1.0;             ///< level 2: torso orientation (69)-(71) [-]
  double swing_position = 1.0;    ///< level 3: swing foot position (72)-(75) [-]
  double swing_orientation = 0.3; ///< level 3: swing foot orientation [-]
  double wrench = 0.003;          ///< level 3: contact wrench (76)-(77), per N or N m [-]
  double posture = 0.05;          ///< level 3: joint posture regulariser [-]
  /// level 3, hold phase: posture regulariser weight on the swing-leg joints; < 0 = `posture` [-]
  double hold_swing_posture = -1.0;
};

/// Sole and contact model (the sole relative to the foot frame F, which sits on the ankle axis).
struct ContactConfig {
  double sole_length = 0.22;        ///< along x of F [m]
  double sole_width = 0.10;         ///< along y of F [m]
  double sole_centre_x = 0.02;      ///< sole centre ahead of the ankle [m]
  double sole_depth = 0.05;         ///< d of (84): ankle axis above the sole [m]
  double zmp_margin = 0.01;         ///< ZMP (84)-(88) kept this far inside the sole edges [m]
  double friction = 0.6;            ///< mu of (89)-(93) (below the ground's 0.8-0.9) [-]
  double min_normal_force = 5.0;    ///< f_z lower bound of a loaded foot [N]
  double torque_limit_scale = 0.98; ///< joint torques kept within this fraction of the URDF limit [-]
  /// Joint position limits (level 2): qdd keeps q within [lower + margin, upper - margin] when
  /// braking over limit_horizon [rad].
  double joint_limit_margin = 0.05;
  double knee_min = 0.15;           ///< knee kept bent at least this much (no straight-leg singularity) [rad]
  double limit_horizon = 0.08;      ///< [s]
  /// Shift phase, the swing foot rolling on its inner edge: true lets its CoP anywhere in the sole
  /// (5 kinematic rows, the roll is a few mrad, inside the ground's compliance); false puts the CoP
  /// on the edge line (6th row: no torque about the edge). With the hips 0.12 m apart the edge is
  /// only 0.01 m from the CoM's start, too close for the ZMP to push the CoM over (docs/wbc.md).
  bool edge_cop_whole_sole = true;
};

/// The stand planner: double support -> shift the CoM -> lift the swing foot -> hold.
struct StandConfig {
  Foot stance = Foot::kLeft;        ///< the foot the robot stands on
  double settle_time = 0.3;         ///< double support before the shift [s]
  double shift_time = 1.6;          ///< CoM shift, swing foot rolling on its inner edge [s]
  double lift_time = 0.8;           ///< swing foot lift [s]
  /// The lift starts at this fraction of the shift: the CoM is then still moving towards the
  /// stance foot, fast enough for its capture point to lie inside the stance sole (docs/wbc.md) [-].
  double lift_fraction = 0.45;
  /// Lower bound of the stance foot's normal force while the swing foot still touches: keeps the
  /// stance sole from chattering in and out of contact when the ZMP is near the swing foot [N].
  double shift_min_stance_force = 60.0;
  /// CoM target relative to the stance sole centre: x forward, y towards the swing side, z up
  /// (z: height above the sole) [m].
  Eigen::Vector3d com_offset{0.0, 0.02, 0.58};
  /// Torso orientation target: roll towards the stance side, pitch forward, yaw towards the
  /// stance side [rad].
  Eigen::Vector3d torso_rpy{0.25, 0.0, 0.0};
  /// Torso target at the end of the shift (same convention); with both feet down the CoM moves
  /// sideways only by the torso roll (hips +-0.06 m: ~0.11 m per rad), so the shift rolls as far
  /// as the stance hip-roll limit allows; the lift then blends it to torso_rpy [rad].
  Eigen::Vector3d shift_torso_rpy{0.25, 0.0, 0.0};
  /// Weight scale of the CoM task's lateral (W y) row before the lift: the lateral CoM follows the
  /// torso roll instead of fighting it [-].
  double shift_com_lateral_weight = 1.0;
  /// Swing foot hold position relative to its lift-off position: x forward, y towards the stance
  /// side, z up [m].
  Eigen::Vector3d swing_lift{0.0, 0.0, 0.06};
  /// Swing foot orientation at the end of the lift, about the stance foot's heading: roll and yaw
  /// towards the stance side, pitch (toe down) forward [rad]. With no ankle roll the swing sole
  /// cannot stay flat when the swing leg crosses; this keeps the orientation task consistent with
  /// swing_posture (docs/wbc.md).
  Eigen::Vector3d swing_rpy{0.0, 0.0, 0.0};
  /// Lift shape: the height rises over the first lift_height_fraction of lift_time, the horizontal
  /// motion starts at lift_horizontal_start of lift_time (the sole clears the ground first) [-].
  double lift_height_fraction = 0.5;
  double lift_horizontal_start = 0.25;
  /// The CoM and torso blend from the shift to the hold starts at this fraction of lift_time, so
  /// that the swing leg is lifted forward (posture) before the lateral CoM task crosses it [-].
  double lift_com_start = 0.0;
  /// Swing foot hold posture: hip yaw, hip roll (both towards the stance side), hip pitch, knee,
  /// ankle pitch [rad]; the posture regulariser's target for the swing leg in lift and hold.
  Eigen::Matrix<double, 5, 1> swing_posture{(Eigen::Matrix<double, 5, 1>() << 0.0, 0.0, -0.5, 1.0,
                                             -0.5).finished()};
  /// Resume (WholeBodyController::Resume, a restarted stork-wbc): the robot counts as on one foot
  /// when the lowest corner of the swing sole is at least this far above the stance sole's plane
  /// (and, where the estimator's contacts are known, the swing foot is unloaded and the stance foot
  /// loaded) [m].
  double resume_min_clearance = 0.02;
  /// Resume on one foot: the CoM, torso, and swing-leg posture targets blend (quintic) from where
  /// the robot is to the hold targets over this time [s].
  double resume_blend_time = 1.0;
};

struct SafeConfig {
  double damping = 3.0;  ///< joint damping torque of the safe mode [N m s/rad]
};

struct WbcConfig {
  std::string urdf;                ///< robot description; default the shipped robot
  Scheme scheme = Scheme::kTpmpc;
  double control_period = 0.001;   ///< [s]
  /// Time into the SwingPlan at which the swing reference is sampled (0 = the plan's start) [s].
  double plan_lookahead = 0.0;
  bool damping_compensation = true;  ///< add the URDF joint damping times qd to the torques
  /// Tikhonov weight of each level relative to its largest Gauss-Newton diagonal
  /// (qp::HierarchicalQpSettings::regularisation). It must keep every level's Hessian positive
  /// definite for the dense QP's Cholesky test (pd_threshold 1e-9), else the solver falls back to
  /// slow proximal iterations [-].
  double qp_regularisation = 1e-7;
  WbcGains gains;
  WbcWeights weights;
  ContactConfig contact;
  StandConfig stand;
  SafeConfig safe;
};

/// Defaults with urdf set to `urdf`.
WbcConfig DefaultWbcConfig(const std::string& urdf);
/// Reads `path`; absent fields keep their defaults. Throws config::ConfigError.
WbcConfig LoadWbcConfig(const std::string& path);
WbcConfig LoadWbcConfigString(const std::string& text, const std::string& name,
                              const std::string& base_dir);

}  // namespace stork::wbc
