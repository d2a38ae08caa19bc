#pragma once
// KKT residuals of a DenseQpResult against the problem data, as qpbenchmark measures them.
// A checking utility for tests and diagnostics: it allocates, so keep it out of control ticks.

#include <Eigen/Core>

#include "qp/dense_qp.h"

namespace stork::qp {

/// Infinity-norm residuals. "scaled" versions divide by 1 + the largest magnitude of the terms
/// that make up the residual (so they are relative for large data and absolute for small).
struct KktResiduals {
  double primal = 0.0;          ///< max violation of A x = b, l <= C x <= u, lb <= x <= ub
  double dual = 0.0;            ///< |H x + g + A'y_eq + C'y_ineq + y_bound|_inf (stationarity)
  double dual_sign = 0.0;       ///< largest multiplier of the wrong sign or on an infinite bound
  double complementarity = 0.0; ///< max |y_i| * distance of row i to the bound y_i points at
  double gap = 0.0;             ///< |x'Hx + g'x + b'y_eq + sum(u y+ + l y-) + bounds alike|
  double primal_scaled = 0.0;
  double dual_scaled = 0.0;
  double gap_scaled = 0.0;
  double complementarity_scaled = 0.0;
  /// max(primal, dual, dual_sign, complementarity, gap) (absolute)
  double MaxAbsolute() const;
  /// max of the scaled residuals and dual_sign
  double MaxScaled() const;
};

/// Residuals of (x, y_eq, y_ineq, y_bound) of `result` for the problem
/// min 1/2 x'Hx + g'x s.t. A x = b, l <= C x <= u, lb <= x <= ub (lb, ub may be empty).
KktResiduals ComputeKktResiduals(const Eigen::Ref<const Eigen::MatrixXd>& H,
                                 const Eigen::Ref<const Eigen::VectorXd>& g,
                                 const Eigen::Ref<const Eigen::MatrixXd>& A,
                                 const Eigen::Ref<const Eigen::VectorXd>& b,
                                 const Eigen::Ref<const Eigen::MatrixXd>& C,
                                 const Eigen::Ref<const Eigen::VectorXd>& l,
                                 const Eigen::Ref<const Eigen::VectorXd>& u,
                                 const Eigen::Ref<const Eigen::VectorXd>& lb,
                                 const Eigen::Ref<const Eigen::VectorXd>& ub,
                                 const DenseQpResult& result);

}  // namespace stork::qp
