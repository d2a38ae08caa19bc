#include "tpmpc.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

namespace stork::planner {
namespace {

using Eigen::Matrix3d;
using Eigen::MatrixXd;
using Eigen::Vector3d;
using Eigen::VectorXd;

void Require(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument("TpmpcParams: " + what);
}

bool FiniteNonNegative(const Vector3d& v) { return v.allFinite() && (v.array() >= 0.0).all(); }
bool FinitePositive(const Vector3d& v) { return v.allFinite() && (v.array() > 0.0).all(); }

// Block-diagonal stack diag(M, M, ..., M) with n blocks, as in (25)-(31) and (34)-(38).
MatrixXd BlockDiag(const MatrixXd& M, int n) {
  MatrixXd out = MatrixXd::Zero(M.rows() * n, M.cols() * n);
  for (int k = 0; k < n; ++k) out.block(k * M.rows(), k * M.cols(), M.rows(), M.cols()) = M;
  return out;
}

// [I; I; ...; I] (n blocks of size r): stacks a reference that is constant over the horizon.
MatrixXd StackIdentity(int r, int n) {
  MatrixXd out(r * n, r);
  for (int k = 0; k < n; ++k) out.middleRows(k * r, r).setIdentity();
  return out;
}

qp::DenseQpSettings QpSettings(const TpmpcParams& p) {
  qp::DenseQpSettings s;
  s.max_iterations = p.max_qp_iterations;
  s.warm_start = p.warm_start;
  return s;
}

double Microseconds(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count();
}

// Index ranges of the state x = [p_b, p_sw, v_b, v_sw] and the input u = [a_b, a_sw].
constexpr int kPb = 0, kPsw = 3, kVb = 6, kVsw = 9;
constexpr int kAb = 0, kAsw = 3;
// ... and of the per-step reference vector r = [p_CoM,ref - D, p_sw, v_sw, p_b, v_b].
constexpr int kRefCom = 0, kRefSw = 3, kRefB = 9;

}  // namespace

void TpmpcParams::Validate() const {
  Require(horizon >= 1 && horizon <= kMaxHorizon,
          "horizon must be in [1, " + std::to_string(kMaxHorizon) + "], got " +
              std::to_string(horizon));
  Require(std::isfinite(dt) && dt > 0.0, "dt must be > 0");
  Require(std::isfinite(torso_mass) && torso_mass > 0.0, "torso_mass must be > 0");
  Require(std::isfinite(stance_leg_mass) && stance_leg_mass > 0.0, "stance_leg_mass must be > 0");
  Require(std::isfinite(swing_leg_mass) && swing_leg_mass > 0.0, "swing_leg_mass must be > 0");
  Require(hip_offset.allFinite(), "hip_offset must be finite");
  Require(std::isfinite(leg_length_max) && leg_length_max > 0.0, "leg_length_max must be > 0");
  Require(FiniteNonNegative(weights.Q), "weights.Q must be >= 0");
  Require(FiniteNonNegative(weights.T), "weights.T must be >= 0");
  Require(FiniteNonNegative(weights.S_position), "weights.S_position must be >= 0");
  Require(FiniteNonNegative(weights.S_velocity), "weights.S_velocity must be >= 0");
  Require(FiniteNonNegative(weights.W_position), "weights.W_position must be >= 0");
  Require(FiniteNonNegative(weights.W_velocity), "weights.W_velocity must be >= 0");
  Require(FinitePositive(weights.R_torso), "weights.R_torso must be > 0 (H must be definite)");
  Require(FinitePositive(weights.R_swing), "weights.R_swing must be > 0 (H must be definite)");
  Require(std::isfinite(control_period) && control_period > 0.0, "control_period must be > 0");
  Require(max_qp_iterations >= 0, "max_qp_iterations must be >= 0");
}

Vector12d ParticleState::x() const {
  Vector12d x;
  x << p_b, p_sw, v_b, v_sw;
  return x;
}

bool ParticleState::AllFinite() const {
  return p_b.allFinite() && p_sw.allFinite() && v_b.allFinite() && v_sw.allFinite() &&
         p_st.allFinite() && hip_rotation.allFinite();
}

bool TpmpcReference::AllFinite() const {
  return p_com.allFinite() && p_sw.allFinite() && v_sw.allFinite() && p_b.allFinite() &&
         v_b.allFinite() && com_offset.allFinite();
}

const std::array<Vector3d, 8>& TpmpcPlanner::LegSigns() {
  static const std::array<Vector3d, 8> kSigns = {
      Vector3d(1, 1, 1),   Vector3d(1, 1, -1),   Vector3d(1, -1, 1),   Vector3d(1, -1, -1),
      Vector3d(-1, 1, 1),  Vector3d(-1, 1, -1),  Vector3d(-1, -1, 1),  Vector3d(-1, -1, -1)};
  return kSigns;
}

TpmpcPlanner::TpmpcPlanner(const TpmpcParams& params)
    : params_((params.Validate(), params)),
      n_(params.horizon),
      m_(params.torso_mass + params.stance_leg_mass + params.swing_leg_mass),
      qp_(6 * params.horizon, 0, 8 * params.horizon, QpSettings(params)) {
  const int n = n_;
  const double dt = params_.dt;
  const Matrix3d I = Matrix3d::Identity();
  const double m_b = params_.torso_mass, m_st = params_.stance_leg_mass,
               m_sw = params_.swing_leg_mass;
  const double l_x = params_.hip_offset.x(), l_y = params_.hip_offset.y(),
               l_z = params_.hip_offset.z();
  // Left stance: stance hip at +l_y as in (4), swing hip at -l_y as in (5); mirrored for a right
  // stance.
  const double side = params_.stance == Foot::kLeft ? 1.0 : -1.0;
  h_st_ = Vector3d(l_x, side * l_y, -l_z);
  h_sw_ = Vector3d(l_x, -side * l_y, -l_z);

  // Model (8).
  A_.setIdentity();
  A_.block<3, 3>(kPb, kVb) = dt * I;
  A_.block<3, 3>(kPsw, kVsw) = dt * I;
  B_.setZero();
  B_.block<6, 6>(0, 0) = 0.5 * dt * dt * Eigen::Matrix<double, 6, 6>::Identity();
  B_.block<6, 6>(6, 0) = dt * Eigen::Matrix<double, 6, 6>::Identity();

  // CoM (9) and CoM velocity (13): m_1 = (m_sw + m_st)/2 + m_b, m_2 = m_sw/2.
  const double m_1 = 0.5 * (m_sw + m_st) + m_b, m_2 = 0.5 * m_sw;
  C_.setZero();
  C_.block<3, 3>(0, kPb) = (m_1 / m_) * I;
  C_.block<3, 3>(0, kPsw) = (m_2 / m_) * I;
  F_.setZero();
  F_.block<3, 3>(0, kVb) = (m_1 / m_) * I;
  F_.block<3, 3>(0, kVsw) = (m_2 / m_) * I;
  // Selections (14) and (15).
  Eigen::Matrix<double, 6, 12> E = Eigen::Matrix<double, 6, 12>::Zero();
  E.block<3, 3>(0, kPsw) = I;
  E.block<3, 3>(3, kVsw) = I;
  Eigen::Matrix<double, 6, 12> G = Eigen::Matrix<double, 6, 12>::Zero();
  G.block<3, 3>(0, kPb) = I;
  G.block<3, 3>(3, kVb) = I;

  // Condensed prediction (23): X = A~ x_0 + B~ U.
  A_tilde_.resize(12 * n, 12);
  B_tilde_ = MatrixXd::Zero(12 * n, 6 * n);
  std::vector<MatrixXd> A_pow(n + 1);  // A^0 .. A^n
  A_pow[0] = MatrixXd::Identity(12, 12);
  for (int k = 1; k <= n; ++k) A_pow[k] = A_ * A_pow[k - 1];
  for (int k = 0; k < n; ++k) {
    A_tilde_.middleRows(12 * k, 12) = A_pow[k + 1];
    for (int j = 0; j <= k; ++j) B_tilde_.block(12 * k, 6 * j, 12, 6) = A_pow[k - j] * B_;
  }

  // Stacked maps (25)-(31) and weights (34)-(38).
  const MatrixXd C_t = BlockDiag(C_, n), F_t = BlockDiag(F_, n), E_t = BlockDiag(E, n),
                 G_t = BlockDiag(G, n);
  const auto& w = params_.weights;
  Vector6d s_diag, w_diag, r_diag;
  s_diag << w.S_position, w.S_velocity;
  w_diag << w.W_position, w.W_velocity;
  r_diag << w.R_torso, w.R_swing;
  const MatrixXd Q_t = BlockDiag(w.Q.asDiagonal().toDenseMatrix(), n);
  const MatrixXd T_t = BlockDiag(w.T.asDiagonal().toDenseMatrix(), n);
  const MatrixXd S_t = BlockDiag(s_diag.asDiagonal().toDenseMatrix(), n);
  const MatrixXd W_t = BlockDiag(w_diag.asDiagonal().toDenseMatrix(), n);
  const MatrixXd R_t = BlockDiag(r_diag.asDiagonal().toDenseMatrix(), n);

  // Hessian (46) = H_1 + ... + H_5, (50)-(54).
  const MatrixXd CB = C_t * B_tilde_, FB = F_t * B_tilde_, EB = E_t * B_tilde_,
                 GB = G_t * B_tilde_;
  H_ = 2.0 * CB.transpose() * Q_t * CB     // H_1 (50)
       + 2.0 * FB.transpose() * T_t * FB   // H_2 (51)
       + 2.0 * EB.transpose() * S_t * EB   // H_3 (52)
       + 2.0 * GB.transpose() * W_t * GB   // H_4 (53)
       + 2.0 * R_t;                        // H_5 (54)
  H_ = 0.5 * (H_ + H_.transpose()).eval();

  // Gradient (47) = g_1 + ... + g_4 (55)-(58), g_5 = 0 (59), split as g = K_x x_0 + K_r r with the
  // per-step reference r constant over the horizon.
  K_x_ = 2.0 * CB.transpose() * Q_t * C_t * A_tilde_ + 2.0 * FB.transpose() * T_t * F_t * A_tilde_ +
         2.0 * EB.transpose() * S_t * E_t * A_tilde_ + 2.0 * GB.transpose() * W_t * G_t * A_tilde_;
  K_r_ = MatrixXd::Zero(6 * n, 15);
  K_r_.middleCols(kRefCom, 3) = -2.0 * CB.transpose() * Q_t * StackIdentity(3, n);
  K_r_.middleCols(kRefSw, 6) = -2.0 * EB.transpose() * S_t * StackIdentity(6, n);
  K_r_.middleCols(kRefB, 6) = -2.0 * GB.transpose() * W_t * StackIdentity(6, n);

  // Leg length (16) exactly: with d_k = p_b,k + h_sw - p_sw,k = C_1 x_k + h_sw (C_1 of (19)),
  // |d|_1 <= L  <=>  sigma' d <= L for the eight sign vectors sigma, at every step k = 1..n.
  // Condensed as in (40)/(48)-(49): sigma' C_1 B~_k U <= L - sigma' h_sw - sigma' C_1 A^k x_0.
  Eigen::Matrix<double, 3, 12> C_1 = Eigen::Matrix<double, 3, 12>::Zero();
  C_1.block<3, 3>(0, kPb) = I;
  C_1.block<3, 3>(0, kPsw) = -I;
  A_qp_.resize(8 * n, 6 * n);
  ub_0_.resize(8 * n);
  ub_x_.resize(8 * n, 12);
  for (int k = 0; k < n; ++k) {
    const MatrixXd C1B = C_1 * B_tilde_.middleRows(12 * k, 12);
    const MatrixXd C1A = C_1 * A_pow[k + 1];
    for (int j = 0; j < 8; ++j) {
      const Vector3d& sigma = LegSigns()[j];
      const int row = 8 * k + j;
      A_qp_.row(row) = sigma.transpose() * C1B;
      ub_x_.row(row) = sigma.transpose() * C1A;
      ub_0_(row) = params_.leg_length_max - sigma.dot(h_sw_);
    }
  }

  // Factorise H once; the constraint matrix is constant as well.
  if (qp_.SetHessian(H_) != qp::Status::kOptimal) {
    throw std::runtime_error("TpmpcPlanner: the Hessian could not be factorised");
  }
  if (qp_.SetConstraintMatrices(MatrixXd(0, 6 * n), A_qp_) != qp::Status::kOptimal) {
    throw std::runtime_error("TpmpcPlanner: the constraint matrix was rejected");
  }

  // Workspaces.
  g_ = VectorXd::Zero(6 * n);
  ub_ = VectorXd::Zero(8 * n);
  lb_ = VectorXd::Constant(8 * n, -std::numeric_limits<double>::infinity());
  empty_.resize(0);
  U_ = VectorXd::Zero(6 * n);
  plan_x_ = MatrixXd::Zero(12, n + 1);
  plan_u_ = MatrixXd::Zero(6, n);
  result_.horizon = n;
  result_.dt = dt;
  result_.swing_position = Eigen::Matrix3Xd::Zero(3, n);
  result_.swing_velocity = Eigen::Matrix3Xd::Zero(3, n);
  result_.swing_acceleration = Eigen::Matrix3Xd::Zero(3, n);
  result_.torso_position = Eigen::Matrix3Xd::Zero(3, n);
  result_.com_position = Eigen::Matrix3Xd::Zero(3, n);
}

Vector3d TpmpcPlanner::D(const Vector3d& p_st) const {
  // (9), derived from (4)-(7): m D = 1/2 (m_st (p_st + h_st) + m_sw h_sw). For a left stance the
  // y row is m_st y_st + (m_st - m_sw) l_y; the paper prints (m_sw - m_st) l_y, which does not
  // follow from (4)-(5) (the two agree for equal leg masses).
  return (params_.stance_leg_mass * (p_st + h_st_) + params_.swing_leg_mass * h_sw_) / (2.0 * m_);
}

Vector3d TpmpcPlanner::D(const ParticleState& x0) const {
  const Matrix3d& R = x0.hip_rotation;
  return (params_.stance_leg_mass * (x0.p_st + R * h_st_) + params_.swing_leg_mass * (R * h_sw_)) /
         (2.0 * m_);
}

TpmpcPlanner::Vector15d TpmpcPlanner::ReferenceVector(const ParticleState& x0,
                                                      const TpmpcReference& ref) const {
  Vector15d r;
  r << ref.p_com - D(x0) - ref.com_offset, ref.p_sw, ref.v_sw, ref.p_b, ref.v_b;
  return r;
}

void TpmpcPlanner::BuildLinearTerms(const ParticleState& x0, const TpmpcReference& ref,
                                    VectorXd& g, VectorXd& ub) const {
  const Vector12d x = x0.x();
  const Vector15d r = ReferenceVector(x0, ref);
  g.noalias() = K_x_ * x;
  g.noalias() += K_r_ * r;
  ub = ub_0_;
  ub.noalias() -= ub_x_ * x;
  // ub_0 holds L - sigma' h_sw for the upright torso; the hip turns with the torso (R_WT h_sw).
  const Vector3d dh = h_sw_ - x0.hip_rotation * h_sw_;
  std::array<double, 8> shift{};
  for (int j = 0; j < 8; ++j) shift[static_cast<std::size_t>(j)] = LegSigns()[j].dot(dh);
  for (int k = 0; k < n_; ++k) {
    for (int j = 0; j < 8; ++j) ub(8 * k + j) += shift[static_cast<std::size_t>(j)];
  }
}

double TpmpcPlanner::CostConstant(const ParticleState& x0, const TpmpcReference& ref) const {
  // J(0): the cost (10) of the free response X = A~ x_0.
  const Vector12d x = x0.x();
  const Vector15d r = ReferenceVector(x0, ref);
  const auto& w = params_.weights;
  double c = 0.0;
  for (int k = 0; k < n_; ++k) {
    const Vector12d xk = A_tilde_.middleRows(12 * k, 12) * x;
    const Vector3d e_com = C_ * xk - r.segment<3>(kRefCom);
    const Vector3d e_vcom = F_ * xk;
    Vector6d e_sw, e_b;
    e_sw << xk.segment<3>(kPsw) - r.segment<3>(kRefSw), xk.segment<3>(kVsw) - r.segment<3>(6);
    e_b << xk.segment<3>(kPb) - r.segment<3>(kRefB), xk.segment<3>(kVb) - r.segment<3>(12);
    c += e_com.dot(w.Q.cwiseProduct(e_com)) + e_vcom.dot(w.T.cwiseProduct(e_vcom));
    c += e_sw.head<3>().dot(w.S_position.cwiseProduct(e_sw.head<3>())) +
         e_sw.tail<3>().dot(w.S_velocity.cwiseProduct(e_sw.tail<3>()));
    c += e_b.head<3>().dot(w.W_position.cwiseProduct(e_b.head<3>())) +
         e_b.tail<3>().dot(w.W_velocity.cwiseProduct(e_b.tail<3>()));
  }
  return c;
}

void TpmpcPlanner::Rollout(const Vector12d& x0, const VectorXd& U, const Vector3d& d_total) {
  // (8) step by step into the stored plan; cheaper than A~ x_0 + B~ U.
  const double dt = params_.dt;
  plan_x_.col(0) = x0;
  for (int k = 0; k < n_; ++k) {
    const Vector6d u = U.segment<6>(6 * k);
    plan_u_.col(k) = u;
    const Vector12d xk = plan_x_.col(k);
    Vector12d next;
    next.head<6>() = xk.head<6>() + dt * xk.tail<6>() + (0.5 * dt * dt) * u;
    next.tail<6>() = xk.tail<6>() + dt * u;
    plan_x_.col(k + 1) = next;
  }
  plan_d_ = d_total;
  has_plan_ = true;
  elapsed_ = 0.0;
}

void TpmpcPlanner::StorePlan() {
  // Result entries from the stored plan at t_0 + (k+1) dt.
  for (int k = 0; k < n_; ++k) {
    const auto xk = plan_x_.col(k + 1);
    result_.swing_position.col(k) = xk.segment<3>(kPsw);
    result_.swing_velocity.col(k) = xk.segment<3>(kVsw);
    result_.swing_acceleration.col(k) = plan_u_.col(k).segment<3>(kAsw);
    result_.torso_position.col(k) = xk.segment<3>(kPb);
    result_.com_position.col(k) = C_ * Vector12d(xk) + plan_d_;
  }
  result_.valid = true;
}

void TpmpcPlanner::FillFallback(const ParticleState& x0, const TpmpcReference& ref,
                                bool x0_finite) {
  result_.shifted = true;
  if (!has_plan_) {
    if (!x0_finite) {
      result_.swing_position.setZero();
      result_.swing_velocity.setZero();
      result_.swing_acceleration.setZero();
      result_.torso_position.setZero();
      result_.com_position.setZero();
      result_.valid = false;
      return;
    }
    // No plan yet: hold where the swing foot is.
    Vector12d x_hold;
    x_hold << x0.p_b, x0.p_sw, Vector3d::Zero(), Vector3d::Zero();
    for (int k = 0; k <= n_; ++k) plan_x_.col(k) = x_hold;
    plan_u_.setZero();
    plan_d_ = D(x0) + (ref.com_offset.allFinite() ? ref.com_offset : Vector3d::Zero());
    has_plan_ = true;
    elapsed_ = 0.0;
    StorePlan();
    return;
  }
  // The last plan advanced by one control period per failed call: positions and velocities at
  // t = (k+1) dt + elapsed, accelerations at the start of each step, k dt + elapsed (time measured
  // from that plan's x_0; beyond its horizon the feet hold still).
  elapsed_ += params_.control_period;
  const double dt = params_.dt;
  constexpr double kEps = 1e-9;
  for (int k = 0; k < n_; ++k) {
    const double t = (k + 1) * dt + elapsed_;
    int j = static_cast<int>(std::floor(t / dt + kEps));
    if (j == n_ && t <= n_ * dt * (1.0 + kEps)) j = n_ - 1;  // the old horizon's end, x_n itself
    Vector3d p_b, p_sw, v_sw;
    if (j >= n_) {
      p_b = plan_x_.col(n_).segment<3>(kPb);
      p_sw = plan_x_.col(n_).segment<3>(kPsw);
      v_sw.setZero();
    } else {
      const double s = std::max(0.0, t - j * dt);
      const auto xj = plan_x_.col(j);
      const auto uj = plan_u_.col(j);
      p_b = xj.segment<3>(kPb) + s * xj.segment<3>(kVb) + (0.5 * s * s) * uj.segment<3>(kAb);
      p_sw = xj.segment<3>(kPsw) + s * xj.segment<3>(kVsw) + (0.5 * s * s) * uj.segment<3>(kAsw);
      v_sw = xj.segment<3>(kVsw) + s * uj.segment<3>(kAsw);
    }
    const int ja = static_cast<int>(std::floor((t - dt) / dt + kEps));
    result_.swing_acceleration.col(k) =
        ja < n_ ? Vector3d(plan_u_.col(ja).segment<3>(kAsw)) : Vector3d::Zero();
    result_.swing_position.col(k) = p_sw;
    result_.swing_velocity.col(k) = v_sw;
    result_.torso_position.col(k) = p_b;
    result_.com_position.col(k) =
        C_.block<3, 3>(0, kPb) * p_b + C_.block<3, 3>(0, kPsw) * p_sw + plan_d_;
  }
  result_.valid = true;
}

const SwingPlanResult& TpmpcPlanner::Plan(const ParticleState& x0, const TpmpcReference& ref) {
  const auto t0 = std::chrono::steady_clock::now();
  result_.iterations = 0;
  const bool x0_finite = x0.AllFinite();
  if (!x0_finite || !ref.AllFinite()) {
    result_.status = qp::Status::kInvalidInput;
    qp_.ResetWarmStart();
    FillFallback(x0, ref, x0_finite);
    result_.solve_time_us = Microseconds(t0);
    return result_;
  }
  BuildLinearTerms(x0, ref, g_, ub_);
  const qp::DenseQpResult& qp = qp_.Solve(g_, empty_, lb_, ub_, empty_, empty_);
  result_.status = qp.status;
  result_.iterations = qp.iterations;
  if (qp.status == qp::Status::kOptimal && qp.x.allFinite()) {
    U_ = qp.x;
    Rollout(x0.x(), U_, D(x0) + ref.com_offset);
    StorePlan();
    result_.shifted = false;
  } else {
    qp_.ResetWarmStart();
    FillFallback(x0, ref, true);
  }
  result_.solve_time_us = Microseconds(t0);
  return result_;
}

const SwingPlanResult& TpmpcPlanner::Hold(const ParticleState& x0, const TpmpcReference& ref) {
  const auto t0 = std::chrono::steady_clock::now();
  result_.iterations = 0;
  qp_.ResetWarmStart();
  if (!x0.AllFinite() || !ref.AllFinite()) {
    result_.status = qp::Status::kInvalidInput;
    FillFallback(x0, ref, x0.AllFinite());
    result_.solve_time_us = Microseconds(t0);
    return result_;
  }
  Vector12d x_hold;
  x_hold << x0.p_b, x0.p_sw, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero();
  for (int k = 0; k <= n_; ++k) plan_x_.col(k) = x_hold;
  plan_u_.setZero();
  plan_d_ = D(x0) + ref.com_offset;
  has_plan_ = true;
  elapsed_ = 0.0;
  StorePlan();
  result_.status = qp::Status::kOptimal;
  result_.shifted = false;
  result_.solve_time_us = Microseconds(t0);
  return result_;
}

}  // namespace stork::planner
