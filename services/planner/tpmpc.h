#pragma once
// Three-particle model predictive control (TP-MPC), paper section 2 (docs/planner.md).
//
// The robot is three point masses in the world frame W: the torso at its centre of mass p_b, the
// stance leg and the swing leg, each with its mass at the midpoint of its hip and its foot (4)-(5).
// The state is x = [p_b, p_sw, v_b, v_sw] (12), the input u = [a_b, a_sw] (6), both in W; p_sw is
// the swing foot frame F's origin (ankle axis). The model (8) is a double integrator with step dt;
// the whole-body CoM is p_CoM = C x + D (9). The cost (10) weighs the CoM position (Q), the CoM
// velocity (T), the swing foot position and velocity (S), the torso position and velocity (W) and
// the input (R) over n steps; the swing leg length (16) is bounded by eight linear inequalities per
// step. Condensing (22)-(59) gives a QP in U = [u_0; ...; u_{n-1}] (6n) whose Hessian is constant:
// it is built and factorised once, at construction; each Plan() builds g and the bounds from
// x_0 and solves. Plan() makes no heap allocation.
//
// Pure core: no middleware, no robot model; only Eigen and the dense QP of common/qp.

#include <array>

#include <Eigen/Core>

#include "qp/dense_qp.h"
#include "types/robot_types.h"

namespace stork::planner {

/// Largest horizon a SwingPlan message carries (idl/swing_plan.idl).
inline constexpr int kMaxHorizon = 64;

using Vector12d = Eigen::Matrix<double, 12, 1>;
using Vector6d = Eigen::Matrix<double, 6, 1>;

/// Diagonal weights of the cost (10). Each entry weighs the x, y, z component of its term.
struct TpmpcWeights {
  Eigen::Vector3d Q{2000.0, 2000.0, 500.0};       ///< CoM position error [1/m^2]
  Eigen::Vector3d T{50.0, 50.0, 10.0};            ///< CoM velocity (reference 0) [s^2/m^2]
  Eigen::Vector3d S_position{20.0, 20.0, 20.0};   ///< swing foot position error [1/m^2]
  Eigen::Vector3d S_velocity{1.0, 1.0, 1.0};      ///< swing foot velocity error [s^2/m^2]
  Eigen::Vector3d W_position{200.0, 200.0, 200.0};  ///< torso position error [1/m^2]
  Eigen::Vector3d W_velocity{10.0, 10.0, 10.0};   ///< torso velocity error [s^2/m^2]
  Eigen::Vector3d R_torso{0.1, 0.1, 0.1};         ///< torso acceleration [s^4/m^2], > 0
  Eigen::Vector3d R_swing{0.01, 0.01, 0.01};      ///< swing foot acceleration [s^4/m^2], > 0
};

/// Everything that fixes the QP. Validate() (called by the constructor) throws
/// std::invalid_argument naming the offending field.
struct TpmpcParams {
  int horizon = 20;            ///< n, prediction steps [-], 1..kMaxHorizon
  double dt = 0.02;            ///< prediction step [s]; horizon n * dt = 0.4 s
  double torso_mass = 22.0;    ///< m_b [kg]
  double stance_leg_mass = 11.5;  ///< m_st [kg]
  double swing_leg_mass = 11.5;   ///< m_sw [kg]
  /// (l_x, l_y, l_z): a hip joint (hip roll/pitch axes) sits at p_b + (l_x, +-l_y, -l_z), + on the
  /// left (4)-(5). Default from the URDF: torso CoM (0.02, 0, 0.18) in T, hips (0, +-0.06, -0.05).
  Eigen::Vector3d hip_offset{-0.02, 0.06, 0.23};  ///< [m]
  /// The stance side. The paper's (4)-(5) are written for a left stance (stance hip at +l_y).
  Foot stance = Foot::kLeft;
  /// L_leg: bound on the Manhattan distance |d|_1 from the swing hip to the swing foot frame (16)
  /// [m]. As |d|_2 <= |d|_1 <= sqrt(3) |d|_2, it admits every point within L/sqrt(3) of the hip
  /// and none beyond L (docs/planner.md explains the default).
  double leg_length_max = 0.95;
  TpmpcWeights weights;
  /// Time between two Plan() calls [s]; a fallback plan is the last solved plan advanced by this
  /// much per failed call.
  double control_period = 0.001;
  /// Active-set iteration limit per solve; 0: the solver's default.
  int max_qp_iterations = 0;
  /// Start each solve from the previous solve's active set.
  bool warm_start = true;

  void Validate() const;
};

/// The three-particle state at the current tick and the stance foot position, all in W.
struct ParticleState {
  Eigen::Vector3d p_b = Eigen::Vector3d::Zero();   ///< torso CoM [m]
  Eigen::Vector3d p_sw = Eigen::Vector3d::Zero();  ///< swing foot frame origin [m]
  Eigen::Vector3d v_b = Eigen::Vector3d::Zero();   ///< [m/s]
  Eigen::Vector3d v_sw = Eigen::Vector3d::Zero();  ///< [m/s]
  Eigen::Vector3d p_st = Eigen::Vector3d::Zero();  ///< stance foot frame origin [m]
  /// The torso orientation R_WT at x_0. The hip offsets (l_x, +-l_y, -l_z) are fixed in the torso
  /// frame, so in W a hip sits at p_b + R_WT h (held constant over the horizon; the model stays
  /// linear). Identity = the paper's upright torso. The one-foot hold rolls the torso ~0.2 rad,
  /// which moves the hips ~5 cm sideways against an upright model (docs/planner.md).
  Eigen::Matrix3d hip_rotation = Eigen::Matrix3d::Identity();

  /// x = [p_b, p_sw, v_b, v_sw].
  Vector12d x() const;
  bool AllFinite() const;
};

/// References of (10), constant over the horizon (the one-foot hold). The CoM velocity reference is
/// 0 (10).
struct TpmpcReference {
  Eigen::Vector3d p_com = Eigen::Vector3d::Zero();  ///< p_CoM,ref [m]
  Eigen::Vector3d p_sw = Eigen::Vector3d::Zero();   ///< swing foot position reference [m]
  Eigen::Vector3d v_sw = Eigen::Vector3d::Zero();   ///< swing foot velocity reference [m/s]
  Eigen::Vector3d p_b = Eigen::Vector3d::Zero();    ///< torso CoM position reference [m]
  Eigen::Vector3d v_b = Eigen::Vector3d::Zero();    ///< torso CoM velocity reference [m/s]
  /// Added to D of (9): the measured whole-body CoM minus the model's CoM at x_0, so that the
  /// model's CoM matches the robot's (0 uses the model as it is) [m].
  Eigen::Vector3d com_offset = Eigen::Vector3d::Zero();

  bool AllFinite() const;
};

/// The plan: entry k (0 <= k < n) is the prediction at t_0 + (k+1) dt, except the accelerations:
/// swing_acceleration.col(k) = a_sw of u_k, constant from t_0 + k dt to t_0 + (k+1) dt.
struct SwingPlanResult {
  int horizon = 0;
  double dt = 0.0;                   ///< [s]
  Eigen::Matrix3Xd swing_position;   ///< 3 x n, swing foot frame origin in W [m]
  Eigen::Matrix3Xd swing_velocity;   ///< 3 x n [m/s]
  Eigen::Matrix3Xd swing_acceleration;  ///< 3 x n [m/s^2]
  Eigen::Matrix3Xd torso_position;   ///< 3 x n, torso CoM in W [m]
  Eigen::Matrix3Xd com_position;     ///< 3 x n, model CoM (9) incl. com_offset [m]
  /// Status of this call's QP (kInvalidInput for non-finite input; kOptimal for a hold plan).
  qp::Status status = qp::Status::kInvalidInput;
  /// True when this is not this call's solution: the last solved plan advanced in time (or, before
  /// any, a hold at the current swing position).
  bool shifted = false;
  /// False only when no plan was ever available and the input was not finite (entries are zero).
  bool valid = false;
  int iterations = 0;         ///< active-set iterations of this call's QP [-]
  double solve_time_us = 0;   ///< wall time of building g and the bounds, solving, rolling out [us]
};

class TpmpcPlanner {
 public:
  /// Builds the condensed matrices, H (46) and the constraint matrix (48), and factorises H.
  /// Throws std::invalid_argument on bad params, std::runtime_error if H cannot be factorised.
  explicit TpmpcPlanner(const TpmpcParams& params);

  /// Solves the QP at x_0 and returns the plan. On a failed solve or a non-finite input, returns
  /// the previous plan advanced by control_period, flagged `shifted`. No heap allocation.
  const SwingPlanResult& Plan(const ParticleState& x0, const TpmpcReference& ref);

  /// Publishes a hold plan: the swing foot stays at x0.p_sw (velocity and acceleration zero), the
  /// torso at x0.p_b. Used before the one-foot hold. Forgets the QP's warm start. No allocation.
  const SwingPlanResult& Hold(const ParticleState& x0, const TpmpcReference& ref);

  const SwingPlanResult& result() const { return result_; }
  const TpmpcParams& params() const { return params_; }
  int num_variables() const { return 6 * params_.horizon; }
  int num_constraints() const { return 8 * params_.horizon; }

  // ---- The model and the condensed QP, for tests and analysis ----------------------------------
  /// A and B of (8).
  const Eigen::Matrix<double, 12, 12>& A() const { return A_; }
  const Eigen::Matrix<double, 12, 6>& B() const { return B_; }
  /// C of (9) and F of (13) (3 x 12).
  const Eigen::Matrix<double, 3, 12>& C() const { return C_; }
  const Eigen::Matrix<double, 3, 12>& F() const { return F_; }
  /// D of (9) for a stance foot at p_st (without com_offset), hips of an upright torso.
  Eigen::Vector3d D(const Eigen::Vector3d& p_st) const;
  /// D of (9) at x_0: the stance foot x0.p_st, hip offsets turned by x0.hip_rotation.
  Eigen::Vector3d D(const ParticleState& x0) const;
  /// A~ (12n x 12) and B~ (12n x 6n) of (23).
  const Eigen::MatrixXd& A_tilde() const { return A_tilde_; }
  const Eigen::MatrixXd& B_tilde() const { return B_tilde_; }
  /// H_qp of (46) (6n x 6n).
  const Eigen::MatrixXd& H() const { return H_; }
  /// A_qp (8n x 6n) of the leg-length rows A_qp U <= ub_qp.
  const Eigen::MatrixXd& A_qp() const { return A_qp_; }
  /// Fills g_qp (47) and ub_qp for x_0 and the references (the same code Plan() uses).
  void BuildLinearTerms(const ParticleState& x0, const TpmpcReference& ref, Eigen::VectorXd& g,
                        Eigen::VectorXd& ub) const;
  /// The constant c of the condensed cost J(U) = 1/2 U'HU + g'U + c, which equals (10).
  double CostConstant(const ParticleState& x0, const TpmpcReference& ref) const;
  /// U of the last successful solve (6n).
  const Eigen::VectorXd& U() const { return U_; }
  /// Sign vectors of the eight leg-length rows of one step: sigma_j' d <= L.
  static const std::array<Eigen::Vector3d, 8>& LegSigns();
  /// The swing hip's offset from p_b, (l_x, -+l_y, -l_z) with - for a left stance.
  Eigen::Vector3d SwingHipOffset() const { return h_sw_; }
  /// The stance hip's offset from p_b.
  Eigen::Vector3d StanceHipOffset() const { return h_st_; }

 private:
  // Reference vector of one step: [p_CoM,ref - D - offset, p_sw, v_sw, p_b, v_b] (15).
  using Vector15d = Eigen::Matrix<double, 15, 1>;
  Vector15d ReferenceVector(const ParticleState& x0, const TpmpcReference& ref) const;
  void Rollout(const Vector12d& x0, const Eigen::VectorXd& U, const Eigen::Vector3d& d_total);
  void FillFallback(const ParticleState& x0, const TpmpcReference& ref, bool x0_finite);
  void StorePlan();

  TpmpcParams params_;
  int n_;
  double m_;  // total mass
  Eigen::Vector3d h_st_, h_sw_;

  Eigen::Matrix<double, 12, 12> A_;
  Eigen::Matrix<double, 12, 6> B_;
  Eigen::Matrix<double, 3, 12> C_, F_;
  Eigen::MatrixXd A_tilde_, B_tilde_;
  Eigen::MatrixXd H_;     // 6n x 6n
  Eigen::MatrixXd K_x_;   // g = K_x x_0 + K_r r
  Eigen::MatrixXd K_r_;   // 6n x 15
  Eigen::MatrixXd A_qp_;  // 8n x 6n
  Eigen::VectorXd ub_0_;  // 8n: L - sigma' h_sw
  Eigen::MatrixXd ub_x_;  // 8n x 12: ub = ub_0 - ub_x x_0

  qp::DenseQp qp_;
  Eigen::VectorXd g_, ub_, lb_, empty_;
  Eigen::VectorXd U_;

  // States x_0..x_n (12 x (n+1)), inputs (6 x n) and CoM constant of the last plan that was solved
  // or held, for the fallback; elapsed_ is the time since it.
  Eigen::MatrixXd plan_x_, plan_u_;
  Eigen::Vector3d plan_d_ = Eigen::Vector3d::Zero();
  bool has_plan_ = false;
  double elapsed_ = 0.0;

  SwingPlanResult result_;
};

}  // namespace stork::planner
