#pragma once
// Hierarchical (lexicographic) least-squares QP, paper eq. (62): level i minimises
// |W_i (A_i x - b_i)|^2 subject to its own and every higher level's inequalities
// l_j <= C_j x <= u_j (j <= i) while keeping every higher level's optimum A_j x = A_j x*_j.
//
// Cascade by null-space projection: x = x*_{i-1} + N_{i-1} z, where the columns of N_{i-1}
// (orthonormal) span the null space of [A_1; ...; A_{i-1}]. Level i is a dense QP in z:
//
//   min_z 1/2 z'(M'M + eps_i I)z + (M'W r)'z,  M = W A_i N_{i-1},  r = A_i x*_{i-1} - b_i
//   s.t.  l_j - C_j x*_{i-1} <= C_j N_{i-1} z <= u_j - C_j x*_{i-1}   (j <= i)
//
// and N_i = N_{i-1} * null(A_i N_{i-1}) from a column-pivoted Householder QR (rank-revealing).
//
// Regularisation: eps_i = regularisation * max(1, max_k (M'M)_kk) keeps the QP strictly convex
// where A_i N_{i-1} is rank deficient (always, when level i has fewer rows than the remaining
// freedom). It is a Tikhonov term eps_i |x - x*_{i-1}|^2 (N has orthonormal columns): among the
// level's optima it picks the one closest to the higher levels' solution, at the price of a
// level residual larger than the exact optimum by O(eps_i). Higher levels are not affected:
// their task values are kept exactly (to rounding) by the null-space parametrisation, and their
// inequalities are constraints of every lower level.
//
// A level whose task cannot be met (conflicting with higher levels or its inequalities) is met in
// least squares. A level whose inequalities cannot be satisfied together with the higher levels
// is reported kInfeasible: x stays at the higher levels' solution, that level's task does not
// restrict lower levels and its inequalities are left out of the lower levels.
//
// Level QP size: level i's QP has exactly r variables (the free dimension left by the levels
// above), not n: each level keeps one DenseQp per possible r, created at construction (r from
// n - sum of the higher levels' task rows to n), so a WBC-shaped hierarchy (28 variables, 6 + 6
// task rows above the last level) solves 28-, 22- and 16-variable QPs instead of three 28-variable
// QPs padded with fixed variables. When that pool would exceed pool_budget_bytes, the level uses a
// single n-variable QP with the fixed directions padded by an identity block (same solution).
//
// Sizes are fixed at construction; SetTask / SetInequalities / Solve make no heap allocation.

#include <vector>

#include <Eigen/Core>

#include "qp/dense_qp.h"

namespace stork::qp {

/// Maximum sizes of one priority level.
struct HqpLevelSize {
  int task_rows = 0;  ///< rows of A_i
  int ineq_rows = 0;  ///< rows of C_i
};

struct HierarchicalQpSettings {
  /// Tikhonov weight relative to max(1, max diag of the level's Gauss-Newton matrix).
  double regularisation = 1e-10;
  /// A pivot |R_jj| below rank_tolerance * max(1, |R_00|) of the pivoted QR of (A_i N)' ends the
  /// rank (the direction is treated as already fixed).
  double rank_tolerance = 1e-9;
  /// Settings of every level's QP (pd_threshold is lowered to 0.1 * regularisation).
  DenseQpSettings qp;
  /// Memory allowed for the per-rank QPs of one level (see the header comment) [bytes].
  std::size_t pool_budget_bytes = std::size_t{8} << 20;
};

/// What one level achieved in the last Solve().
struct HqpLevelResult {
  Status status = Status::kInvalidInput;  ///< of the level's QP
  double residual = 0.0;       ///< |W_i (A_i x - b_i)|_2 at the final x
  double regularisation = 0.0; ///< eps_i used
  int rank = 0;                ///< rank of A_i N_{i-1} (directions this level fixes)
  int null_dim = 0;            ///< dimension of the free space left to the lower levels
  int iterations = 0;          ///< active-set changes of the level's QP
  int proximal_iterations = 0; ///< proximal subproblems (1 = direct solve; > 1: the level's
                               ///< Gauss-Newton matrix was numerically semidefinite, slow path)
};

class HierarchicalQp {
 public:
  /// @param n       number of variables
  /// @param levels  maximum sizes per level, highest priority first
  HierarchicalQp(int n, const std::vector<HqpLevelSize>& levels,
                 const HierarchicalQpSettings& settings = {});

  int n() const { return n_; }
  int num_levels() const { return static_cast<int>(levels_.size()); }

  /// Sets level i's task |diag(w)(A x - b)|^2 with unit weights.
  /// @param A  m x n, m <= task_rows of the level
  /// @param b  m
  /// @return false (level marked invalid) on a size mismatch or non-finite data
  bool SetTask(int level, const Eigen::Ref<const Eigen::MatrixXd>& A,
               const Eigen::Ref<const Eigen::VectorXd>& b);
  /// As above with weights w (m, > 0); the cost is sum_k (w_k (A x - b)_k)^2.
  bool SetTask(int level, const Eigen::Ref<const Eigen::MatrixXd>& A,
               const Eigen::Ref<const Eigen::VectorXd>& b, const Eigen::Ref<const Eigen::VectorXd>& w);
  /// Sets level i's inequalities l <= C x <= u (C p x n, p <= ineq_rows; +-inf allowed).
  bool SetInequalities(int level, const Eigen::Ref<const Eigen::MatrixXd>& C,
                       const Eigen::Ref<const Eigen::VectorXd>& l,
                       const Eigen::Ref<const Eigen::VectorXd>& u);
  /// Removes level i's inequalities.
  void ClearInequalities(int level);

  /// Runs the cascade. Returns kOptimal when every level is optimal, else the first failing
  /// level's status (x is then the solution of the levels above it, see the header comment).
  Status Solve();

  /// Solution of the last Solve() (n).
  const Eigen::VectorXd& x() const { return x_; }
  const HqpLevelResult& level_result(int level) const { return results_[level]; }

 private:
  struct Level {
    int max_m = 0, max_p = 0;
    int m = 0, p = 0;
    bool valid = true;
    Eigen::MatrixXd A, C;
    Eigen::VectorXd b, w, l, u;
  };

  int n_;
  HierarchicalQpSettings settings_;
  std::vector<Level> levels_;
  // Level i's QPs: qps_[qp_first_[i] + (r - qp_rmin_[i])] has r variables for r in
  // [qp_rmin_[i], n]; qp_rmin_[i] == n means a single n-variable QP (padded when r < n).
  DenseQp& LevelQp(int level, int r);
  std::vector<DenseQp> qps_;
  std::vector<int> qp_first_, qp_rmin_;
  std::vector<int> qp_rows_;  // inequality rows of each level's QP (cumulative)
  std::vector<HqpLevelResult> results_;
  std::vector<char> level_ineq_used_;

  Eigen::VectorXd x_, r_, gz_, work_;
  Eigen::MatrixXd N_, M_, H_, Caug_, QR_;
  Eigen::VectorXd laug_, uaug_, tau_, empty_vec_;
  Eigen::MatrixXd empty_mat_;
};

}  // namespace stork::qp
