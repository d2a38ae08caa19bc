// Hierarchical QP (eq. 62): strict priority on seeded random hierarchies, agreement with the
// level-by-level formulation with explicit equality constraints, infeasible levels, no allocation.

#include <catch2/catch.hpp>

#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "alloc_counter.h"
#include "qp/dense_qp.h"
#include "qp/hierarchical_qp.h"

namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;
using stork::qp::DenseQp;
using stork::qp::HierarchicalQp;
using stork::qp::HqpLevelSize;
using stork::qp::Status;

constexpr double kInf = std::numeric_limits<double>::infinity();

MatrixXd Gaussian(int rows, int cols, std::mt19937& rng) {
  std::normal_distribution<double> nd;
  MatrixXd m(rows, cols);
  for (int j = 0; j < cols; ++j)
    for (int i = 0; i < rows; ++i) m(i, j) = nd(rng);
  return m;
}

struct LevelData {
  MatrixXd A, C;
  VectorXd b, w, l, u;
};

// Levels with random tasks (some with more rows than the freedom left, so they conflict) and
// inequalities that a common point x_f satisfies (so every level is feasible).
std::vector<LevelData> RandomHierarchy(int n, int levels, std::mt19937& rng) {
  std::uniform_int_distribution<int> rows(1, std::max(2, n / 2));
  std::uniform_real_distribution<double> ud(0.0, 1.0);
  const VectorXd xf = Gaussian(n, 1, rng);
  std::vector<LevelData> h(levels);
  for (int i = 0; i < levels; ++i) {
    LevelData& d = h[i];
    const int m = i == levels - 1 ? n : rows(rng);  // the last level asks for everything
    d.A = Gaussian(m, n, rng);
    if (m >= 3 && ud(rng) < 0.3) d.A.row(m - 1) = d.A.row(0) - d.A.row(1);  // rank deficient
    d.b = Gaussian(m, 1, rng) * 2.0;
    d.w = VectorXd::Ones(m);
    for (int k = 0; k < m; ++k) d.w(k) = 0.5 + ud(rng);
    const int p = i == levels - 1 ? 0 : rows(rng);
    d.C = Gaussian(p, n, rng);
    const VectorXd cx = d.C * xf;
    d.l.resize(p);
    d.u.resize(p);
    for (int k = 0; k < p; ++k) {
      d.l(k) = ud(rng) < 0.3 ? -kInf : cx(k) - 0.5 - 2.0 * ud(rng);
      d.u(k) = ud(rng) < 0.3 ? kInf : cx(k) + 0.5 + 2.0 * ud(rng);
    }
  }
  return h;
}

HierarchicalQp MakeHqp(int n, const std::vector<LevelData>& h, int levels) {
  std::vector<HqpLevelSize> sizes;
  for (int i = 0; i < levels; ++i) {
    sizes.push_back({static_cast<int>(h[i].A.rows()), static_cast<int>(h[i].C.rows())});
  }
  HierarchicalQp hqp(n, sizes);
  for (int i = 0; i < levels; ++i) {
    REQUIRE(hqp.SetTask(i, h[i].A, h[i].b, h[i].w));
    REQUIRE(hqp.SetInequalities(i, h[i].C, h[i].l, h[i].u));
  }
  return hqp;
}

// Level-by-level reference in x: min 1/2|W(A_i x - b_i)|^2 + eps_i/2 |x - x_{i-1}|^2 subject to
// A_j x = A_j x_j (j < i) and every inequality of levels <= i, with the cascade's eps_i.
VectorXd ExplicitCascade(int n, const std::vector<LevelData>& h, const HierarchicalQp& hqp) {
  VectorXd x = VectorXd::Zero(n);
  MatrixXd Aeq(0, n);
  VectorXd beq(0);
  MatrixXd C(0, n);
  VectorXd l(0), u(0);
  for (std::size_t i = 0; i < h.size(); ++i) {
    const LevelData& d = h[i];
    const MatrixXd WA = d.w.asDiagonal() * d.A;
    const VectorXd Wb = d.w.asDiagonal() * d.b;
    const double eps = hqp.level_result(static_cast<int>(i)).regularisation;
    const MatrixXd H = WA.transpose() * WA + eps * MatrixXd::Identity(n, n);
    const VectorXd g = -WA.transpose() * Wb - eps * x;
    const int p0 = static_cast<int>(C.rows()), p = static_cast<int>(d.C.rows());
    C.conservativeResize(p0 + p, n);
    l.conservativeResize(p0 + p);
    u.conservativeResize(p0 + p);
    C.bottomRows(p) = d.C;
    l.tail(p) = d.l;
    u.tail(p) = d.u;
    stork::qp::DenseQpSettings settings;
    settings.pd_threshold = 1e-11;  // strictly convex through eps, as in the cascade
    settings.refinement_steps = 2;
    DenseQp qp(n, static_cast<int>(Aeq.rows()), static_cast<int>(C.rows()), settings);
    const auto& r = qp.Solve(H, g, Aeq, beq, C, l, u, VectorXd(0), VectorXd(0));
    REQUIRE(r.status == hqp.level_result(static_cast<int>(i)).status);
    if (r.status != Status::kOptimal) {  // skipped, as the cascade does
      C.conservativeResize(p0, n);
      l.conservativeResize(p0);
      u.conservativeResize(p0);
      continue;
    }
    x = r.x;
    const int e0 = static_cast<int>(Aeq.rows()), m = static_cast<int>(d.A.rows());
    Aeq.conservativeResize(e0 + m, n);
    beq.conservativeResize(e0 + m);
    Aeq.bottomRows(m) = d.A;
    beq.tail(m) = d.A * x;
  }
  return x;
}

double Residual(const LevelData& d, const VectorXd& x) {
  return (d.w.asDiagonal() * (d.A * x - d.b)).norm();
}

}  // namespace

TEST_CASE("HQP: lower levels never change a higher level's residual", "[unit][qp][hqp]") {
  std::mt19937 rng(424242);
  std::uniform_int_distribution<int> size(6, 30);
  std::uniform_int_distribution<int> nlev(2, 4);
  int total_levels = 0, optimal_levels = 0;
  for (int trial = 0; trial < 200; ++trial) {
    const int n = size(rng);
    const int levels = nlev(rng);
    const std::vector<LevelData> h = RandomHierarchy(n, levels, rng);
    HierarchicalQp full = MakeHqp(n, h, levels);
    full.Solve();
    const VectorXd x_full = full.x();
    for (int j = 0; j < levels; ++j) {
      ++total_levels;
      if (full.level_result(j).status == Status::kOptimal) ++optimal_levels;
      else REQUIRE(full.level_result(j).status == Status::kInfeasible);
    }
    for (int top = 1; top < levels; ++top) {
      HierarchicalQp truncated = MakeHqp(n, h, top);  // levels 0 .. top-1 only
      truncated.Solve();
      for (int j = 0; j < top; ++j) {
        // An infeasible level's task is not kept by the levels below it (by design).
        if (full.level_result(j).status != Status::kOptimal) continue;
        INFO("trial " << trial << " n " << n << " level " << j << " of " << top);
        const double r_trunc = Residual(h[j], truncated.x());
        const double r_full = Residual(h[j], x_full);
        REQUIRE(std::abs(r_full - r_trunc) <= 1e-9 * (1.0 + r_trunc));
        // The task values themselves are kept, not just the residual norm.
        REQUIRE((h[j].A * x_full - h[j].A * truncated.x()).lpNorm<Eigen::Infinity>() <=
                1e-9 * (1.0 + (h[j].A * truncated.x()).lpNorm<Eigen::Infinity>()));
        REQUIRE(std::abs(full.level_result(j).residual - r_full) <= 1e-12 * (1.0 + r_full));
      }
    }
    // Every inequality of every level holds at the final x.
    for (int j = 0; j < levels; ++j) {
      const VectorXd cx = h[j].C * x_full;
      for (int k = 0; k < cx.size(); ++k) {
        if (full.level_result(j).status != Status::kOptimal) continue;
        REQUIRE(cx(k) >= h[j].l(k) - 1e-9);
        REQUIRE(cx(k) <= h[j].u(k) + 1e-9);
      }
    }
  }
  WARN(optimal_levels << " of " << total_levels
                      << " random levels feasible (the rest are reported infeasible)");
  REQUIRE(optimal_levels >= 0.7 * total_levels);
}

TEST_CASE("HQP: null-space cascade agrees with explicit equality constraints", "[unit][qp][hqp]") {
  std::mt19937 rng(777);
  std::uniform_int_distribution<int> size(6, 30);
  std::uniform_int_distribution<int> nlev(2, 4);
  for (int trial = 0; trial < 200; ++trial) {
    const int n = size(rng);
    const int levels = nlev(rng);
    const std::vector<LevelData> h = RandomHierarchy(n, levels, rng);
    HierarchicalQp hqp = MakeHqp(n, h, levels);
    hqp.Solve();
    const VectorXd x_ref = ExplicitCascade(n, h, hqp);
    INFO("trial " << trial << " n " << n << " levels " << levels);
    for (int j = 0; j < levels; ++j) {
      const double r_ref = Residual(h[j], x_ref);
      REQUIRE(std::abs(hqp.level_result(j).residual - r_ref) <= 1e-8 * (1.0 + r_ref));
    }
    REQUIRE((hqp.x() - x_ref).lpNorm<Eigen::Infinity>() <= 1e-7 * (1.0 + x_ref.norm()));
  }
}

TEST_CASE("HQP: a small hierarchy with a known answer", "[unit][qp][hqp]") {
  // Level 0: x0 + x1 = 1. Level 1: x0 = 2 and x1 = 2 (conflicts: met in least squares within
  // x0 + x1 = 1, i.e. x = (0.5, 0.5) + t (1, -1) with t = 0). Level 2: x2 = 3 subject to x2 <= 1.
  HierarchicalQp hqp(3, {{1, 0}, {2, 0}, {1, 1}});
  REQUIRE(hqp.SetTask(0, (MatrixXd(1, 3) << 1, 1, 0).finished(), VectorXd::Ones(1)));
  REQUIRE(hqp.SetTask(1, (MatrixXd(2, 3) << 1, 0, 0, 0, 1, 0).finished(),
                      VectorXd::Constant(2, 2.0)));
  REQUIRE(hqp.SetTask(2, (MatrixXd(1, 3) << 0, 0, 1).finished(), VectorXd::Constant(1, 3.0)));
  REQUIRE(hqp.SetInequalities(2, (MatrixXd(1, 3) << 0, 0, 1).finished(),
                              VectorXd::Constant(1, -kInf), VectorXd::Ones(1)));
  REQUIRE(hqp.Solve() == Status::kOptimal);
  REQUIRE((hqp.x() - (VectorXd(3) << 0.5, 0.5, 1.0).finished()).norm() < 1e-8);
  REQUIRE(hqp.level_result(0).residual < 1e-9);  // Tikhonov bias, O(regularisation)
  REQUIRE(std::abs(hqp.level_result(1).residual - std::sqrt(2.0 * 1.5 * 1.5)) < 1e-8);
  REQUIRE(hqp.level_result(0).rank == 1);
  REQUIRE(hqp.level_result(1).rank == 1);
  REQUIRE(hqp.level_result(1).null_dim == 1);
}

TEST_CASE("HQP: a level with infeasible inequalities is reported and skipped", "[unit][qp][hqp]") {
  HierarchicalQp hqp(2, {{1, 1}, {1, 1}, {1, 0}});
  // Level 0: x0 = 1, x0 + x1 <= 3. Level 1: x1 >= 5 contradicts level 0's constraints.
  REQUIRE(hqp.SetTask(0, (MatrixXd(1, 2) << 1, 0).finished(), VectorXd::Ones(1)));
  REQUIRE(hqp.SetInequalities(0, (MatrixXd(1, 2) << 1, 1).finished(),
                              VectorXd::Constant(1, -kInf), VectorXd::Constant(1, 3.0)));
  REQUIRE(hqp.SetTask(1, (MatrixXd(1, 2) << 0, 1).finished(), VectorXd::Constant(1, 10.0)));
  REQUIRE(hqp.SetInequalities(1, (MatrixXd(1, 2) << 0, 1).finished(),
                              VectorXd::Constant(1, 5.0), VectorXd::Constant(1, kInf)));
  REQUIRE(hqp.SetTask(2, (MatrixXd(1, 2) << 0, 1).finished(), VectorXd::Constant(1, 1.5)));
  REQUIRE(hqp.Solve() == Status::kInfeasible);
  REQUIRE(hqp.level_result(0).status == Status::kOptimal);
  REQUIRE(hqp.level_result(1).status == Status::kInfeasible);
  REQUIRE(hqp.level_result(2).status == Status::kOptimal);
  REQUIRE(std::abs(hqp.x()(0) - 1.0) < 1e-9);
  REQUIRE(std::abs(hqp.x()(1) - 1.5) < 1e-8);  // level 2 still served, level 0 kept
}

TEST_CASE("HQP: Solve does not allocate", "[unit][qp][hqp]") {
  std::mt19937 rng(99);
  const int n = 28;
  const std::vector<LevelData> h = RandomHierarchy(n, 3, rng);
  HierarchicalQp hqp = MakeHqp(n, h, 3);
  REQUIRE(hqp.Solve() == Status::kOptimal);
  stork::test::AllocationCounter counter;
  for (int tick = 0; tick < 5; ++tick) {
    REQUIRE(hqp.SetTask(1, h[1].A, h[1].b, h[1].w));
    REQUIRE(hqp.SetInequalities(0, h[0].C, h[0].l, h[0].u));
    REQUIRE(hqp.Solve() == Status::kOptimal);
  }
  REQUIRE(counter.count() == 0);
}
