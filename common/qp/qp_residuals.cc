#include "qp/qp_residuals.h"

#include <algorithm>
#include <cmath>

namespace stork::qp {

namespace {

struct RowTerms {
  double primal = 0.0, sign = 0.0, comp = 0.0, support = 0.0, support_mag = 0.0, bound_mag = 0.0;
};

// One block of two-sided rows: activities s, bounds [lo, hi], multipliers y (> 0 at hi).
void Accumulate(const Eigen::VectorXd& s, const Eigen::Ref<const Eigen::VectorXd>& lo,
                const Eigen::Ref<const Eigen::VectorXd>& hi, const Eigen::VectorXd& y,
                RowTerms* t) {
  for (Eigen::Index i = 0; i < s.size(); ++i) {
    const double v = std::max(lo(i) - s(i), s(i) - hi(i));
    t->primal = std::max(t->primal, std::max(v, 0.0));
    if (std::isfinite(lo(i))) t->bound_mag = std::max(t->bound_mag, std::abs(lo(i)));
    if (std::isfinite(hi(i))) t->bound_mag = std::max(t->bound_mag, std::abs(hi(i)));
    const double yi = y(i);
    if (yi > 0.0) {
      if (!std::isfinite(hi(i))) {
        t->sign = std::max(t->sign, yi);
      } else {
        t->comp = std::max(t->comp, yi * std::abs(hi(i) - s(i)));
        t->support += yi * hi(i);
        t->support_mag = std::max(t->support_mag, std::abs(yi * hi(i)));
      }
    } else if (yi < 0.0) {
      if (!std::isfinite(lo(i))) {
        t->sign = std::max(t->sign, -yi);
      } else {
        t->comp = std::max(t->comp, -yi * std::abs(s(i) - lo(i)));
        t->support += yi * lo(i);
        t->support_mag = std::max(t->support_mag, std::abs(yi * lo(i)));
      }
    }
  }
}

}  // namespace

double KktResiduals::MaxAbsolute() const {
  return std::max({primal, dual, dual_sign, complementarity, gap});
}

double KktResiduals::MaxScaled() const {
  return std::max({primal_scaled, dual_scaled, dual_sign, complementarity_scaled, gap_scaled});
}

KktResiduals ComputeKktResiduals(const Eigen::Ref<const Eigen::MatrixXd>& H,
                                 const Eigen::Ref<const Eigen::VectorXd>& g,
                                 const Eigen::Ref<const Eigen::MatrixXd>& A,
                                 const Eigen::Ref<const Eigen::VectorXd>& b,
                                 const Eigen::Ref<const Eigen::MatrixXd>& C,
                                 const Eigen::Ref<const Eigen::VectorXd>& l,
                                 const Eigen::Ref<const Eigen::VectorXd>& u,
                                 const Eigen::Ref<const Eigen::VectorXd>& lb,
                                 const Eigen::Ref<const Eigen::VectorXd>& ub,
                                 const DenseQpResult& r) {
  KktResiduals k;
  const Eigen::VectorXd& x = r.x;
  const Eigen::VectorXd Hx = H * x;
  Eigen::VectorXd grad = Hx + g;
  double dual_mag = std::max(Hx.lpNorm<Eigen::Infinity>(), g.lpNorm<Eigen::Infinity>());
  RowTerms t;
  double eq_primal = 0.0, act_mag = 0.0, b_support = 0.0;
  if (A.rows() > 0) {
    const Eigen::VectorXd Aty = A.transpose() * r.y_eq;
    grad += Aty;
    dual_mag = std::max(dual_mag, Aty.lpNorm<Eigen::Infinity>());
    const Eigen::VectorXd Ax = A * x;
    eq_primal = (Ax - b).lpNorm<Eigen::Infinity>();
    act_mag = std::max({act_mag, Ax.lpNorm<Eigen::Infinity>(), b.lpNorm<Eigen::Infinity>()});
    b_support = b.dot(r.y_eq);
    t.support_mag = std::max(t.support_mag, b.cwiseProduct(r.y_eq).lpNorm<Eigen::Infinity>());
  }
  if (C.rows() > 0) {
    const Eigen::VectorXd Cty = C.transpose() * r.y_ineq;
    grad += Cty;
    dual_mag = std::max(dual_mag, Cty.lpNorm<Eigen::Infinity>());
    const Eigen::VectorXd Cx = C * x;
    act_mag = std::max(act_mag, Cx.lpNorm<Eigen::Infinity>());
    Accumulate(Cx, l, u, r.y_ineq, &t);
  }
  if (lb.size() > 0) {
    grad += r.y_bound;
    dual_mag = std::max(dual_mag, r.y_bound.lpNorm<Eigen::Infinity>());
    act_mag = std::max(act_mag, x.lpNorm<Eigen::Infinity>());
    Accumulate(x, lb, ub, r.y_bound, &t);
  }
  k.primal = std::max(eq_primal, t.primal);
  k.dual = grad.lpNorm<Eigen::Infinity>();
  k.dual_sign = t.sign;
  k.complementarity = t.comp;
  const double xHx = x.dot(Hx);
  const double gx = g.dot(x);
  k.gap = std::abs(xHx + gx + b_support + t.support);
  k.primal_scaled = k.primal / (1.0 + std::max(act_mag, t.bound_mag));
  k.dual_scaled = k.dual / (1.0 + dual_mag);
  k.gap_scaled = k.gap / (1.0 + std::max({std::abs(xHx), std::abs(gx), t.support_mag}));
  const double y_mag = std::max({r.y_eq.size() ? r.y_eq.lpNorm<Eigen::Infinity>() : 0.0,
                                 r.y_ineq.size() ? r.y_ineq.lpNorm<Eigen::Infinity>() : 0.0,
                                 r.y_bound.size() ? r.y_bound.lpNorm<Eigen::Infinity>() : 0.0});
  k.complementarity_scaled =
      k.complementarity / (1.0 + std::max(y_mag, 1.0) * std::max(act_mag, t.bound_mag));
  return k;
}

}  // namespace stork::qp
