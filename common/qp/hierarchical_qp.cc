#include "qp/hierarchical_qp.h"

#include <Eigen/Householder>
#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

namespace stork::qp {

HierarchicalQp::HierarchicalQp(int n, const std::vector<HqpLevelSize>& levels,
                               const HierarchicalQpSettings& settings)
    : n_(std::max(n, 1)), settings_(settings) {
  // The level QPs are strictly convex through the Tikhonov term: solve them directly (no
  // proximal iterations) as long as the regularisation is above rounding.
  settings_.qp.pd_threshold = std::min(settings_.qp.pd_threshold, 0.1 * settings_.regularisation);
  int max_m = 0;
  int total_p = 0;
  levels_.resize(levels.size());
  // QP sizes per level first (the vector of QPs must not reallocate while being filled).
  std::size_t num_qps = 0;
  {
    int rows_above = 0, p_sum = 0;
    for (const HqpLevelSize& ls : levels) {
      p_sum += std::max(ls.ineq_rows, 0);
      const int rmin = std::max(1, n_ - rows_above);
      // Rough footprint of a DenseQp with r variables and p_sum inequality rows.
      std::size_t bytes = 0;
      for (int r = rmin; r < n_; ++r) {
        const std::size_t rr = static_cast<std::size_t>(r), pp = static_cast<std::size_t>(p_sum);
        bytes += 8 * (5 * rr * rr + 2 * rr * pp + 8 * (rr + pp));
      }
      const bool pool = rmin < n_ && bytes <= settings_.pool_budget_bytes;
      qp_rmin_.push_back(pool ? rmin : n_);
      qp_first_.push_back(static_cast<int>(num_qps));
      num_qps += static_cast<std::size_t>(n_ - qp_rmin_.back() + 1);
      rows_above += std::max(ls.task_rows, 0);
    }
  }
  qps_.reserve(num_qps);
  for (std::size_t i = 0; i < levels.size(); ++i) {
    Level& lv = levels_[i];
    lv.max_m = std::max(levels[i].task_rows, 0);
    lv.max_p = std::max(levels[i].ineq_rows, 0);
    lv.A = Eigen::MatrixXd::Zero(lv.max_m, n_);
    lv.b = Eigen::VectorXd::Zero(lv.max_m);
    lv.w = Eigen::VectorXd::Ones(lv.max_m);
    lv.C = Eigen::MatrixXd::Zero(lv.max_p, n_);
    lv.l = Eigen::VectorXd::Zero(lv.max_p);
    lv.u = Eigen::VectorXd::Zero(lv.max_p);
    max_m = std::max(max_m, lv.max_m);
    total_p += lv.max_p;
    qp_rows_.push_back(total_p);
    for (int r = qp_rmin_[i]; r <= n_; ++r) qps_.emplace_back(r, 0, total_p, settings_.qp);
  }
  results_.resize(levels.size());
  level_ineq_used_.assign(levels.size(), 1);
  x_ = Eigen::VectorXd::Zero(n_);
  r_ = Eigen::VectorXd::Zero(max_m);
  gz_ = Eigen::VectorXd::Zero(n_);
  work_ = Eigen::VectorXd::Zero(std::max(n_, max_m) + 1);
  N_ = Eigen::MatrixXd::Identity(n_, n_);
  M_ = Eigen::MatrixXd::Zero(max_m, n_);
  H_ = Eigen::MatrixXd::Zero(n_, n_);
  Caug_ = Eigen::MatrixXd::Zero(total_p, n_);
  laug_ = Eigen::VectorXd::Zero(total_p);
  uaug_ = Eigen::VectorXd::Zero(total_p);
  QR_ = Eigen::MatrixXd::Zero(n_, max_m);
  tau_ = Eigen::VectorXd::Zero(std::max(max_m, 1));
}

bool HierarchicalQp::SetTask(int level, const Eigen::Ref<const Eigen::MatrixXd>& A,
                             const Eigen::Ref<const Eigen::VectorXd>& b) {
  if (level < 0 || level >= num_levels()) return false;
  Level& lv = levels_[level];
  const int m = static_cast<int>(A.rows());
  if (m > lv.max_m || (m > 0 && A.cols() != n_) || b.size() != m || !A.allFinite() ||
      !b.allFinite()) {
    lv.valid = false;
    return false;
  }
  lv.m = m;
  lv.A.topRows(m) = A;
  lv.b.head(m) = b;
  lv.w.head(m).setOnes();
  lv.valid = true;
  return true;
}

bool HierarchicalQp::SetTask(int level, const Eigen::Ref<const Eigen::MatrixXd>& A,
                             const Eigen::Ref<const Eigen::VectorXd>& b,
                             const Eigen::Ref<const Eigen::VectorXd>& w) {
  if (!SetTask(level, A, b)) return false;
  Level& lv = levels_[level];
  if (w.size() != lv.m || !w.allFinite() || (lv.m > 0 && w.minCoeff() <= 0.0)) {
    lv.valid = false;
    return false;
  }
  lv.w.head(lv.m) = w;
  return true;
}

bool HierarchicalQp::SetInequalities(int level, const Eigen::Ref<const Eigen::MatrixXd>& C,
                                     const Eigen::Ref<const Eigen::VectorXd>& l,
                                     const Eigen::Ref<const Eigen::VectorXd>& u) {
  if (level < 0 || level >= num_levels()) return false;
  Level& lv = levels_[level];
  const int p = static_cast<int>(C.rows());
  if (p > lv.max_p || (p > 0 && C.cols() != n_) || l.size() != p || u.size() != p ||
      !C.allFinite() || l.hasNaN() || u.hasNaN()) {
    lv.valid = false;
    return false;
  }
  lv.p = p;
  lv.C.topRows(p) = C;
  lv.l.head(p) = l;
  lv.u.head(p) = u;
  return true;
}

void HierarchicalQp::ClearInequalities(int level) {
  if (level >= 0 && level < num_levels()) levels_[level].p = 0;
}

DenseQp& HierarchicalQp::LevelQp(int level, int r) {
  const int rmin = qp_rmin_[level];
  return qps_[qp_first_[level] + (r >= rmin ? r - rmin : n_ - rmin)];
}

Status HierarchicalQp::Solve() {
  x_.setZero();
  N_.setIdentity();
  int r = n_;  // dimension of the free space
  Status overall = Status::kOptimal;
  for (int i = 0; i < num_levels(); ++i) {
    Level& lv = levels_[i];
    HqpLevelResult& res = results_[i];
    res = HqpLevelResult{};
    level_ineq_used_[i] = 0;
    if (!lv.valid) {
      res.status = Status::kInvalidInput;
      res.null_dim = r;
      if (overall == Status::kOptimal) overall = res.status;
      continue;
    }
    const int m = lv.m;
    const bool identity_n = (r == n_);  // N is changed only by a rank > 0 update

    // M = W A N (m x r), residual at the current x.
    if (m > 0) {
      if (identity_n) {
        M_.topLeftCorner(m, r) = lv.A.topRows(m);
      } else {
        M_.topLeftCorner(m, r).noalias() = lv.A.topRows(m) * N_.leftCols(r);
      }
      for (int k = 0; k < m; ++k) M_.row(k).head(r) *= lv.w(k);
      r_.head(m).noalias() = lv.A.topRows(m) * x_;
      r_.head(m) -= lv.b.head(m);
      r_.head(m).array() *= lv.w.head(m).array();
    }

    // The level's QP in z: r variables, or n with the last n - r fixed at 0 by an identity
    // block when this level has no QP of size r (see LevelQp).
    DenseQp& qp = LevelQp(i, r);
    const int nz = qp.n();
    H_.topLeftCorner(nz, nz).setZero();
    gz_.head(nz).setZero();
    double max_diag = 1.0;
    if (m > 0 && r > 0) {
      H_.topLeftCorner(r, r).noalias() = M_.topLeftCorner(m, r).transpose() * M_.topLeftCorner(m, r);
      gz_.head(r).noalias() = M_.topLeftCorner(m, r).transpose() * r_.head(m);
      max_diag = std::max(1.0, H_.diagonal().head(r).maxCoeff());
    }
    const double eps = settings_.regularisation * max_diag;
    res.regularisation = eps;
    H_.diagonal().head(r).array() += eps;
    H_.diagonal().segment(r, nz - r).setOnes();

    // Inequalities of this and the higher levels, in z.
    const int rows = qp_rows_[i];
    int row = 0;
    for (int j = 0; j <= i; ++j) {
      const Level& lj = levels_[j];
      if (j < i && !level_ineq_used_[j]) continue;
      if (j == i && !lv.valid) continue;
      const int p = lj.p;
      if (p == 0) continue;
      auto Cz = Caug_.block(row, 0, p, nz);
      if (identity_n) {
        Cz = lj.C.topRows(p);
      } else {
        Cz.leftCols(r).noalias() = lj.C.topRows(p) * N_.leftCols(r);
        Cz.rightCols(nz - r).setZero();
      }
      laug_.segment(row, p).noalias() = -(lj.C.topRows(p) * x_);
      uaug_.segment(row, p) = laug_.segment(row, p) + lj.u.head(p);
      laug_.segment(row, p) += lj.l.head(p);
      row += p;
    }
    // Unused rows of this level's QP: no constraint.
    if (row < rows) {
      Caug_.block(row, 0, rows - row, nz).setZero();
      laug_.segment(row, rows - row).setConstant(-std::numeric_limits<double>::infinity());
      uaug_.segment(row, rows - row).setConstant(std::numeric_limits<double>::infinity());
    }

    const DenseQpResult& qr =
        qp.Solve(H_.topLeftCorner(nz, nz), gz_.head(nz), empty_mat_, empty_vec_,
                 Caug_.topLeftCorner(rows, nz), laug_.head(rows), uaug_.head(rows), empty_vec_,
                 empty_vec_);
    res.status = qr.status;
    res.iterations = qr.iterations;
    res.proximal_iterations = qr.proximal_iterations;
    if (qr.status != Status::kOptimal) {
      if (overall == Status::kOptimal) overall = qr.status;
      res.null_dim = r;
      continue;
    }
    level_ineq_used_[i] = 1;
    if (identity_n) {
      x_ += qr.x.head(r);
    } else {
      x_.noalias() += N_.leftCols(r) * qr.x.head(r);
    }

    // Null-space update: pivoted Householder QR of (W A N)' (r x m); W does not change it.
    int rank = 0;
    if (m > 0 && r > 0) {
      auto T = QR_.topLeftCorner(r, m);
      T = M_.topLeftCorner(m, r).transpose();
      const int kmax = std::min(r, m);
      double first = 0.0;
      for (int j = 0; j < kmax; ++j) {
        int piv = j;
        double best = -1.0;
        for (int c = j; c < m; ++c) {
          const double nc = T.col(c).tail(r - j).squaredNorm();
          if (nc > best) {
            best = nc;
            piv = c;
          }
        }
        if (piv != j) T.col(j).swap(T.col(piv));
        const double norm = std::sqrt(std::max(best, 0.0));
        if (j == 0) first = std::max(norm, 1.0);
        if (norm <= settings_.rank_tolerance * first) break;
        double beta = 0.0;
        T.col(j).tail(r - j).makeHouseholderInPlace(tau_(j), beta);
        T(j, j) = beta;
        if (j + 1 < m) {
          T.block(j, j + 1, r - j, m - j - 1)
              .applyHouseholderOnTheLeft(T.col(j).tail(r - j - 1), tau_(j), work_.data());
        }
        rank = j + 1;
      }
      // N <- N H_0 H_1 ... H_{rank-1}; the trailing r - rank columns span null(A N).
      for (int j = 0; j < rank; ++j) {
        N_.middleCols(j, r - j)
            .applyHouseholderOnTheRight(T.col(j).tail(r - j - 1), tau_(j), work_.data());
      }
      for (int c = 0; c < r - rank; ++c) N_.col(c) = N_.col(rank + c);
      r -= rank;
    }
    res.rank = rank;
    res.null_dim = r;
  }
  // Final residuals.
  for (int i = 0; i < num_levels(); ++i) {
    const Level& lv = levels_[i];
    if (lv.m == 0) continue;
    r_.head(lv.m).noalias() = lv.A.topRows(lv.m) * x_;
    r_.head(lv.m) -= lv.b.head(lv.m);
    r_.head(lv.m).array() *= lv.w.head(lv.m).array();
    results_[i].residual = r_.head(lv.m).norm();
  }
  return overall;
}

}  // namespace stork::qp
