// Dense QP (Goldfarb-Idnani): KKT conditions on seeded random problems, including degenerate
// ones, infeasibility detection, statuses, warm start and the no-allocation guarantee.

#include <catch2/catch.hpp>

#include <cmath>
#include <limits>
#include <random>

#include "alloc_counter.h"
#include "qp/dense_qp.h"
#include "qp/qp_residuals.h"

namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;
using stork::qp::ComputeKktResiduals;
using stork::qp::DenseQp;
using stork::qp::DenseQpResult;
using stork::qp::DenseQpSettings;
using stork::qp::KktResiduals;
using stork::qp::Status;

constexpr double kInf = std::numeric_limits<double>::infinity();

struct Problem {
  MatrixXd H, A, C;
  VectorXd g, b, l, u, lb, ub;
};

MatrixXd Gaussian(int rows, int cols, std::mt19937& rng) {
  std::normal_distribution<double> nd;
  MatrixXd m(rows, cols);
  for (int j = 0; j < cols; ++j)
    for (int i = 0; i < rows; ++i) m(i, j) = nd(rng);
  return m;
}

VectorXd GaussianVec(int n, std::mt19937& rng) { return Gaussian(n, 1, rng); }

// H = M'M / n + delta I; rank-deficient (PSD) when psd_rank > 0.
MatrixXd RandomHessian(int n, int psd_rank, std::mt19937& rng) {
  if (psd_rank > 0) {
    const MatrixXd M = Gaussian(psd_rank, n, rng);
    return M.transpose() * M / n;
  }
  std::uniform_real_distribution<double> ud(1e-3, 1.0);
  const MatrixXd M = Gaussian(n, n, rng);
  MatrixXd H = M.transpose() * M / n;
  H.diagonal().array() += ud(rng);
  return H;
}

// A problem built around a known feasible point x_f: rows get random slack or no bound.
Problem RandomFeasible(int n, int n_eq, int n_in, bool bounds, int psd_rank, std::mt19937& rng) {
  std::uniform_real_distribution<double> ud(0.0, 1.0);
  Problem p;
  p.H = RandomHessian(n, psd_rank, rng);
  p.g = GaussianVec(n, rng) * 3.0;
  const VectorXd xf = GaussianVec(n, rng);
  p.A = Gaussian(n_eq, n, rng);
  p.b = p.A * xf;
  p.C = Gaussian(n_in, n, rng);
  const VectorXd cx = p.C * xf;
  p.l.resize(n_in);
  p.u.resize(n_in);
  for (int i = 0; i < n_in; ++i) {
    const double kind = ud(rng);
    p.l(i) = kind < 0.35 ? -kInf : cx(i) - ud(rng);
    p.u(i) = (kind > 0.3 && kind < 0.65) ? kInf : cx(i) + ud(rng);
    if (kind > 0.97) p.u(i) = p.l(i) = cx(i);  // an equality row in C
  }
  if (bounds) {
    p.lb.resize(n);
    p.ub.resize(n);
    for (int j = 0; j < n; ++j) {
      // A PSD H needs a bounded feasible set to have a solution: finite boxes then.
      p.lb(j) = (psd_rank == 0 && ud(rng) < 0.3) ? -kInf : xf(j) - ud(rng);
      p.ub(j) = (psd_rank == 0 && ud(rng) < 0.3) ? kInf : xf(j) + ud(rng);
    }
  }
  return p;
}

// A problem whose optimum x* and multipliers are chosen first: strongly active rows, weakly
// active rows (active with zero multiplier), redundant copies of active rows, equalities that are
// linear combinations of others, and inactive rows.
Problem RandomDegenerate(int n, std::mt19937& rng) {
  std::uniform_real_distribution<double> ud(0.0, 1.0);
  std::uniform_int_distribution<int> pick(0, 1000000);
  Problem p;
  p.H = RandomHessian(n, 0, rng);
  const VectorXd xs = GaussianVec(n, rng);
  const int n_eq_ind = std::max(1, n / 6);
  const int n_eq = n_eq_ind + 2;
  MatrixXd A(n_eq, n);
  A.topRows(n_eq_ind) = Gaussian(n_eq_ind, n, rng);
  A.row(n_eq_ind) = A.row(0) + 2.0 * A.row(n_eq_ind - 1);           // dependent
  A.row(n_eq_ind + 1) = -A.row(0);                                   // dependent
  p.A = A;
  p.b = A * xs;
  const int n_act = std::max(1, n / 4);
  const int n_weak = std::max(1, n / 8);
  const int n_inact = n / 2;
  const int n_red = 2;
  const int n_in = n_act + n_weak + n_inact + n_red;
  p.C = Gaussian(n_in, n, rng);
  p.C.row(n_act + n_weak + n_inact) = 3.0 * p.C.row(0);      // redundant copy of an active row
  p.C.row(n_act + n_weak + n_inact + 1) = p.C.row(1);        // exact duplicate
  const VectorXd cx = p.C * xs;
  p.l = VectorXd::Constant(n_in, -kInf);
  p.u = VectorXd::Constant(n_in, kInf);
  VectorXd y_in = VectorXd::Zero(n_in);
  for (int i = 0; i < n_act + n_weak; ++i) {
    const bool upper = pick(rng) % 2 == 0;
    const double mult = i < n_act ? 0.1 + ud(rng) : 0.0;
    if (upper) {
      p.u(i) = cx(i);
      p.l(i) = cx(i) - 1.0 - ud(rng);
      y_in(i) = mult;
    } else {
      p.l(i) = cx(i);
      p.u(i) = pick(rng) % 3 == 0 ? kInf : cx(i) + 1.0;
      y_in(i) = -mult;
    }
  }
  for (int i = n_act + n_weak; i < n_act + n_weak + n_inact; ++i) {
    p.l(i) = cx(i) - 0.1 - ud(rng);
    p.u(i) = pick(rng) % 2 == 0 ? kInf : cx(i) + 0.1 + ud(rng);
  }
  for (int i = n_act + n_weak + n_inact; i < n_in; ++i) {
    const int src = i == n_act + n_weak + n_inact ? 0 : 1;
    const double s = i == n_act + n_weak + n_inact ? 3.0 : 1.0;
    p.l(i) = std::isfinite(p.l(src)) ? s * p.l(src) : -kInf;
    p.u(i) = std::isfinite(p.u(src)) ? s * p.u(src) : kInf;
  }
  // Weakly active bounds too.
  p.lb = VectorXd::Constant(n, -kInf);
  p.ub = VectorXd::Constant(n, kInf);
  for (int j = 0; j < n; ++j) {
    const double kind = ud(rng);
    if (kind < 0.1) p.lb(j) = xs(j);
    else if (kind < 0.2) p.ub(j) = xs(j);
    else if (kind < 0.5) p.lb(j) = xs(j) - 1.0;
  }
  const VectorXd y_eq = GaussianVec(n_eq_ind, rng);
  VectorXd y_eq_full = VectorXd::Zero(n_eq);
  y_eq_full.head(n_eq_ind) = y_eq;
  p.g = -(p.H * xs + p.A.transpose() * y_eq_full + p.C.transpose() * y_in);
  return p;
}

KktResiduals SolveAndCheck(DenseQp& qp, const Problem& p) {
  const DenseQpResult& r = qp.Solve(p.H, p.g, p.A, p.b, p.C, p.l, p.u, p.lb, p.ub);
  INFO("status " << stork::qp::ToString(r.status) << " n " << p.H.rows() << " proximal "
                  << qp.uses_proximal() << " outer " << r.proximal_iterations << " changes "
                  << r.iterations);
  REQUIRE(r.status == Status::kOptimal);
  return ComputeKktResiduals(p.H, p.g, p.A, p.b, p.C, p.l, p.u, p.lb, p.ub, r);
}

}  // namespace

TEST_CASE("dense QP meets KKT conditions on 1000 random feasible problems", "[unit][qp]") {
  std::mt19937 rng(20240611);
  std::uniform_int_distribution<int> size(5, 150);
  std::uniform_real_distribution<double> ud(0.0, 1.0);
  double worst = 0.0;
  int proximal = 0;
  for (int trial = 0; trial < 1000; ++trial) {
    const int n = size(rng);
    Problem p;
    if (trial % 4 == 3) {
      p = RandomDegenerate(n, rng);
    } else {
      const int n_eq = static_cast<int>(ud(rng) * 0.3 * n);
      const int n_in = static_cast<int>(ud(rng) * 2.0 * n) + 1;
      const int psd_rank = trial % 10 == 5 ? std::max(1, n / 2) : 0;
      p = RandomFeasible(n, n_eq, n_in, trial % 2 == 0 || psd_rank > 0, psd_rank, rng);
    }
    DenseQp qp(n, static_cast<int>(p.A.rows()), static_cast<int>(p.C.rows()));
    INFO("trial " << trial);
    const KktResiduals k = SolveAndCheck(qp, p);
    if (qp.uses_proximal()) ++proximal;
    INFO("trial " << trial << " n " << n << " primal " << k.primal << " dual " << k.dual
                  << " sign " << k.dual_sign << " comp " << k.complementarity << " gap "
                  << k.gap);
    // Scaled by 1 + the magnitude of the terms (data here are O(1)-O(100)).
    REQUIRE(k.primal_scaled <= 1e-9);
    REQUIRE(k.dual_scaled <= 1e-9);
    REQUIRE(k.dual_sign <= 1e-9);
    REQUIRE(k.complementarity_scaled <= 1e-9);
    REQUIRE(k.gap_scaled <= 1e-9);
    worst = std::max(worst, k.MaxScaled());
  }
  WARN("worst scaled KKT residual " << worst << "; PSD problems via proximal iterations: "
                                    << proximal);
}

TEST_CASE("dense QP reports infeasible problems", "[unit][qp]") {
  std::mt19937 rng(7);
  for (int trial = 0; trial < 60; ++trial) {
    const int n = 5 + trial * 2;
    Problem p = RandomFeasible(n, n / 5, n, trial % 2 == 0, 0, rng);
    const VectorXd a = GaussianVec(n, rng);
    const int m = static_cast<int>(p.C.rows());
    switch (trial % 3) {
      case 0: {  // a'x >= 1 and 2a'x <= 1 hidden among the rows
        p.C.conservativeResize(m + 2, n);
        p.C.row(m) = a.transpose();
        p.C.row(m + 1) = 2.0 * a.transpose();
        p.l.conservativeResize(m + 2);
        p.u.conservativeResize(m + 2);
        p.l(m) = 1.0;
        p.u(m) = kInf;
        p.l(m + 1) = -kInf;
        p.u(m + 1) = 1.0;
        break;
      }
      case 1: {  // 0 <= x <= 1 and sum x = n + 1
        p.A.conservativeResize(p.A.rows() + 1, n);
        p.A.bottomRows(1).setOnes();
        p.b.conservativeResize(p.b.size() + 1);
        p.b(p.b.size() - 1) = n + 1.0;
        p.A.topRows(p.A.rows() - 1).setZero();
        p.b.head(p.b.size() - 1).setZero();
        p.lb = VectorXd::Zero(n);
        p.ub = VectorXd::Ones(n);
        p.C.setZero();
        p.l.setConstant(-1.0);
        p.u.setConstant(1.0);
        break;
      }
      default: {  // inconsistent dependent equalities
        p.A.conservativeResize(p.A.rows() + 2, n);
        p.A.row(p.A.rows() - 2) = a.transpose();
        p.A.row(p.A.rows() - 1) = -3.0 * a.transpose();
        p.b.conservativeResize(p.b.size() + 2);
        p.b(p.b.size() - 2) = 1.0;
        p.b(p.b.size() - 1) = 1.0;
        break;
      }
    }
    DenseQp qp(n, static_cast<int>(p.A.rows()), static_cast<int>(p.C.rows()));
    const DenseQpResult& r = qp.Solve(p.H, p.g, p.A, p.b, p.C, p.l, p.u, p.lb, p.ub);
    INFO("trial " << trial << " status " << stork::qp::ToString(r.status));
    REQUIRE(r.status == Status::kInfeasible);
  }
}

TEST_CASE("dense QP flags invalid input, non-convexity and the iteration limit", "[unit][qp]") {
  std::mt19937 rng(11);
  Problem p = RandomFeasible(10, 2, 15, true, 0, rng);
  DenseQp qp(10, 2, 15);
  SECTION("NaN in g") {
    p.g(3) = std::nan("");
    REQUIRE(qp.Solve(p.H, p.g, p.A, p.b, p.C, p.l, p.u, p.lb, p.ub).status ==
            Status::kInvalidInput);
  }
  SECTION("NaN in H") {
    p.H(2, 1) = std::nan("");
    REQUIRE(qp.Solve(p.H, p.g, p.A, p.b, p.C, p.l, p.u, p.lb, p.ub).status ==
            Status::kInvalidInput);
  }
  SECTION("wrong size") {
    const VectorXd g_short = p.g.head(9);
    REQUIRE(qp.Solve(p.H, g_short, p.A, p.b, p.C, p.l, p.u, p.lb, p.ub).status ==
            Status::kInvalidInput);
  }
  SECTION("l > u") {
    p.l(0) = p.u(0) + 1.0;
    if (!std::isfinite(p.l(0))) p.l(0) = 1.0, p.u(0) = 0.0;
    REQUIRE(qp.Solve(p.H, p.g, p.A, p.b, p.C, p.l, p.u, p.lb, p.ub).status ==
            Status::kInfeasible);
  }
  SECTION("indefinite H") {
    p.H(4, 4) = -1.0;
    p.H.row(4).head(4).setZero();
    p.H.col(4).head(4).setZero();
    REQUIRE(qp.Solve(p.H, p.g, p.A, p.b, p.C, p.l, p.u, p.lb, p.ub).status ==
            Status::kNotConvex);
  }
  SECTION("PSD H with proximal iterations off") {
    DenseQpSettings s;
    s.allow_proximal = false;
    DenseQp strict(10, 2, 15, s);
    const MatrixXd M = Gaussian(3, 10, rng);
    p.H = M.transpose() * M;
    REQUIRE(strict.Solve(p.H, p.g, p.A, p.b, p.C, p.l, p.u, p.lb, p.ub).status ==
            Status::kNotConvex);
  }
  SECTION("iteration limit") {
    DenseQpSettings s;
    s.max_iterations = 1;
    s.warm_start = false;
    DenseQp limited(10, 2, 15, s);
    p.g *= 100.0;  // many constraints become active
    const DenseQpResult& r = limited.Solve(p.H, p.g, p.A, p.b, p.C, p.l, p.u, p.lb, p.ub);
    REQUIRE(r.status == Status::kIterationLimit);
  }
}

TEST_CASE("dense QP warm start reproduces the cold solution", "[unit][qp]") {
  std::mt19937 rng(3);
  for (int trial = 0; trial < 50; ++trial) {
    const int n = 20 + trial;
    Problem p = RandomFeasible(n, 3, 2 * n, true, 0, rng);
    DenseQp warm(n, 3, 2 * n);
    DenseQpSettings cold_settings;
    cold_settings.warm_start = false;
    DenseQp cold(n, 3, 2 * n, cold_settings);
    REQUIRE(warm.SetHessian(p.H) == Status::kOptimal);
    REQUIRE(warm.SetConstraintMatrices(p.A, p.C) == Status::kOptimal);
    REQUIRE(cold.SetHessian(p.H) == Status::kOptimal);
    REQUIRE(cold.SetConstraintMatrices(p.A, p.C) == Status::kOptimal);
    const VectorXd dg = GaussianVec(n, rng);
    int warm_iterations = 0, cold_iterations = 0;
    for (int step = 0; step < 10; ++step) {
      const VectorXd g = p.g + 0.05 * step * dg;
      const DenseQpResult& rw = warm.Solve(g, p.b, p.l, p.u, p.lb, p.ub);
      REQUIRE(rw.status == Status::kOptimal);
      const DenseQpResult& rc = cold.Solve(g, p.b, p.l, p.u, p.lb, p.ub);
      REQUIRE(rc.status == Status::kOptimal);
      if (step > 0) {
        warm_iterations += rw.iterations;
        cold_iterations += rc.iterations;
      }
      REQUIRE((rw.x - rc.x).lpNorm<Eigen::Infinity>() <= 1e-9 * (1.0 + rc.x.norm()));
      REQUIRE(std::abs(rw.objective - rc.objective) <= 1e-9 * (1.0 + std::abs(rc.objective)));
    }
    REQUIRE(warm_iterations <= cold_iterations);
  }
}

TEST_CASE("dense QP solves without heap allocation", "[unit][qp]") {
  std::mt19937 rng(5);
  const int n = 60;
  Problem p = RandomFeasible(n, 5, 80, true, 0, rng);
  DenseQp qp(n, 5, 80);
  SECTION("constant H and constraint matrices") {
    REQUIRE(qp.SetHessian(p.H) == Status::kOptimal);
    REQUIRE(qp.SetConstraintMatrices(p.A, p.C) == Status::kOptimal);
    qp.Solve(p.g, p.b, p.l, p.u, p.lb, p.ub);
    stork::test::AllocationCounter counter;
    for (int i = 0; i < 5; ++i) {
      const VectorXd& g = p.g;  // no temporaries created in the loop
      REQUIRE(qp.Solve(g, p.b, p.l, p.u, p.lb, p.ub).status == Status::kOptimal);
      p.g(i) += 0.3;
    }
    REQUIRE(counter.count() == 0);
  }
  SECTION("H and matrices change every solve") {
    qp.Solve(p.H, p.g, p.A, p.b, p.C, p.l, p.u, p.lb, p.ub);
    stork::test::AllocationCounter counter;
    for (int i = 0; i < 5; ++i) {
      p.H(i, i) += 0.1;
      REQUIRE(qp.Solve(p.H, p.g, p.A, p.b, p.C, p.l, p.u, p.lb, p.ub).status ==
              Status::kOptimal);
    }
    REQUIRE(counter.count() == 0);
  }
  SECTION("positive semidefinite H (proximal iterations)") {
    const MatrixXd M = Gaussian(20, n, rng);
    p.H = M.transpose() * M;
    REQUIRE(qp.SetHessian(p.H) == Status::kOptimal);
    REQUIRE(qp.uses_proximal());
    REQUIRE(qp.SetConstraintMatrices(p.A, p.C) == Status::kOptimal);
    qp.Solve(p.g, p.b, p.l, p.u, p.lb, p.ub);
    stork::test::AllocationCounter counter;
    REQUIRE(qp.Solve(p.g, p.b, p.l, p.u, p.lb, p.ub).status == Status::kOptimal);
    REQUIRE(counter.count() == 0);
  }
}

TEST_CASE("dense QP matches a closed-form solution", "[unit][qp]") {
  // min 1/2 |x|^2 - x1 - x2  s.t. x1 + x2 <= 1, 0 <= x: x = (0.5, 0.5), y_ineq = 0.5.
  DenseQp qp(2, 0, 1);
  const MatrixXd H = MatrixXd::Identity(2, 2);
  const VectorXd g = -VectorXd::Ones(2);
  const MatrixXd C = MatrixXd::Ones(1, 2);
  const VectorXd l = VectorXd::Constant(1, -kInf), u = VectorXd::Ones(1);
  const DenseQpResult& r =
      qp.Solve(H, g, MatrixXd(0, 2), VectorXd(0), C, l, u, VectorXd::Zero(2),
               VectorXd::Constant(2, kInf));
  REQUIRE(r.status == Status::kOptimal);
  REQUIRE(std::abs(r.x(0) - 0.5) < 1e-14);
  REQUIRE(std::abs(r.x(1) - 0.5) < 1e-14);
  REQUIRE(std::abs(r.y_ineq(0) - 0.5) < 1e-14);
  REQUIRE(r.y_bound.norm() < 1e-14);
  REQUIRE(std::abs(r.objective - (0.25 - 1.0)) < 1e-14);
}
