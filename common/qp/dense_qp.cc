#include "qp/dense_qp.h"

#include <Eigen/Cholesky>
#include <Eigen/Jacobi>
#include <algorithm>
#include <cmath>
#include <limits>

namespace stork::qp {

// The method is Goldfarb and Idnani's dual active-set algorithm (Math. Programming 27, 1983) in
// the variables y = L' x, where H (+ rho I) = L L'. In y the cost is 1/2 |y|^2 + f'y with
// f = L^-1 g and constraint i reads v_i'y >= beta_i with v_i = L^-1 a_i. The active normals are
// kept as a thin QR factorisation V_W = Q R (Gram-Schmidt with one re-orthogonalisation when
// needed, Givens rotations on removal), so a step costs O(n k) for k active constraints instead
// of the O(n^2) of the full J = L^-T Q update in quadprog. The iterate is always the optimum on
// the current active set with non-negative inequality multipliers (dual feasible); the most
// violated constraint is added next, dropping constraints whose multiplier would turn negative.

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kMaxProximalRho = 1e-2;  // relative to max(1e-3, max_j H_jj)

}  // namespace

const char* ToString(Status status) {
  switch (status) {
    case Status::kOptimal: return "optimal";
    case Status::kInfeasible: return "infeasible";
    case Status::kIterationLimit: return "iteration limit";
    case Status::kNotConvex: return "not convex";
    case Status::kInvalidInput: return "invalid input";
  }
  return "unknown";
}

DenseQp::DenseQp(int n, int n_eq, int n_ineq, const DenseQpSettings& settings)
    : n_(std::max(n, 1)),
      n_eq_(std::max(n_eq, 0)),
      n_in_(std::max(n_ineq, 0)),
      n_rows_(n_eq_ + n_in_),
      n_con_(n_rows_ + n_),
      settings_(settings) {
  max_iterations_ = settings_.max_iterations > 0 ? settings_.max_iterations
                                                 : 10 * (n_ + n_eq_ + n_in_) + 100;
  H_ = Eigen::MatrixXd::Zero(n_, n_);
  L_ = Eigen::MatrixXd::Zero(n_, n_);
  Linv_ = Eigen::MatrixXd::Zero(n_, n_);
  A_ = Eigen::MatrixXd::Zero(n_eq_, n_);
  C_ = Eigen::MatrixXd::Zero(n_in_, n_);
  V_ = Eigen::MatrixXd::Zero(n_, n_rows_);
  vnorm_ = Eigen::VectorXd::Zero(n_con_);
  lo_ = Eigen::VectorXd::Zero(n_con_);
  hi_ = Eigen::VectorXd::Zero(n_con_);
  tol_ = Eigen::VectorXd::Zero(n_con_);
  act_ = Eigen::VectorXd::Zero(n_con_);
  is_eq_.assign(n_con_, 0);
  prev_is_eq_.assign(n_con_, 0);
  position_.assign(n_con_, -1);
  skip_.assign(n_con_, 0);
  Q_ = Eigen::MatrixXd::Zero(n_, n_);
  R_ = Eigen::MatrixXd::Zero(n_, n_);
  active_.assign(n_, -1);
  side_.assign(n_, 1);
  active_eq_.assign(n_, 0);
  lambda_ = Eigen::VectorXd::Zero(n_);
  warm_index_.assign(n_, -1);
  warm_side_.assign(n_, 1);
  for (Eigen::VectorXd* v : {&y_, &y0_, &f_, &z_, &w_, &r_, &c_, &g_eff_, &x_prev_, &tmp_}) {
    *v = Eigen::VectorXd::Zero(n_);
  }
  result_.x = Eigen::VectorXd::Zero(n_);
  result_.y_eq = Eigen::VectorXd::Zero(n_eq_);
  result_.y_ineq = Eigen::VectorXd::Zero(n_in_);
  result_.y_bound = Eigen::VectorXd::Zero(n_);
  matrices_set_ = (n_rows_ == 0);
}

Eigen::Ref<const Eigen::VectorXd> DenseQp::Normal(int index) const {
  if (index < n_rows_) return V_.col(index);
  return Linv_.col(index - n_rows_);
}

bool DenseQp::Factorise(double shift) {
  // H + shift I = L L' in place (Eigen's blocked Cholesky on the preallocated L_; no heap
  // allocation at these sizes), then Linv = L^-1 by forward substitution L X = I (the strict
  // upper triangle of X stays exactly zero).
  double max_diag = 0.0;
  for (int j = 0; j < n_; ++j) max_diag = std::max(max_diag, std::abs(H_(j, j)));
  L_ = H_;
  if (shift != 0.0) L_.diagonal().array() += shift;
  Eigen::LLT<Eigen::Ref<Eigen::MatrixXd>, Eigen::Lower> llt(L_);
  if (llt.info() != Eigen::Success) return false;
  const double min_pivot = L_.diagonal().array().square().minCoeff();  // min_j L_jj^2
  if (!std::isfinite(min_pivot) || !(min_pivot > 0.0)) return false;
  if (shift == 0.0 && min_pivot < settings_.pd_threshold * std::max(max_diag, 1e-300)) {
    return false;  // positive definite in name only: treat as semidefinite
  }
  Linv_.setIdentity();
  L_.triangularView<Eigen::Lower>().solveInPlace(Linv_);
  return true;
}

Status DenseQp::SetHessian(const Eigen::Ref<const Eigen::MatrixXd>& H) {
  if (H.rows() != n_ || H.cols() != n_) return hessian_status_ = Status::kInvalidInput;
  for (int j = 0; j < n_; ++j) {
    for (int i = j; i < n_; ++i) {
      if (!std::isfinite(H(i, j))) return hessian_status_ = Status::kInvalidInput;
    }
  }
  H_.triangularView<Eigen::Lower>() = H;
  H_.triangularView<Eigen::StrictlyUpper>() = H_.transpose();
  proximal_ = false;
  shift_ = 0.0;
  rho_ = 0.0;
  qr_valid_ = false;
  if (!Factorise(0.0)) {
    if (!settings_.allow_proximal) return hessian_status_ = Status::kNotConvex;
    double max_diag = 1e-3;
    for (int j = 0; j < n_; ++j) max_diag = std::max(max_diag, std::abs(H_(j, j)));
    rho_scale_ = max_diag;
    rho_ = settings_.proximal_rho * max_diag;
    // H + rho I fails only if H has an eigenvalue below -rho: not convex (to that tolerance).
    if (!Factorise(rho_)) return hessian_status_ = Status::kNotConvex;
    proximal_ = true;
    shift_ = rho_;
  }
  for (int j = 0; j < n_; ++j) vnorm_(n_rows_ + j) = Linv_.col(j).norm();
  hessian_status_ = Status::kOptimal;
  warm_count_ = std::min(warm_count_, n_);
  if (matrices_set_) TransformConstraints();
  return hessian_status_;
}

Status DenseQp::SetConstraintMatrices(const Eigen::Ref<const Eigen::MatrixXd>& A,
                                      const Eigen::Ref<const Eigen::MatrixXd>& C) {
  const bool a_ok = (A.rows() == n_eq_ && (A.cols() == n_ || n_eq_ == 0));
  const bool c_ok = (C.rows() == n_in_ && (C.cols() == n_ || n_in_ == 0));
  if (!a_ok || !c_ok || (n_eq_ > 0 && !A.allFinite()) || (n_in_ > 0 && !C.allFinite())) {
    matrices_set_ = false;
    return Status::kInvalidInput;
  }
  if (n_eq_ > 0) A_ = A;
  if (n_in_ > 0) C_ = C;
  matrices_set_ = true;
  if (hessian_status_ == Status::kOptimal) TransformConstraints();
  return Status::kOptimal;
}

void DenseQp::TransformConstraints() {
  qr_valid_ = false;
  if (n_eq_ > 0) V_.leftCols(n_eq_).noalias() = Linv_ * A_.transpose();
  if (n_in_ > 0) V_.rightCols(n_in_).noalias() = Linv_ * C_.transpose();
  for (int i = 0; i < n_rows_; ++i) vnorm_(i) = V_.col(i).norm();
}

const DenseQpResult& DenseQp::Solve(const Eigen::Ref<const Eigen::MatrixXd>& H,
                                    const Eigen::Ref<const Eigen::VectorXd>& g,
                                    const Eigen::Ref<const Eigen::MatrixXd>& A,
                                    const Eigen::Ref<const Eigen::VectorXd>& b,
                                    const Eigen::Ref<const Eigen::MatrixXd>& C,
                                    const Eigen::Ref<const Eigen::VectorXd>& l,
                                    const Eigen::Ref<const Eigen::VectorXd>& u,
                                    const Eigen::Ref<const Eigen::VectorXd>& lb,
                                    const Eigen::Ref<const Eigen::VectorXd>& ub) {
  matrices_set_ = false;  // transform once, after the factorisation
  const Status hs = SetHessian(H);
  const Status cs = SetConstraintMatrices(A, C);
  if (hs != Status::kOptimal || cs != Status::kOptimal) {
    result_.status = (cs != Status::kOptimal) ? cs : hs;
    result_.iterations = 0;
    result_.proximal_iterations = 0;
    return result_;
  }
  return Solve(g, b, l, u, lb, ub);
}

const DenseQpResult& DenseQp::Solve(const Eigen::Ref<const Eigen::VectorXd>& g,
                                    const Eigen::Ref<const Eigen::VectorXd>& b,
                                    const Eigen::Ref<const Eigen::VectorXd>& l,
                                    const Eigen::Ref<const Eigen::VectorXd>& u,
                                    const Eigen::Ref<const Eigen::VectorXd>& lb,
                                    const Eigen::Ref<const Eigen::VectorXd>& ub) {
  result_.iterations = 0;
  result_.proximal_iterations = 0;
  result_.active_count = 0;
  iterations_ = 0;
  auto fail = [this](Status s) -> const DenseQpResult& {
    result_.status = s;
    return result_;
  };
  if (hessian_status_ != Status::kOptimal) return fail(hessian_status_);
  if (!matrices_set_) return fail(Status::kInvalidInput);
  const bool bounds_given = lb.size() == n_ && ub.size() == n_;
  if (g.size() != n_ || b.size() != n_eq_ || l.size() != n_in_ || u.size() != n_in_ ||
      !(bounds_given || (lb.size() == 0 && ub.size() == 0))) {
    return fail(Status::kInvalidInput);
  }
  if (!g.allFinite() || !b.allFinite() || l.hasNaN() || u.hasNaN() ||
      (bounds_given && (lb.hasNaN() || ub.hasNaN()))) {
    return fail(Status::kInvalidInput);
  }

  // Unified constraint data: [A rows | C rows | bounds].
  bool trivially_infeasible = false;
  has_bounds_ = false;
  for (int i = 0; i < n_con_; ++i) {
    double lo, hi;
    if (i < n_eq_) {
      lo = hi = b(i);
    } else if (i < n_rows_) {
      lo = l(i - n_eq_);
      hi = u(i - n_eq_);
    } else if (bounds_given) {
      lo = lb(i - n_rows_);
      hi = ub(i - n_rows_);
      has_bounds_ = has_bounds_ || std::isfinite(lo) || std::isfinite(hi);
    } else {
      lo = -kInf;
      hi = kInf;
    }
    if (lo > hi || lo == kInf || hi == -kInf) trivially_infeasible = true;
    lo_(i) = lo;
    hi_(i) = hi;
    is_eq_[i] = (lo == hi) ? 1 : 0;
    const double mag = std::max(std::isfinite(lo) ? std::abs(lo) : 0.0,
                                std::isfinite(hi) ? std::abs(hi) : 0.0);
    tol_(i) = settings_.primal_tolerance * (1.0 + mag);
  }
  if (trivially_infeasible) return fail(Status::kInfeasible);
  if (!settings_.warm_start) warm_count_ = 0;

  Status status = Status::kOptimal;
  if (!proximal_) {
    const Inner r = SolveSubproblem(g);
    result_.proximal_iterations = 1;
    status = r == Inner::kOptimal      ? Status::kOptimal
             : r == Inner::kInfeasible ? Status::kInfeasible
                                       : Status::kIterationLimit;
    if (status == Status::kOptimal && settings_.refinement_steps > 0) {
      Refine(g, settings_.refinement_steps);
    }
  } else {
    // Proximal point iterations on the constant factor of H + rho I.
    if (!(settings_.warm_start && result_.x.allFinite())) x_prev_.setZero();
    else x_prev_ = result_.x;
    const double tol = settings_.proximal_tolerance * (1.0 + g.lpNorm<Eigen::Infinity>());
    status = Status::kIterationLimit;
    for (int it = 0; it < settings_.max_proximal_iterations; ++it) {
      g_eff_ = g - rho_ * x_prev_;
      const Inner r = SolveSubproblem(g_eff_);
      result_.proximal_iterations = it + 1;
      if (r == Inner::kInfeasible && rho_ < kMaxProximalRho * rho_scale_) {
        // A small rho makes H + rho I badly conditioned; an infeasibility found then may be
        // rounding. Retry with a 10x larger rho (the feasible set does not depend on rho).
        rho_ *= 10.0;
        shift_ = rho_;
        Factorise(rho_);
        qr_valid_ = false;
        for (int j = 0; j < n_; ++j) vnorm_(n_rows_ + j) = Linv_.col(j).norm();
        TransformConstraints();
        warm_count_ = 0;
        continue;
      }
      if (r != Inner::kOptimal) {
        status = r == Inner::kInfeasible ? Status::kInfeasible : Status::kIterationLimit;
        break;
      }
      tmp_.noalias() = Linv_.transpose() * y_;
      const double dual_residual = rho_ * (tmp_ - x_prev_).lpNorm<Eigen::Infinity>();
      x_prev_ = tmp_;
      if (dual_residual <= tol) {
        status = Status::kOptimal;
        Refine(g_eff_, std::max(settings_.refinement_steps, 2));
        break;
      }
    }
  }
  FinishResult(g, status);
  return result_;
}

double DenseQp::Project(int index, int side) {
  // z = (I - Q Q') v, w = Q' v for v = side * v_index; one re-orthogonalisation if needed.
  z_ = Normal(index);
  if (side < 0) z_ = -z_;
  const double v_norm = vnorm_(index);
  if (k_ > 0) {
    auto Q = Q_.leftCols(k_);
    w_.head(k_).noalias() = Q.transpose() * z_;
    z_.noalias() -= Q * w_.head(k_);
    double z_norm = z_.norm();
    if (z_norm < 0.7 * v_norm) {
      tmp_.head(k_).noalias() = Q.transpose() * z_;
      z_.noalias() -= Q * tmp_.head(k_);
      w_.head(k_) += tmp_.head(k_);
      z_norm = z_.norm();
    }
    return z_norm;
  }
  return z_.norm();
}

void DenseQp::AddToActiveSet(int index, int side, double z_norm) {
  Q_.col(k_) = z_ / z_norm;
  R_.col(k_).head(k_) = w_.head(k_);
  R_(k_, k_) = z_norm;
  active_[k_] = index;
  side_[k_] = side;
  active_eq_[k_] = is_eq_[index];
  lambda_(k_) = 0.0;
  position_[index] = k_;
  ++k_;
}

void DenseQp::RemoveFromActiveSet(int pos) {
  position_[active_[pos]] = -1;
  for (int c = pos; c + 1 < k_; ++c) {
    R_.col(c).head(c + 2) = R_.col(c + 1).head(c + 2);
    active_[c] = active_[c + 1];
    side_[c] = side_[c + 1];
    active_eq_[c] = active_eq_[c + 1];
    lambda_(c) = lambda_(c + 1);
    position_[active_[c]] = c;
  }
  // R is now upper Hessenberg from column pos: restore it with Givens rotations G, R <- G'R,
  // Q <- Q G, which keeps Q R unchanged.
  for (int i = pos; i + 1 < k_; ++i) {
    Eigen::JacobiRotation<double> G;
    G.makeGivens(R_(i, i), R_(i + 1, i));
    R_.block(0, i, k_, k_ - 1 - i).applyOnTheLeft(i, i + 1, G.adjoint());
    R_(i + 1, i) = 0.0;
    Q_.leftCols(k_).applyOnTheRight(i, i + 1, G);
  }
  --k_;
}

void DenseQp::SolveOnActiveSet() {
  // Optimum of 1/2|y|^2 + f'y on {N' y = beta}: with N = Q R, c = R^-T beta - Q' y0,
  // y = y0 + Q c and lambda = R^-1 c.
  if (k_ == 0) {
    y_ = y0_;
    return;
  }
  for (int p = 0; p < k_; ++p) {
    const int i = active_[p];
    c_(p) = side_[p] > 0 ? lo_(i) : -hi_(i);
  }
  auto R = R_.topLeftCorner(k_, k_);
  auto Q = Q_.leftCols(k_);
  R.transpose().triangularView<Eigen::Lower>().solveInPlace(c_.head(k_));
  c_.head(k_).noalias() -= Q.transpose() * y0_;
  lambda_.head(k_) = c_.head(k_);
  R.triangularView<Eigen::Upper>().solveInPlace(lambda_.head(k_));
  y_ = y0_;
  y_.noalias() += Q * c_.head(k_);
}

void DenseQp::Refine(const Eigen::Ref<const Eigen::VectorXd>& g_eff, int steps) {
  // Iterative refinement of the equality-constrained optimum on the final active set, with the
  // residuals measured in x (not y = L'x, where rounding is amplified by |L^-1|):
  //   r_d = (H + shift I) x + g - N lambda,  r_p = beta - N'x,
  // then in y: e = L^-1 r_d, R dlambda = R^-T r_p + Q'e, dy = Q (R dlambda) - e.
  auto R = R_.topLeftCorner(k_, k_);
  auto Q = Q_.leftCols(k_);
  for (int step = 0; step < steps; ++step) {
    tmp_.noalias() = Linv_.transpose() * y_;  // x
    r_.noalias() = H_.selfadjointView<Eigen::Lower>() * tmp_;
    r_ += shift_ * tmp_ + g_eff;
    for (int p = 0; p < k_; ++p) {
      const int i = active_[p];
      double ax;
      if (i < n_eq_) {
        ax = A_.row(i).dot(tmp_);
        r_.noalias() -= (lambda_(p) * side_[p]) * A_.row(i).transpose();
      } else if (i < n_rows_) {
        ax = C_.row(i - n_eq_).dot(tmp_);
        r_.noalias() -= (lambda_(p) * side_[p]) * C_.row(i - n_eq_).transpose();
      } else {
        ax = tmp_(i - n_rows_);
        r_(i - n_rows_) -= lambda_(p) * side_[p];
      }
      c_(p) = side_[p] > 0 ? lo_(i) - ax : ax - hi_(i);  // beta - side * a'x
    }
    z_.noalias() = Linv_ * r_;  // e
    if (k_ > 0) {
      R.transpose().triangularView<Eigen::Lower>().solveInPlace(c_.head(k_));
      c_.head(k_).noalias() += Q.transpose() * z_;
      y_.noalias() += Q * c_.head(k_);
      R.triangularView<Eigen::Upper>().solveInPlace(c_.head(k_));
      lambda_.head(k_) += c_.head(k_);
    }
    y_ -= z_;
  }
}

void DenseQp::ComputeActivities() {
  if (n_rows_ > 0) act_.head(n_rows_).noalias() = V_.transpose() * y_;
  if (has_bounds_) {
    act_.tail(n_).noalias() = Linv_.transpose().triangularView<Eigen::Upper>() * y_;
  }
}

DenseQp::Inner DenseQp::SolveSubproblem(const Eigen::VectorXd& g_eff) {
  f_.noalias() = Linv_.triangularView<Eigen::Lower>() * g_eff;
  y0_ = -f_;
  const double dep = settings_.dependency_tolerance;
  std::fill(skip_.begin(), skip_.end(), 0);
  // With unchanged H, A, C and equality pattern, the factorisation of the last active set is
  // still valid: start from it directly (O(n k) instead of rebuilding it in O(n k^2)).
  const bool reuse = settings_.warm_start && qr_valid_ && is_eq_ == prev_is_eq_;
  qr_valid_ = false;
  if (reuse) {
    for (int p = k_ - 1; p >= 0; --p) {
      const int i = active_[p];
      if (!active_eq_[p] && !std::isfinite(side_[p] > 0 ? lo_(i) : hi_(i))) RemoveFromActiveSet(p);
    }
  } else {
    for (int p = 0; p < k_; ++p) position_[active_[p]] = -1;
    k_ = 0;
    // Equalities first, then the previous active set; dependent normals are skipped here and
    // handled by the main loop if they turn out violated.
    for (int i = 0; i < n_con_ && k_ < n_; ++i) {
      if (!is_eq_[i]) continue;
      const double zn = Project(i, 1);
      if (zn > dep * vnorm_(i)) AddToActiveSet(i, 1, zn);
    }
    for (int j = 0; j < warm_count_ && k_ < n_; ++j) {
      const int i = warm_index_[j];
      const int side = warm_side_[j];
      if (is_eq_[i] || position_[i] >= 0) continue;
      if (!std::isfinite(side > 0 ? lo_(i) : hi_(i))) continue;
      const double zn = Project(i, side);
      if (zn > dep * vnorm_(i)) AddToActiveSet(i, side, zn);
    }
  }
  prev_is_eq_ = is_eq_;
  // Make the start dual feasible: drop warm constraints with negative multipliers.
  for (;;) {
    SolveOnActiveSet();
    int worst = -1;
    double most_negative = 0.0;
    for (int p = 0; p < k_; ++p) {
      if (!active_eq_[p] && lambda_(p) < most_negative) {
        most_negative = lambda_(p);
        worst = p;
      }
    }
    if (worst < 0) break;
    RemoveFromActiveSet(worst);
  }
  for (int p = 0; p < k_; ++p) {
    if (!active_eq_[p]) lambda_(p) = std::max(lambda_(p), 0.0);
  }

  int refinements = 0;
  int changes = 0;
  for (;;) {
    ComputeActivities();
    int best = -1;
    int best_side = 1;
    double best_score = 0.0;
    for (int i = 0; i < n_con_; ++i) {
      if (position_[i] >= 0 || skip_[i]) continue;
      const double a = act_(i);
      const double viol_lo = lo_(i) - a;
      const double viol_hi = a - hi_(i);
      const double viol = std::max(viol_lo, viol_hi);
      if (viol > tol_(i)) {
        const double score = viol / std::max(vnorm_(i), 1e-300);
        if (score > best_score) {
          best_score = score;
          best = i;
          best_side = viol_lo >= viol_hi ? 1 : -1;
        }
      }
    }
    if (best < 0) {
      // Recompute the iterate from the active set (removes drift of the updates), then check
      // once more; drift is tiny, so this ends after one or two rounds.
      if (refinements >= 2) {
        SaveWarmStart();
        qr_valid_ = true;
        return Inner::kOptimal;
      }
      ++refinements;
      SolveOnActiveSet();
      int worst = -1;
      double most_negative = 0.0;
      for (int p = 0; p < k_; ++p) {
        if (!active_eq_[p] && lambda_(p) < most_negative) {
          most_negative = lambda_(p);
          worst = p;
        }
      }
      if (worst >= 0 && most_negative < -1e-12 * (1.0 + lambda_.head(k_).lpNorm<Eigen::Infinity>())) {
        RemoveFromActiveSet(worst);
        SolveOnActiveSet();
      }
      for (int p = 0; p < k_; ++p) {
        if (!active_eq_[p]) lambda_(p) = std::max(lambda_(p), 0.0);
      }
      continue;
    }

    const int p_idx = best;
    const int side = best_side;
    double s_p = side > 0 ? act_(p_idx) - lo_(p_idx) : hi_(p_idx) - act_(p_idx);  // < 0
    double lambda_p = 0.0;
    for (;;) {
      if (++changes > max_iterations_) return Inner::kIterationLimit;
      ++iterations_;
      const double zn = Project(p_idx, side);
      // Dual direction r = R^-1 w.
      if (k_ > 0) {
        r_.head(k_) = w_.head(k_);
        R_.topLeftCorner(k_, k_).triangularView<Eigen::Upper>().solveInPlace(r_.head(k_));
      }
      double t1 = kInf;
      int block = -1;
      for (int j = 0; j < k_; ++j) {
        if (!active_eq_[j] && r_(j) > 0.0) {
          const double t = lambda_(j) / r_(j);
          if (t < t1) {
            t1 = t;
            block = j;
          }
        }
      }
      const bool dependent = zn <= dep * vnorm_(p_idx);
      const double t2 = dependent ? kInf : -s_p / (zn * zn);
      if (t1 == kInf && t2 == kInf) {
        // p's normal is a combination of active normals that no inequality can give way to:
        // a Farkas certificate with margin -s_p. Trust it only above rounding level; otherwise
        // p is a dependent constraint violated by rounding: leave it out of this solve.
        const double beta = side > 0 ? lo_(p_idx) : hi_(p_idx);
        if (-s_p > settings_.infeasibility_tolerance * (1.0 + std::abs(beta))) {
          return Inner::kInfeasible;
        }
        skip_[p_idx] = 1;
        break;
      }
      const double t = std::min(t1, t2);
      if (!dependent) {
        y_.noalias() += t * z_;
        s_p += t * zn * zn;
      }
      if (k_ > 0) lambda_.head(k_).noalias() -= t * r_.head(k_);
      lambda_p += t;
      if (!dependent && t2 <= t1) {
        AddToActiveSet(p_idx, side, zn);
        lambda_(k_ - 1) = lambda_p;
        break;
      }
      lambda_(block) = 0.0;
      RemoveFromActiveSet(block);
    }
  }
}

void DenseQp::FinishResult(const Eigen::Ref<const Eigen::VectorXd>& g, Status status) {
  result_.status = status;
  result_.x.noalias() = Linv_.transpose().triangularView<Eigen::Upper>() * y_;
  result_.y_eq.setZero();
  result_.y_ineq.setZero();
  result_.y_bound.setZero();
  for (int p = 0; p < k_; ++p) {
    const int i = active_[p];
    const double mu = -lambda_(p) * side_[p];
    if (i < n_eq_) result_.y_eq(i) = mu;
    else if (i < n_rows_) result_.y_ineq(i - n_eq_) = mu;
    else result_.y_bound(i - n_rows_) = mu;
  }
  tmp_.noalias() = H_.selfadjointView<Eigen::Lower>() * result_.x;
  result_.objective = 0.5 * result_.x.dot(tmp_) + g.dot(result_.x);
  result_.iterations = iterations_;
  result_.active_count = k_;
}

void DenseQp::SaveWarmStart() {
  warm_count_ = 0;
  for (int p = 0; p < k_; ++p) {
    if (active_eq_[p]) continue;
    warm_index_[warm_count_] = active_[p];
    warm_side_[warm_count_] = side_[p];
    ++warm_count_;
  }
}

}  // namespace stork::qp
