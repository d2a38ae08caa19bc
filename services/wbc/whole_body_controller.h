#pragma once
// The whole-body controller of stork-wbc: the three-level hierarchical QP of paper section 3
// (Table 1, equations (60)-(93)) with the stance-foot contact at level 1 (DESIGN.md "Control").
//
// Decision vector Y = [qdd (16); w_left (6); w_right (6)] (63), see Layout. Each wrench is the
// ground wrench on the foot, [force; torque about the foot frame origin], in W.
//
//   level 1  tasks: floating-base dynamics (65); per foot: contact J qdd + Jdot v = 0 (flat sole),
//                   a rolling line contact on the inner sole edge (shift phase), or zero wrench
//                   (swing foot)
//            ineq.: joint torque limits (78)-(83) from the URDF effort limits
//   level 2  tasks: CoM / linear momentum PD (66)-(68), torso orientation PD (69)-(71)
//            ineq.: ZMP (84)-(88) and friction pyramid (89)-(93) of every loaded foot
//   level 3  tasks: swing foot position and orientation (72)-(75), contact wrench (76)-(77), joint
//                   posture regulariser (low weight; fixes the null space left by the tasks above)
//   torques  tau = S_j (M qdd + h - J_c' w) (79) (+ the URDF joint damping times qd)
//
// Pure core: no middleware. Sized at construction; Step() makes no heap allocation. Never a NaN
// torque: a non-finite state, a stale state (caller says so) or a failed level-1 solve gives the
// safe damping torque -D qd, flagged in the output.

#include <array>
#include <cstdint>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "dynamics/dynamics.h"
#include "model/model.h"
#include "qp/hierarchical_qp.h"
#include "stand_planner.h"
#include "types/robot_types.h"
#include "wbc_config.h"

namespace stork::wbc {

/// Where everything sits in the decision vector Y (63).
struct Layout {
  static constexpr int kNv = 16;         ///< generalised accelerations
  static constexpr int kQdd = 0;         ///< qdd starts here
  static constexpr int kBase = 0;        ///< base rows [v_WT-dot; w_WT-dot] (6)
  static constexpr int kJoints = 6;      ///< joint accelerations (10)
  static constexpr int kWrenchSize = 6;  ///< per foot [force; torque]
  static constexpr int kSize = kNv + kNumFeet * kWrenchSize;  ///< 28
  /// First index of foot f's wrench.
  static constexpr int Wrench(Foot f) { return kNv + kWrenchSize * static_cast<int>(f); }
  static constexpr int Wrench(int f) { return kNv + kWrenchSize * f; }
};

using VectorY = Eigen::Matrix<double, Layout::kSize, 1>;

/// The swing-foot reference of one tick (from a SwingPlan, or none).
struct SwingReference {
  Eigen::Vector3d p = Eigen::Vector3d::Zero();  ///< swing foot frame origin in W [m]
  Eigen::Vector3d v = Eigen::Vector3d::Zero();  ///< [m/s]
  Eigen::Vector3d a = Eigen::Vector3d::Zero();  ///< [m/s^2]
};

/// Everything a tick produces.
struct WbcOutput {
  TorqueCommand command;  ///< stamp = the state's stamp
  StandPhase phase = StandPhase::kDoubleSupport;
  std::array<qp::Status, 3> level_status{{qp::Status::kInvalidInput, qp::Status::kInvalidInput,
                                          qp::Status::kInvalidInput}};
  std::array<double, 3> level_residual{{0.0, 0.0, 0.0}};
  bool safe_mode = false;      ///< torques are the safe damping (stale / non-finite / failed)
  bool level1_failed = false;  ///< the level-1 QP did not solve
  bool plan_used = false;      ///< a swing reference from the planner was tracked
  Eigen::Vector3d com_error = Eigen::Vector3d::Zero();    ///< target - actual, W [m]
  Eigen::Vector3d torso_error = Eigen::Vector3d::Zero();  ///< log(R_target R'), W [rad]
  Eigen::Vector3d swing_error = Eigen::Vector3d::Zero();  ///< reference - actual, W [m]
  Eigen::Vector3d com_target = Eigen::Vector3d::Zero();   ///< [m]
  Eigen::Vector3d com = Eigen::Vector3d::Zero();          ///< measured (model) CoM [m]
  Eigen::Vector3d com_velocity = Eigen::Vector3d::Zero(); ///< [m/s]
  Eigen::Vector3d swing_target = Eigen::Vector3d::Zero(); ///< swing reference tracked [m]
  Eigen::Vector3d swing_position = Eigen::Vector3d::Zero();  ///< measured swing foot [m]
  Eigen::Vector3d stance_position = Eigen::Vector3d::Zero(); ///< measured stance foot frame origin [m]
  Eigen::Vector3d angular_momentum = Eigen::Vector3d::Zero();  ///< centroidal, W [kg m^2/s]
  VectorY solution = VectorY::Zero();  ///< Y of the last successful solve
  double solve_time_us = 0.0;  ///< dynamics update + three levels + torques [us]
};

/// The start-up decision of WholeBodyController::Resume.
struct ResumeDecision {
  /// kHold: resumed on one foot; kDoubleSupport: the full stand sequence (the normal start).
  StandPhase phase = StandPhase::kDoubleSupport;
  StartAssessment assessment;  ///< what the state said (clearance, contacts, reason)
};

class WholeBodyController {
 public:
  /// Loads the URDF of config.urdf. Throws std::runtime_error on a bad model.
  explicit WholeBodyController(const WbcConfig& config);
  WholeBodyController(const WholeBodyController&) = delete;
  WholeBodyController& operator=(const WholeBodyController&) = delete;

  /// Back to the double-support start (the next Step captures the initial state).
  void Reset();

  /// Start-up entry point (a stork-wbc may be a restart with the robot already on one foot):
  /// decides from the first estimated state where the robot is in the stand sequence. On one foot
  /// (StandPlanner::Assess: the swing sole lifted; with `contact`, the estimator's foot contacts in
  /// Foot order, also the stance foot loaded and the swing foot not) the stand planner enters the
  /// hold there (StandPlanner::ResumeHold: the swing foot held where it is, CoM, torso and swing
  /// posture blended to the hold targets) and the clock starts at this state's stamp. Otherwise
  /// nothing changes: the next Step starts the full sequence at double support exactly as without
  /// Resume. Call before the first Step (or after Reset()); throws std::logic_error otherwise.
  /// A non-finite state decides double support (Step then answers it with the safe torque).
  /// Start-up only: allocates.
  ResumeDecision Resume(const FloatingBaseState& state,
                        const std::array<bool, kNumFeet>* contact = nullptr);

  /// One control tick.
  /// @param state  floating-base state (base twist in W, docs/conventions.md)
  /// @param swing  swing-foot reference from the planner, or nullptr (used only by the tpmpc
  ///               scheme in the one-foot hold; wbc-only keeps the hold reference)
  /// @param stale  the caller has no fresh state: safe damping torque
  const WbcOutput& Step(const FloatingBaseState& state, const SwingReference* swing = nullptr,
                        bool stale = false);

  const WbcOutput& output() const { return out_; }
  const WbcConfig& config() const { return config_; }
  const dyn::Model& model() const { return model_; }
  const dyn::Data& data() const { return data_; }
  const StandPlanner& stand() const { return stand_; }
  const qp::HierarchicalQp& hqp() const { return hqp_; }
  /// Level matrices of the last Step (for tests): A_1 (rows used: level_rows(0)), C_1, ...
  const Eigen::MatrixXd& task_matrix(int level) const { return A_[level]; }
  const Eigen::VectorXd& task_vector(int level) const { return b_[level]; }
  int task_rows(int level) const { return m_[level]; }
  const Eigen::VectorXd& task_weights(int level) const { return w_[level]; }
  const Eigen::MatrixXd& ineq_matrix(int level) const { return C_[level]; }
  const Eigen::VectorXd& ineq_lower(int level) const { return l_[level]; }
  const Eigen::VectorXd& ineq_upper(int level) const { return u_[level]; }
  int ineq_rows(int level) const { return p_[level]; }
  /// URDF effort limits [N m] (message order).
  const JointVector& torque_limits() const { return tau_limit_; }
  /// Torques of Y for the current dynamics, (79), without damping compensation.
  void Torques(const VectorY& Y, JointVector& tau) const;

 private:
  void SafeTorque(const FloatingBaseState& state);
  void BuildLevel1(const StandTargets& g);
  void BuildLevel2(const StandTargets& g);
  void BuildLevel3(const StandTargets& g, const SwingReference* swing);
  void AddFootInequalities(int foot, double min_force, int& row);

  WbcConfig config_;
  dyn::Model model_;
  dyn::Data data_;
  std::array<int, kNumFeet> foot_frame_{};
  StandPlanner stand_;
  qp::HierarchicalQp hqp_;
  JointVector tau_limit_ = JointVector::Zero();
  JointVector damping_ = JointVector::Zero();

  Eigen::VectorXd q_, v_;
  std::array<Eigen::MatrixXd, 3> A_, C_;
  std::array<Eigen::VectorXd, 3> b_, w_, l_, u_;
  std::array<int, 3> m_{}, p_{};
  bool started_ = false;
  std::int64_t t0_ns_ = 0;
  WbcOutput out_;
};

}  // namespace stork::wbc
