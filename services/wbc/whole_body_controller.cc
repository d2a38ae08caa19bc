#include "whole_body_controller.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

namespace stork::wbc {
namespace {

constexpr int kL1Rows = 6 + kNumFeet * 6;  // base dynamics (65) + 6 per foot
constexpr int kL1Ineq = kNumJoints;        // torque limits (81)
constexpr int kL2Rows = 6;                 // CoM (67) + torso (70)
constexpr int kL2Ineq = kNumFeet * 9 + kNumJoints;  // ZMP (86) 4 + friction (91) 5 per foot, joint limits
constexpr int kL3Rows = 6 + kNumFeet * 6 + kNumJoints;  // swing foot (74), wrench (76), posture
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kMaxLimitAccel = 100.0;  // [rad/s^2]
constexpr double kWrenchScale = 100.0;    // internal unit of the wrench variables [N, N m]

Eigen::Vector3d LogRotation(const Eigen::Matrix3d& R) {
  const Eigen::AngleAxisd aa(R);
  return aa.angle() * aa.axis();
}

Eigen::Matrix3d Skew(const Eigen::Vector3d& r) {
  Eigen::Matrix3d S;
  S << 0.0, -r.z(), r.y(), r.z(), 0.0, -r.x(), -r.y(), r.x(), 0.0;
  return S;
}

std::vector<std::string> JointOrder() { return {kJointNames.begin(), kJointNames.end()}; }

std::vector<int> FootFrames(const dyn::Model& model) {
  return {model.FrameIndex(kFootLinkNames[0]), model.FrameIndex(kFootLinkNames[1])};
}

qp::HierarchicalQpSettings HqpSettings(const WbcConfig& config) {
  qp::HierarchicalQpSettings s;
  s.regularisation = config.qp_regularisation;
  return s;
}

}  // namespace

WholeBodyController::WholeBodyController(const WbcConfig& config)
    : config_(config),
      model_(dyn::LoadUrdfModel(config.urdf, JointOrder())),
      data_(model_, FootFrames(model_)),
      stand_(config.stand, config.contact),
      hqp_(Layout::kSize, {{kL1Rows, kL1Ineq}, {kL2Rows, kL2Ineq}, {kL3Rows, 0}},
           HqpSettings(config)) {
  if (model_.nv != Layout::kNv || model_.num_joints() != kNumJoints) {
    throw std::runtime_error("WholeBodyController: " + config.urdf + " is not the 10-joint biped");
  }
  for (int f = 0; f < kNumFeet; ++f) foot_frame_[f] = model_.FrameIndex(kFootLinkNames[f]);
  for (int j = 0; j < kNumJoints; ++j) {
    tau_limit_[j] = model_.joints[j].effort_limit;
    damping_[j] = config.damping_compensation ? model_.joints[j].damping : 0.0;
  }
  q_ = model_.NeutralConfiguration();
  v_ = Eigen::VectorXd::Zero(model_.nv);
  const std::array<int, 3> rows{{kL1Rows, kL2Rows, kL3Rows}};
  const std::array<int, 3> ineq{{kL1Ineq, kL2Ineq, 0}};
  for (int i = 0; i < 3; ++i) {
    A_[i] = Eigen::MatrixXd::Zero(rows[i], Layout::kSize);
    b_[i] = Eigen::VectorXd::Zero(rows[i]);
    w_[i] = Eigen::VectorXd::Ones(rows[i]);
    C_[i] = Eigen::MatrixXd::Zero(ineq[i], Layout::kSize);
    l_[i] = Eigen::VectorXd::Zero(ineq[i]);
    u_[i] = Eigen::VectorXd::Zero(ineq[i]);
  }
}

void WholeBodyController::Reset() {
  stand_.Reset();
  started_ = false;
  out_ = WbcOutput{};
}

ResumeDecision WholeBodyController::Resume(const FloatingBaseState& state,
                                          const std::array<bool, kNumFeet>* contact) {
  if (started_) {
    throw std::logic_error("WholeBodyController::Resume after the first Step (call Reset() first)");
  }
  ResumeDecision d;
  const bool finite = state.base_position.allFinite() && state.base_orientation.coeffs().allFinite() &&
                      state.base_linear_velocity.allFinite() &&
                      state.base_angular_velocity.allFinite() && state.joint_position.allFinite() &&
                      state.joint_velocity.allFinite() &&
                      std::abs(state.base_orientation.norm() - 1.0) < 1e-3;
  if (!finite) {
    d.assessment.reason = "non-finite state";
    return d;
  }
  // Kinematics in a scratch Data: the controller's own state stays untouched, so a double-support
  // decision leaves the normal start bit for bit as it was.
  Eigen::VectorXd q = model_.NeutralConfiguration();
  Eigen::VectorXd v = Eigen::VectorXd::Zero(model_.nv);
  q.head<3>() = state.base_position;
  const Eigen::Quaterniond qn = state.base_orientation.normalized();
  q[3] = qn.w();
  q[4] = qn.x();
  q[5] = qn.y();
  q[6] = qn.z();
  q.tail<kNumJoints>() = state.joint_position;
  v.head<3>() = state.base_linear_velocity;
  v.segment<3>(3) = state.base_angular_velocity;
  v.tail<kNumJoints>() = state.joint_velocity;
  dyn::Data data(model_, FootFrames(model_));
  dyn::Update(model_, data, q, v);
  std::array<Eigen::Isometry3d, kNumFeet> X_WF;
  for (int f = 0; f < kNumFeet; ++f) X_WF[f] = data.X_WF[f];
  d.assessment = stand_.Assess(X_WF, contact);
  if (!d.assessment.on_one_foot) return d;
  stand_.ResumeHold(X_WF, data.p_WCm, data.R_WB[0], state.joint_position);
  t0_ns_ = state.stamp.stamp_ns;
  started_ = true;
  d.phase = StandPhase::kHold;
  return d;
}

void WholeBodyController::Torques(const VectorY& Y, JointVector& tau) const {
  // (79): tau = S_j (M qdd + h - J_c' w), with J_c' w = sum over the feet of J_F' w_F.
  Eigen::Matrix<double, Layout::kNv, 1> gen = data_.h;
  gen.noalias() += data_.M * Y.segment<Layout::kNv>(Layout::kQdd);
  for (int f = 0; f < kNumFeet; ++f) {
    gen.noalias() -= data_.J_F[f].transpose() * Y.segment<6>(Layout::Wrench(f));
  }
  tau = gen.tail<kNumJoints>();
}

void WholeBodyController::SafeTorque(const FloatingBaseState& state) {
  for (int j = 0; j < kNumJoints; ++j) {
    const double qd = state.joint_velocity[j];
    double t = std::isfinite(qd) ? -config_.safe.damping * qd : 0.0;
    t = std::clamp(t, -tau_limit_[j], tau_limit_[j]);
    out_.command.torque[j] = t;
  }
  out_.safe_mode = true;
}

void WholeBodyController::BuildLevel1(const StandTargets& g) {
  Eigen::MatrixXd& A = A_[0];
  Eigen::VectorXd& b = b_[0];
  A.setZero();
  b.setZero();
  // (65): [S_f M, -S_f J_c'] Y = -S_f h.
  A.block<6, Layout::kNv>(0, Layout::kQdd) = data_.M.topRows<6>();
  for (int f = 0; f < kNumFeet; ++f) {
    A.block<6, 6>(0, Layout::Wrench(f)) = -data_.J_F[f].leftCols<6>().transpose();
  }
  b.head<6>() = -data_.h.head<6>();
  int row = 6;
  const double kd = config_.gains.contact_kd;
  for (int f = 0; f < kNumFeet; ++f) {
    const Eigen::Matrix<double, 6, Layout::kNv>& J = data_.J_F[f];
    const dyn::Vector6d& Jdv = data_.J_F_dot_v[f];
    const dyn::Vector6d vel = J * v_;
    switch (g.mode[f]) {
      case FootMode::kFlat:
        // Contact: J qdd + Jdot v = -kd J v (the damping keeps the sole from drifting).
        A.block<6, Layout::kNv>(row, Layout::kQdd) = J;
        b.segment<6>(row) = -Jdv - kd * vel;
        break;
      case FootMode::kEdge: {
        // Line contact on the inner edge through P: a_P = 0 (3), no pitch or yaw acceleration
        // of the sole (2), and no torque about the edge (1): the foot rolls about the edge.
        const Eigen::Matrix3d& R = data_.X_WF[f].linear();
        const Eigen::Vector3d r = R * stand_.SwingEdgePoint();
        const Eigen::Vector3d w = vel.tail<3>();
        const Eigen::Matrix3d Sr = Skew(r);
        A.block<3, Layout::kNv>(row, Layout::kQdd) = J.topRows<3>() - Sr * J.bottomRows<3>();
        const Eigen::Vector3d v_P = vel.head<3>() + w.cross(r);
        b.segment<3>(row) = -(Jdv.head<3>() + Jdv.tail<3>().cross(r) + w.cross(w.cross(r))) -
                            kd * v_P;
        for (int k = 0; k < 2; ++k) {
          const Eigen::Vector3d e = R.col(1 + k);
          A.block<1, Layout::kNv>(row + 3 + k, Layout::kQdd) = e.transpose() * J.bottomRows<3>();
          b(row + 3 + k) = -e.dot(Jdv.tail<3>()) - kd * e.dot(w);
        }
        if (!config_.contact.edge_cop_whole_sole) {
          const Eigen::Vector3d ex = R.col(0);
          A.block<1, 3>(row + 5, Layout::Wrench(f)) = -(ex.cross(r)).transpose();
          A.block<1, 3>(row + 5, Layout::Wrench(f) + 3) = ex.transpose();
        }
        b(row + 5) = 0.0;
        break;
      }
      case FootMode::kSwing:
        // Zero wrench on a swing foot.
        A.block<6, 6>(row, Layout::Wrench(f)).setIdentity();
        break;
    }
    row += 6;
  }
  m_[0] = row;
  // (81)-(83): -tau_lim <= S_j (M qdd + h - J_c' w) + D qd <= tau_lim.
  Eigen::MatrixXd& C = C_[0];
  C.setZero();
  C.block<kNumJoints, Layout::kNv>(0, Layout::kQdd) = data_.M.bottomRows<kNumJoints>();
  for (int f = 0; f < kNumFeet; ++f) {
    C.block<kNumJoints, 6>(0, Layout::Wrench(f)) =
        -data_.J_F[f].rightCols<kNumJoints>().transpose();
  }
  const double s = config_.contact.torque_limit_scale;
  for (int j = 0; j < kNumJoints; ++j) {
    const double off = data_.h[6 + j] + damping_[j] * v_[6 + j];
    l_[0][j] = -s * tau_limit_[j] - off;
    u_[0][j] = s * tau_limit_[j] - off;
  }
  p_[0] = kNumJoints;
}

void WholeBodyController::BuildLevel2(const StandTargets& g) {
  Eigen::MatrixXd& A = A_[1];
  Eigen::VectorXd& b = b_[1];
  A.setZero();
  const WbcGains& k = config_.gains;
  const double m = data_.total_mass;
  // (66)-(68): S_G A_G qdd = f_des - S_G A_G-dot v.
  const Eigen::Vector3d e_com = g.com_p - data_.p_WCm;
  const Eigen::Vector3d f_des =
      m * (k.com_kp.cwiseProduct(e_com) + k.com_kd.cwiseProduct(g.com_v - data_.v_WCm) + g.com_a);
  A.block<3, Layout::kNv>(0, Layout::kQdd) = data_.A_G.topRows<3>();
  b.head<3>() = f_des - data_.A_G_dot_v.head<3>();
  // (69)-(71): torso angular acceleration (rows 4-6 of qdd).
  const Eigen::Matrix3d R_WT = data_.R_WB[0];
  const Eigen::Vector3d e_R = LogRotation(g.R_torso * R_WT.transpose());
  const Eigen::Vector3d w = v_.segment<3>(3);
  A.block<3, 3>(3, Layout::kBase + 3).setIdentity();
  b.segment<3>(3) = k.torso_kp.cwiseProduct(e_R) + k.torso_kd.cwiseProduct(g.w_torso - w) +
                    g.dw_torso;
  w_[1].head<3>() = config_.weights.com * g.com_weight;
  w_[1].tail<3>().setConstant(config_.weights.torso);
  m_[1] = 6;
  out_.com_error = e_com;
  out_.torso_error = e_R;

  // (84)-(93): ZMP and friction of every loaded foot.
  int row = 0;
  for (int f = 0; f < kNumFeet; ++f) {
    if (g.mode[f] != FootMode::kSwing) AddFootInequalities(f, g.min_force[f], row);
  }
  // Joint position limits: braking within limit_horizon keeps q inside the margins.
  const ContactConfig& c = config_.contact;
  const double T = c.limit_horizon;
  for (int j = 0; j < kNumJoints; ++j) {
    const dyn::Joint& jt = model_.joints[j];
    C_[1].row(row).setZero();
    C_[1](row, Layout::kJoints + j) = 1.0;
    if (jt.continuous) {
      l_[1][row] = -kInf;
      u_[1][row] = kInf;
    } else {
      double lo = jt.lower + c.joint_limit_margin;
      const double hi = jt.upper - c.joint_limit_margin;
      if (j % 5 == 3) lo = std::max(lo, c.knee_min);
      const double q = q_[7 + j], qd = v_[6 + j];
      // Capped so that a joint already past its margin is pushed back, not thrown back.
      l_[1][row] = std::min(2.0 * (std::min(lo, hi) - q - qd * T) / (T * T), kMaxLimitAccel);
      u_[1][row] = std::max(2.0 * (std::max(hi, lo) - q - qd * T) / (T * T), -kMaxLimitAccel);
    }
    ++row;
  }
  p_[1] = row;
}

void WholeBodyController::AddFootInequalities(int foot, double min_force, int& row) {
  const FootMode mode = stand_.targets().mode[foot];
  const ContactConfig& c = config_.contact;
  const Eigen::Matrix3d& R = data_.X_WF[foot].linear();
  const double d = c.sole_depth;
  const double lx_lo = c.sole_centre_x - 0.5 * c.sole_length + c.zmp_margin;
  const double lx_hi = c.sole_centre_x + 0.5 * c.sole_length - c.zmp_margin;
  const double ly = 0.5 * c.sole_width - c.zmp_margin;
  const double mu = c.friction;
  // Rows on the wrench in the foot frame w_F = [R' f; R' tau] (the CoP p of the sole, relative to
  // the ankle: p_x = (-tau_y - d f_x) / f_z, p_y = (tau_x - d f_y) / f_z, (84)).
  Eigen::Matrix<double, 9, 6> CF = Eigen::Matrix<double, 9, 6>::Zero();
  // ZMP (85) written as >= 0 rows.
  CF.row(0) << -d, 0, -lx_lo, 0, -1, 0;  // p_x >= lx_lo
  CF.row(1) << d, 0, lx_hi, 0, 1, 0;     // p_x <= lx_hi
  CF.row(2) << 0, -d, ly, 1, 0, 0;       // p_y >= -ly
  CF.row(3) << 0, d, ly, -1, 0, 0;       // p_y <= ly
  // Friction pyramid (90) and a minimum normal force.
  CF.row(4) << -1, 0, mu, 0, 0, 0;
  CF.row(5) << 1, 0, mu, 0, 0, 0;
  CF.row(6) << 0, -1, mu, 0, 0, 0;
  CF.row(7) << 0, 1, mu, 0, 0, 0;
  CF.row(8) << 0, 0, 1, 0, 0, 0;
  Eigen::Matrix<double, 6, 6> Rt = Eigen::Matrix<double, 6, 6>::Zero();
  Rt.topLeftCorner<3, 3>() = R.transpose();
  Rt.bottomRightCorner<3, 3>() = R.transpose();
  C_[1].block<9, 6>(row, Layout::Wrench(foot)) = CF * Rt;
  C_[1].block<9, Layout::kNv>(row, Layout::kQdd).setZero();
  for (int k = 0; k < 9; ++k) {
    l_[1][row + k] = 0.0;
    u_[1][row + k] = kInf;
  }
  l_[1][row + 8] = min_force;
  if (mode == FootMode::kEdge && !c.edge_cop_whole_sole) {
    // The CoP sits on the inner edge by the level-1 row: no lateral ZMP rows for this foot.
    l_[1][row + 2] = -kInf;
    l_[1][row + 3] = -kInf;
  }
  row += 9;
}

void WholeBodyController::BuildLevel3(const StandTargets& g, const SwingReference* swing) {
  Eigen::MatrixXd& A = A_[2];
  Eigen::VectorXd& b = b_[2];
  Eigen::VectorXd& w = w_[2];
  A.setZero();
  const WbcGains& k = config_.gains;
  const WbcWeights& wt = config_.weights;
  int row = 0;
  const int sw = static_cast<int>(stand_.swing());
  out_.plan_used = false;
  out_.swing_position = data_.X_WF[sw].translation();
  if (g.swing_active) {
    // (72)-(75): J_sw qdd = rdd_des - Jdot v.
    Eigen::Vector3d p_ref = g.swing_p, v_ref = g.swing_v, a_ref = g.swing_a;
    if (swing != nullptr && config_.scheme == Scheme::kTpmpc && g.phase == StandPhase::kHold) {
      p_ref = swing->p;
      v_ref = swing->v;
      a_ref = swing->a;
      out_.plan_used = true;
    }
    const Eigen::Matrix<double, 6, Layout::kNv>& J = data_.J_F[sw];
    const dyn::Vector6d vel = J * v_;
    const Eigen::Vector3d e_p = p_ref - data_.X_WF[sw].translation();
    const Eigen::Vector3d e_R = LogRotation(g.R_swing * data_.X_WF[sw].linear().transpose());
    A.block<6, Layout::kNv>(0, Layout::kQdd) = J;
    b.head<3>() = k.swing_kp.cwiseProduct(e_p) + k.swing_kd.cwiseProduct(v_ref - vel.head<3>()) +
                  a_ref - data_.J_F_dot_v[sw].head<3>();
    b.segment<3>(3) = k.swing_rot_kp.cwiseProduct(e_R) +
                      k.swing_rot_kd.cwiseProduct(g.w_swing - vel.tail<3>()) + g.dw_swing -
                      data_.J_F_dot_v[sw].tail<3>();
    w.head<3>() = wt.swing_position * g.swing_weight;
    w.segment<3>(3).setConstant(wt.swing_orientation);
    out_.swing_error = e_p;
    out_.swing_target = p_ref;
    row = 6;
  } else {
    out_.swing_error.setZero();
    out_.swing_target = out_.swing_position;
  }
  // (76)-(77): wrench regulariser towards each foot's share of the weight.
  const double mg = data_.total_mass * model_.gravity;
  for (int f = 0; f < kNumFeet; ++f) {
    A.block<6, 6>(row, Layout::Wrench(f)).setIdentity();
    b.segment<6>(row).setZero();
    b(row + 2) = g.load_share[f] * mg;
    w.segment<6>(row).setConstant(wt.wrench);
    row += 6;
  }
  // Joint posture regulariser: qdd_j = kp (q_ref - q) - kd qd.
  for (int j = 0; j < kNumJoints; ++j) {
    A(row + j, Layout::kJoints + j) = 1.0;
    b(row + j) = k.posture_kp * (g.posture[j] - q_[7 + j]) - k.posture_kd * v_[6 + j];
  }
  w.segment<kNumJoints>(row).setConstant(wt.posture);
  if (g.phase == StandPhase::kHold && wt.hold_swing_posture > 0.0) {
    w.segment<5>(row + 5 * sw).setConstant(wt.hold_swing_posture);
  }
  row += kNumJoints;
  m_[2] = row;
  p_[2] = 0;
}

const WbcOutput& WholeBodyController::Step(const FloatingBaseState& state,
                                           const SwingReference* swing, bool stale) {
  const auto t_start = std::chrono::steady_clock::now();
  out_.command.stamp = state.stamp;
  out_.safe_mode = false;
  out_.level1_failed = false;
  out_.plan_used = false;

  const bool finite = state.base_position.allFinite() && state.base_orientation.coeffs().allFinite() &&
                      state.base_linear_velocity.allFinite() &&
                      state.base_angular_velocity.allFinite() && state.joint_position.allFinite() &&
                      state.joint_velocity.allFinite() &&
                      std::abs(state.base_orientation.norm() - 1.0) < 1e-3;
  if (stale || !finite || (swing != nullptr && !(swing->p.allFinite() && swing->v.allFinite() &&
                                                 swing->a.allFinite()))) {
    SafeTorque(state);
    out_.phase = StandPhase::kSafe;
    out_.solve_time_us =
        std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t_start).count();
    return out_;
  }

  q_.head<3>() = state.base_position;
  const Eigen::Quaterniond qn = state.base_orientation.normalized();
  q_[3] = qn.w();
  q_[4] = qn.x();
  q_[5] = qn.y();
  q_[6] = qn.z();
  q_.tail<kNumJoints>() = state.joint_position;
  v_.head<3>() = state.base_linear_velocity;
  v_.segment<3>(3) = state.base_angular_velocity;
  v_.tail<kNumJoints>() = state.joint_velocity;
  dyn::Update(model_, data_, q_, v_);

  if (!started_) {
    t0_ns_ = state.stamp.stamp_ns;
    started_ = true;
  }
  const double t = 1e-9 * static_cast<double>(state.stamp.stamp_ns - t0_ns_);
  std::array<Eigen::Isometry3d, kNumFeet> X_WF;
  for (int f = 0; f < kNumFeet; ++f) X_WF[f] = data_.X_WF[f];
  const StandTargets& g = stand_.Update(t, X_WF, data_.p_WCm, data_.R_WB[0], state.joint_position);
  out_.phase = g.phase;
  out_.com_target = g.com_p;
  out_.com = data_.p_WCm;
  out_.stance_position = data_.X_WF[static_cast<int>(stand_.stance())].translation();
  out_.com_velocity = data_.v_WCm;
  out_.angular_momentum = data_.h_G.tail<3>();

  BuildLevel1(g);
  BuildLevel2(g);
  BuildLevel3(g, swing);
  // Conditioning: the HQP works on Y~ with the wrenches in units of kWrenchScale (Y = D Y~), and
  // the base-dynamics rows are divided by the total mass. Neither changes the solution of an
  // exactly satisfiable level; both keep the Tikhonov term (62) from biasing the wrenches.
  for (int i = 0; i < 3; ++i) {
    A_[i].topRows(m_[i]).rightCols<kNumFeet * 6>() *= kWrenchScale;
    C_[i].topRows(p_[i]).rightCols<kNumFeet * 6>() *= kWrenchScale;
  }
  w_[0].setOnes();
  w_[0].head<6>().setConstant(1.0 / data_.total_mass);
  for (int i = 0; i < 3; ++i) {
    hqp_.SetTask(i, A_[i].topRows(m_[i]), b_[i].head(m_[i]), w_[i].head(m_[i]));
    if (p_[i] > 0) {
      hqp_.SetInequalities(i, C_[i].topRows(p_[i]), l_[i].head(p_[i]), u_[i].head(p_[i]));
    } else {
      hqp_.ClearInequalities(i);
    }
  }
  hqp_.Solve();
  for (int i = 0; i < 3; ++i) {
    out_.level_status[i] = hqp_.level_result(i).status;
    out_.level_residual[i] = hqp_.level_result(i).residual;
  }
  VectorY Y = hqp_.x();
  Y.tail<kNumFeet * 6>() *= kWrenchScale;
  JointVector tau;
  Torques(Y, tau);
  for (int j = 0; j < kNumJoints; ++j) tau[j] += damping_[j] * v_[6 + j];
  if (out_.level_status[0] != qp::Status::kOptimal || !tau.allFinite()) {
    out_.level1_failed = out_.level_status[0] != qp::Status::kOptimal;
    SafeTorque(state);
  } else {
    for (int j = 0; j < kNumJoints; ++j) {
      out_.command.torque[j] = std::clamp(tau[j], -tau_limit_[j], tau_limit_[j]);
    }
    out_.solution = Y;
  }
  out_.solve_time_us =
      std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t_start).count();
  return out_;
}

}  // namespace stork::wbc
