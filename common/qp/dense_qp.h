#pragma once
// Dense convex QP solver: a dual active-set method (Goldfarb-Idnani) for
//
//   minimize    1/2 x'Hx + g'x
//   subject to  A x = b,   l <= C x <= u,   lb <= x <= ub
//
// with x in R^n, A in R^(n_eq x n), C in R^(n_ineq x n). Sized at construction; Solve() makes no
// heap allocation. See docs/qp.md for the algorithm, the statuses and measured results.

#include <Eigen/Core>
#include <vector>

namespace stork::qp {

/// How a solve ended. Anything but kOptimal means the returned x is not a solution.
enum class Status {
  kOptimal,         ///< KKT conditions hold to the tolerances in DenseQpSettings.
  kInfeasible,      ///< The constraints admit no point (proved by the dual method), or l > u.
  kIterationLimit,  ///< max_iterations (or max_proximal_iterations) reached; x is not optimal.
  kNotConvex,       ///< H has an eigenvalue below -proximal_rho * max|H_ii| (or is not PD and
                    ///< the proximal mode is off).
  kInvalidInput,    ///< NaN/Inf in data that must be finite, a size mismatch, or no Hessian set.
};

/// Human-readable name of a status ("optimal", "infeasible", ...).
const char* ToString(Status status);

/// Tolerances and limits. Defaults suit both the 1 kHz controllers and high-accuracy tests.
struct DenseQpSettings {
  /// A constraint counts as violated when it is off by more than
  /// primal_tolerance * (1 + |bound|).
  double primal_tolerance = 1e-12;
  /// A new constraint normal whose component orthogonal to the active normals (in the metric of
  /// H) is below dependency_tolerance times its norm is treated as linearly dependent.
  double dependency_tolerance = 1e-12;
  /// A violated constraint that depends linearly on active ones (so no step can fix it) proves
  /// infeasibility only if violated by more than infeasibility_tolerance * (1 + |bound|);
  /// below that it is rounding (e.g. rank-deficient equalities) and is ignored for the solve.
  double infeasibility_tolerance = 1e-9;
  /// Active-set changes allowed per solve (per proximal subproblem); 0 picks
  /// 10 * (n + n_eq + n_ineq) + 100.
  int max_iterations = 0;
  /// Reuse the previous solve's active set as the starting point.
  bool warm_start = true;
  /// When H is only positive semidefinite (or badly conditioned), solve a sequence of proximal
  /// subproblems min 1/2 x'(H + rho I)x + (g - rho x_k)'x, which converges to a solution of the
  /// original problem. false: such an H is reported kNotConvex.
  bool allow_proximal = true;
  /// H counts as positive definite when min_j L_jj^2 >= pd_threshold * max_j H_jj.
  double pd_threshold = 1e-9;
  /// Proximal weight relative to max(1e-3, max_j H_jj). Smaller converges in fewer outer
  /// iterations but conditions H + rho I worse; an infeasibility found with a small rho is
  /// re-checked with rho 10x larger (up to 1e-2), as it may be rounding.
  double proximal_rho = 1e-5;
  /// Stop the proximal iterations when rho * |x_{k+1} - x_k|_inf (= the dual residual of the
  /// original problem) is below proximal_tolerance * (1 + |g|_inf).
  double proximal_tolerance = 1e-12;
  int max_proximal_iterations = 2000;
  /// Steps of iterative refinement (residuals in x, corrections through the factorisation) on the
  /// final active set. Off by default for positive definite H (the controllers' case: the
  /// dual method is accurate there); at least 2 are always done after proximal iterations.
  int refinement_steps = 0;
};

/// Solution and certificate. Multiplier sign convention (as OSQP / qpbenchmark):
///   H x + g + A'y_eq + C'y_ineq + y_bound = 0,
/// y_ineq_i >= 0 where the upper bound u_i is active, <= 0 where l_i is active, 0 if inactive;
/// y_bound likewise for ub / lb.
struct DenseQpResult {
  Status status = Status::kInvalidInput;
  Eigen::VectorXd x;        ///< n
  Eigen::VectorXd y_eq;     ///< n_eq
  Eigen::VectorXd y_ineq;   ///< n_ineq
  Eigen::VectorXd y_bound;  ///< n
  double objective = 0.0;   ///< 1/2 x'Hx + g'x
  int iterations = 0;       ///< active-set changes (summed over proximal subproblems)
  int proximal_iterations = 0;  ///< subproblems solved (1 when H is positive definite)
  int active_count = 0;     ///< constraints in the final active set
};

/// Goldfarb-Idnani dual active-set solver with a preallocated workspace.
///
/// Two ways to use it:
///  - constant matrices (TP-MPC): SetHessian(H) and SetConstraintMatrices(A, C) once (they
///    factorise H = L L' and precompute L^-1 A', L^-1 C'), then Solve(g, b, l, u, lb, ub) every
///    tick; each solve costs O(n (n_ineq + n_active)) per active-set change.
///  - everything changes (WBC): Solve(H, g, A, b, C, l, u, lb, ub), which refactorises.
/// The active set of one solve warm-starts the next. Infinite entries of l, u, lb, ub mean "no
/// bound" and cost nothing. Pass empty vectors (size 0) for lb, ub when x has no bounds.
class DenseQp {
 public:
  /// @param n       number of variables (>= 1)
  /// @param n_eq    rows of A (>= 0)
  /// @param n_ineq  rows of C (>= 0)
  DenseQp(int n, int n_eq, int n_ineq, const DenseQpSettings& settings = {});

  int n() const { return n_; }
  int n_eq() const { return n_eq_; }
  int n_ineq() const { return n_in_; }
  const DenseQpSettings& settings() const { return settings_; }

  /// Factorises H (n x n, symmetric; only the lower triangle is read). Returns kOptimal on
  /// success, kNotConvex or kInvalidInput otherwise (later solves then return the same status).
  /// No heap allocation.
  Status SetHessian(const Eigen::Ref<const Eigen::MatrixXd>& H);

  /// Stores A (n_eq x n) and C (n_ineq x n) and their transforms by the current factor.
  /// No heap allocation.
  Status SetConstraintMatrices(const Eigen::Ref<const Eigen::MatrixXd>& A,
                               const Eigen::Ref<const Eigen::MatrixXd>& C);

  /// Solves with the stored H, A, C.
  /// @param g   n        linear cost
  /// @param b   n_eq     equality right-hand side
  /// @param l   n_ineq   lower bounds of C x (may be -inf)
  /// @param u   n_ineq   upper bounds of C x (may be +inf); l_i == u_i makes row i an equality
  /// @param lb  n or 0   lower bounds of x (may be -inf)
  /// @param ub  n or 0   upper bounds of x (may be +inf)
  const DenseQpResult& Solve(const Eigen::Ref<const Eigen::VectorXd>& g,
                             const Eigen::Ref<const Eigen::VectorXd>& b,
                             const Eigen::Ref<const Eigen::VectorXd>& l,
                             const Eigen::Ref<const Eigen::VectorXd>& u,
                             const Eigen::Ref<const Eigen::VectorXd>& lb,
                             const Eigen::Ref<const Eigen::VectorXd>& ub);

  /// SetHessian(H), SetConstraintMatrices(A, C), then Solve(g, b, l, u, lb, ub).
  const DenseQpResult& Solve(const Eigen::Ref<const Eigen::MatrixXd>& H,
                             const Eigen::Ref<const Eigen::VectorXd>& g,
                             const Eigen::Ref<const Eigen::MatrixXd>& A,
                             const Eigen::Ref<const Eigen::VectorXd>& b,
                             const Eigen::Ref<const Eigen::MatrixXd>& C,
                             const Eigen::Ref<const Eigen::VectorXd>& l,
                             const Eigen::Ref<const Eigen::VectorXd>& u,
                             const Eigen::Ref<const Eigen::VectorXd>& lb,
                             const Eigen::Ref<const Eigen::VectorXd>& ub);

  /// The result of the last Solve().
  const DenseQpResult& result() const { return result_; }

  /// Forget the active set (the next solve starts cold).
  void ResetWarmStart() {
    warm_count_ = 0;
    qr_valid_ = false;
  }

  /// Whether the stored H is handled by proximal iterations (PSD or badly conditioned), and rho.
  bool uses_proximal() const { return proximal_; }
  double proximal_rho() const { return rho_; }

 private:
  enum class Inner { kOptimal, kInfeasible, kIterationLimit };

  bool Factorise(double shift);
  void TransformConstraints();
  Inner SolveSubproblem(const Eigen::VectorXd& g_eff);
  void ComputeActivities();
  void AddToActiveSet(int index, int side, double z_norm);
  void RemoveFromActiveSet(int position);
  void SolveOnActiveSet();
  double Project(int index, int side);
  void SaveWarmStart();
  void Refine(const Eigen::Ref<const Eigen::VectorXd>& g_eff, int steps);
  void FinishResult(const Eigen::Ref<const Eigen::VectorXd>& g, Status status);
  Eigen::Ref<const Eigen::VectorXd> Normal(int index) const;

  int n_, n_eq_, n_in_, n_rows_, n_con_;
  DenseQpSettings settings_;
  int max_iterations_;

  Status hessian_status_ = Status::kInvalidInput;
  bool matrices_set_ = false;
  bool proximal_ = false;
  double shift_ = 0.0;  // factor is of H + shift_ I
  double rho_ = 0.0;
  double rho_scale_ = 1.0;

  Eigen::MatrixXd H_;     // n x n copy (lower triangle used)
  Eigen::MatrixXd L_;     // Cholesky factor of H + shift I
  Eigen::MatrixXd Linv_;  // L^-1 (lower triangular)
  Eigen::MatrixXd A_, C_;
  Eigen::MatrixXd V_;       // n x (n_eq + n_ineq): L^-1 [A; C]'
  Eigen::VectorXd vnorm_;   // n_con: norms of the transformed normals

  // Per-solve constraint data over the unified index [eq rows | ineq rows | bounds].
  Eigen::VectorXd lo_, hi_, tol_, act_;
  std::vector<char> is_eq_, prev_is_eq_;
  std::vector<int> position_;  // position in the active set or -1
  std::vector<char> skip_;     // dependent constraints violated only by rounding
  bool has_bounds_ = false;

  // Active set: thin QR of the side-signed transformed normals, V_W = Q R.
  int k_ = 0;
  Eigen::MatrixXd Q_, R_;
  std::vector<int> active_;
  std::vector<int> side_;
  std::vector<char> active_eq_;
  Eigen::VectorXd lambda_;  // multipliers of the active constraints (>= 0 for inequalities)

  // Warm start.
  bool qr_valid_ = false;  // Q, R factor the current active set for the current H, A, C
  int warm_count_ = 0;
  std::vector<int> warm_index_, warm_side_;

  // Work vectors.
  Eigen::VectorXd y_, y0_, f_, z_, w_, r_, c_, g_eff_, x_prev_, tmp_;
  int iterations_ = 0;

  DenseQpResult result_;
};

}  // namespace stork::qp
