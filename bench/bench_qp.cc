// Benchmark of common/qp on the two consumers' problem shapes:
//  - the TP-MPC's condensed QP (paper eqs. 22-59): three-particle model, horizon N, 6N
//    accelerations, the leg-length limit (16) as 8 linear inequalities per step
//    (+-dx +-dy +-dz <= L), constant H, warm start over the closed-loop sequence of problems
//    after a push; Clp's QP barrier on the same problems as reference;
//  - a three-level WBC-shaped hierarchy (28 variables, 28 inequalities).
// Usage: bench_qp [--json FILE]

#include <ClpCholeskyBase.hpp>
#include <ClpInterior.hpp>
#include <CoinPackedMatrix.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include <Eigen/Dense>

#include "qp/dense_qp.h"
#include "qp/hierarchical_qp.h"

namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;
using Clock = std::chrono::steady_clock;

// CPU time of this thread [us]: insensitive to preemption on a shared machine.
double ThreadCpuUs() {
  timespec ts;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return ts.tv_sec * 1e6 + ts.tv_nsec * 1e-3;
}
constexpr double kInf = std::numeric_limits<double>::infinity();

double Percentile(std::vector<double> v, double q) {
  if (v.empty()) return std::nan("");
  std::sort(v.begin(), v.end());
  const std::size_t i = std::min(v.size() - 1, static_cast<std::size_t>(q * (v.size() - 1) + 0.5));
  return v[i];
}

// Three-particle model, paper section 2.1: x = [p_b, p_sw, v_b, v_sw] (12), u = [a_b, a_sw] (6).
struct TpModel {
  double m_b = 22.0, m_st = 11.5, m_sw = 11.5;
  double l_x = 0.0, l_y = 0.1, l_z = 0.1;
  double leg_length = 0.80;  // L_leg of (16), Manhattan metric [m]

  double m() const { return m_b + m_st + m_sw; }
  double m1() const { return 0.5 * (m_sw + m_st) + m_b; }
  double m2() const { return 0.5 * m_sw; }

  void Discrete(double dt, MatrixXd* A, MatrixXd* B) const {  // eq. (8)
    *A = MatrixXd::Identity(12, 12);
    A->block(0, 6, 6, 6) = dt * MatrixXd::Identity(6, 6);
    *B = MatrixXd::Zero(12, 6);
    B->topRows(6) = 0.5 * dt * dt * MatrixXd::Identity(6, 6);
    B->bottomRows(6) = dt * MatrixXd::Identity(6, 6);
  }
};

// The condensed TP-MPC QP (eqs. 22-59) for horizon N.
class TpMpcQp {
 public:
  TpMpcQp(const TpModel& model, int N, double dt) : model_(model), N_(N) {
    MatrixXd A, B;
    model.Discrete(dt, &A, &B);
    At_ = MatrixXd::Zero(12 * N, 12);  // eq. (23)
    Bt_ = MatrixXd::Zero(12 * N, 6 * N);
    MatrixXd Ak = MatrixXd::Identity(12, 12);
    std::vector<MatrixXd> AkB(N);
    for (int k = 0; k < N; ++k) {
      AkB[k] = Ak * B;
      Ak = A * Ak;
      At_.block(12 * k, 0, 12, 12) = Ak;
    }
    for (int k = 0; k < N; ++k)
      for (int j = 0; j <= k; ++j) Bt_.block(12 * k, 6 * j, 12, 6) = AkB[k - j];
    const double m = model.m();
    MatrixXd C = MatrixXd::Zero(3, 12), F = MatrixXd::Zero(3, 12), E = MatrixXd::Zero(6, 12),
             G = MatrixXd::Zero(6, 12), C1 = MatrixXd::Zero(3, 12);
    C.block(0, 0, 3, 3) = model.m1() / m * Eigen::Matrix3d::Identity();  // eq. (9)
    C.block(0, 3, 3, 3) = model.m2() / m * Eigen::Matrix3d::Identity();
    F.block(0, 6, 3, 3) = model.m1() / m * Eigen::Matrix3d::Identity();  // eq. (13)
    F.block(0, 9, 3, 3) = model.m2() / m * Eigen::Matrix3d::Identity();
    E.block(0, 3, 3, 3).setIdentity();  // eq. (14)
    E.block(3, 9, 3, 3).setIdentity();
    G.block(0, 0, 3, 3).setIdentity();  // eq. (15)
    G.block(3, 6, 3, 3).setIdentity();
    C1.block(0, 0, 3, 3).setIdentity();  // eq. (19): p_b - p_sw
    C1.block(0, 3, 3, 3) = -Eigen::Matrix3d::Identity();
    Ct_ = BlockDiag(C, N);
    Ft_ = BlockDiag(F, N);
    Et_ = BlockDiag(E, N);
    Gt_ = BlockDiag(G, N);
    // Weights (diagonal) Q, T, S, W, R of eq. (10).
    Qt_ = VectorXd::Constant(3 * N, 2000.0);
    Tt_ = VectorXd::Constant(3 * N, 20.0);
    VectorXd S(6), W(6), R(6);
    S << 50, 50, 50, 1, 1, 1;
    W << 10, 10, 100, 1, 1, 1;
    R << 0.01, 0.01, 0.01, 0.005, 0.005, 0.005;
    St_ = S.replicate(N, 1);
    Wt_ = W.replicate(N, 1);
    Rt_ = R.replicate(N, 1);
    // H, eqs. (46)-(54).
    const MatrixXd CB = Ct_ * Bt_, FB = Ft_ * Bt_, EB = Et_ * Bt_, GB = Gt_ * Bt_;
    H_ = 2.0 * (CB.transpose() * Qt_.asDiagonal() * CB + FB.transpose() * Tt_.asDiagonal() * FB +
                EB.transpose() * St_.asDiagonal() * EB + GB.transpose() * Wt_.asDiagonal() * GB);
    H_.diagonal() += 2.0 * Rt_;
    CB_ = CB;
    FB_ = FB;
    EB_ = EB;
    GB_ = GB;
    // Leg length (16) as 8 rows per step: s'(p_b - p_sw)_k <= L, s in {-1, 1}^3.
    Cin_ = MatrixXd::Zero(8 * N, 6 * N);
    Cx0_ = MatrixXd::Zero(8 * N, 12);
    for (int k = 0; k < N; ++k) {
      const MatrixXd D_k = C1 * Bt_.middleRows(12 * k, 12);
      const MatrixXd DA_k = C1 * At_.middleRows(12 * k, 12);
      for (int s = 0; s < 8; ++s) {
        const Eigen::RowVector3d sign((s & 1) ? -1 : 1, (s & 2) ? -1 : 1, (s & 4) ? -1 : 1);
        Cin_.row(8 * k + s) = sign * D_k;
        Cx0_.row(8 * k + s) = sign * DA_k;
      }
    }
    D_ = VectorXd::Zero(3);  // eq. (9) constant term for the stance foot at the origin
    D_ << (model.m_sw + model.m_st) * model.l_x, (model.m_sw - model.m_st) * model.l_y,
        -(model.m_sw + model.m_st) * model.l_z;
    D_ /= 2.0 * m;
  }

  static MatrixXd BlockDiag(const MatrixXd& M, int N) {
    MatrixXd out = MatrixXd::Zero(M.rows() * N, M.cols() * N);
    for (int k = 0; k < N; ++k) out.block(M.rows() * k, M.cols() * k, M.rows(), M.cols()) = M;
    return out;
  }

  int n() const { return 6 * N_; }
  Eigen::Vector3d Com(const VectorXd& x) const {  // eq. (9)
    const double m = model_.m();
    return (model_.m1() * x.head(3) + model_.m2() * x.segment(3, 3)) / m + D_;
  }
  int m() const { return 8 * N_; }
  const MatrixXd& H() const { return H_; }
  const MatrixXd& C() const { return Cin_; }

  // g (eqs. 55-59) and the upper bounds (49) for the state x0 and constant references.
  void Vectors(const VectorXd& x0, const Eigen::Vector3d& p_com_ref, const Eigen::VectorXd& sw_ref,
               const Eigen::VectorXd& b_ref, VectorXd* g, VectorXd* u) const {
    const VectorXd X0 = At_ * x0;
    const VectorXd e_com = Ct_ * X0 + D_.replicate(N_, 1) - p_com_ref.replicate(N_, 1);
    const VectorXd e_vel = Ft_ * X0;
    const VectorXd e_sw = Et_ * X0 - sw_ref.replicate(N_, 1);
    const VectorXd e_b = Gt_ * X0 - b_ref.replicate(N_, 1);
    *g = 2.0 * (CB_.transpose() * Qt_.cwiseProduct(e_com) + FB_.transpose() * Tt_.cwiseProduct(e_vel) +
                EB_.transpose() * St_.cwiseProduct(e_sw) + GB_.transpose() * Wt_.cwiseProduct(e_b));
    *u = VectorXd::Constant(8 * N_, model_.leg_length) - Cx0_ * x0;
  }

 private:
  TpModel model_;
  int N_;
  MatrixXd At_, Bt_, Ct_, Ft_, Et_, Gt_, H_, CB_, FB_, EB_, GB_, Cin_, Cx0_;
  VectorXd Qt_, Tt_, St_, Wt_, Rt_, D_;
};

// Clp's QP barrier (KKT factorisation) on each problem, timed for primalDual() only (model
// loading excluded). Its QP primal simplex was tried first: slower here and off by up to 1e-2 in
// the objective.
class ClpReference {
 public:
  ClpReference(const MatrixXd& H, const MatrixXd& C) : n_(static_cast<int>(H.rows())), m_(static_cast<int>(C.rows())) {
    std::vector<int> rows, cols;
    std::vector<double> vals;
    for (int j = 0; j < n_; ++j)
      for (int i = 0; i < m_; ++i)
        if (C(i, j) != 0.0) rows.push_back(i), cols.push_back(j), vals.push_back(C(i, j));
    C_ = CoinPackedMatrix(true, rows.data(), cols.data(), vals.data(),
                          static_cast<CoinBigIndex>(vals.size()));
    C_.setDimensions(m_, n_);
    start_.assign(n_ + 1, 0);
    for (int j = 0; j < n_; ++j) {
      for (int i = j; i < n_; ++i)
        if (H(i, j) != 0.0) index_.push_back(i), element_.push_back(H(i, j));
      start_[j + 1] = static_cast<CoinBigIndex>(index_.size());
    }
  }

  bool Solve(const VectorXd& g, const VectorXd& u, VectorXd* x, double* us) {
    ClpInterior model;
    model.setLogLevel(0);
    std::vector<double> collb(n_, -COIN_DBL_MAX), colub(n_, COIN_DBL_MAX), rowlb(m_, -COIN_DBL_MAX);
    model.loadProblem(C_, collb.data(), colub.data(), g.data(), rowlb.data(), u.data());
    model.loadQuadraticObjective(n_, start_.data(), index_.data(), element_.data());
    ClpCholeskyBase* cholesky = new ClpCholeskyBase();  // owned by the model
    cholesky->setKKT(true);
    model.setCholesky(cholesky);
    const auto t0 = Clock::now();
    model.primalDual();
    *us = std::chrono::duration<double, std::micro>(Clock::now() - t0).count();
    *x = Eigen::Map<const VectorXd>(model.primalColumnSolution(), n_);
    return model.status() == 0;
  }

 private:
  int n_, m_;
  CoinPackedMatrix C_;
  std::vector<CoinBigIndex> start_;
  std::vector<int> index_;
  std::vector<double> element_;
};

struct MpcRun {
  std::vector<double> us, cpu_us, ref_us, us_at_ref;
  int max_iterations = 0;
  double mean_active = 0.0;
  int max_active = 0;
  int ticks_with_active = 0;
  int non_optimal = 0;
  double max_ref_rel_diff = 0.0;
  int ref_failures = 0;
};

// Closed loop after a push: each 1 ms tick solves the QP for the current state, applies u_0 for
// 1 ms to the three-particle model, and warm-starts the next solve.
MpcRun RunMpc(int N, double dt, int ticks, bool with_reference) {
  TpModel model;
  TpMpcQp mpc(model, N, dt);
  stork::qp::DenseQp qp(mpc.n(), 0, mpc.m());
  if (qp.SetHessian(mpc.H()) != stork::qp::Status::kOptimal) std::abort();
  qp.SetConstraintMatrices(MatrixXd(0, mpc.n()), mpc.C());
  ClpReference* ref = with_reference ? new ClpReference(mpc.H(), mpc.C()) : nullptr;
  MatrixXd A1, B1;
  model.Discrete(0.001, &A1, &B1);
  // Standing on the stance foot at the origin: torso above it, swing foot beside and lifted.
  VectorXd x(12);
  x << 0.0, -0.1, 0.78, 0.0, -0.2, 0.1, 0.8, 0.5, 0.0, 0.0, 0.0, 0.0;  // push: v_b = (0.8, 0.5, 0)
  // The references are the standing posture (the CoM it has, at rest): before the push no
  // constraint is active; the push makes the leg-length limit active for a while.
  const Eigen::Vector3d p_com_ref = mpc.Com(x);
  VectorXd sw_ref(6), b_ref(6);
  sw_ref << 0.0, -0.2, 0.1, 0.0, 0.0, 0.0;
  b_ref << 0.0, -0.1, 0.78, 0.0, 0.0, 0.0;
  VectorXd g, u, x_ref;
  const VectorXd empty(0);
  const VectorXd l = VectorXd::Constant(mpc.m(), -kInf);
  MpcRun run;
  for (int t = 0; t < ticks; ++t) {
    mpc.Vectors(x, p_com_ref, sw_ref, b_ref, &g, &u);
    const double c0 = ThreadCpuUs();
    const auto t0 = Clock::now();
    const stork::qp::DenseQpResult& r = qp.Solve(g, empty, l, u, empty, empty);
    const auto t1 = Clock::now();
    run.cpu_us.push_back(ThreadCpuUs() - c0);
    run.us.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
    run.max_iterations = std::max(run.max_iterations, r.iterations);
    if (r.status != stork::qp::Status::kOptimal) ++run.non_optimal;
    run.mean_active += r.active_count;
    run.max_active = std::max(run.max_active, r.active_count);
    if (r.active_count > 0) ++run.ticks_with_active;
    if (ref && t % 10 == 0) {  // every 10th problem of the sequence (Clp is slow)
      double ref_us = 0.0;
      const bool ok = ref->Solve(g, u, &x_ref, &ref_us);
      run.ref_us.push_back(ref_us);
      run.us_at_ref.push_back(run.us.back());
      if (!ok) {
        ++run.ref_failures;
      } else {
        const double f_ref = 0.5 * x_ref.dot(mpc.H() * x_ref) + g.dot(x_ref);
        run.max_ref_rel_diff = std::max(
            run.max_ref_rel_diff, std::abs(f_ref - r.objective) / (1.0 + std::abs(r.objective)));
      }
    }
    x = A1 * x + B1 * r.x.head(6);
  }
  run.mean_active /= ticks;
  delete ref;
  return run;
}

// A WBC-shaped hierarchy (paper Table 1): x = [qdd (16), w_stance (6), w_swing (6)].
// Level 1: floating-base dynamics (6) s.t. joint torque limits (10). Level 2: linear momentum
// and torso posture (6) s.t. friction pyramid, unilaterality and CoP of both feet (2 x 9).
// Level 3: swing-foot motion (6), wrench regularisation (12).
struct WbcProblem {
  MatrixXd M, J, Ag;
  VectorXd h;
};

double RunHqp(int ticks, std::vector<double>* us, std::vector<double>* cpu_us, int* non_optimal,
              int* proximal_levels) {
  std::mt19937 rng(2024);
  std::normal_distribution<double> nd;
  const int nv = 16, nx = 28;
  auto gauss = [&](int r, int c) {
    MatrixXd m(r, c);
    for (int j = 0; j < c; ++j)
      for (int i = 0; i < r; ++i) m(i, j) = nd(rng);
    return m;
  };
  const MatrixXd L = gauss(nv, nv);
  WbcProblem p;
  p.M = L * L.transpose() / nv + MatrixXd::Identity(nv, nv);
  p.J = gauss(12, nv);
  p.Ag = gauss(3, nv);
  p.h = gauss(nv, 1) * 10.0;
  p.h(2) += 45.0 * 9.81;
  stork::qp::HierarchicalQp hqp(nx, {{6, 10}, {6, 18}, {18, 0}});
  MatrixXd A1(6, nx), C1(10, nx), A2(6, nx), C2(18, nx), A3(18, nx);
  VectorXd b1(6), l1(10), u1(10), b2(6), l2(18), u2(18), b3(18);
  const double mu = 0.7, half_x = 0.1, half_y = 0.05, tau_max = 80.0;
  C2.setZero();
  for (int foot = 0; foot < 2; ++foot) {
    const int c = nv + 6 * foot, r = 9 * foot;  // wrench [f; tau] of this foot
    C2(r + 0, c + 0) = 1, C2(r + 0, c + 2) = -mu;  // fx <= mu fz
    C2(r + 1, c + 0) = -1, C2(r + 1, c + 2) = -mu;
    C2(r + 2, c + 1) = 1, C2(r + 2, c + 2) = -mu;
    C2(r + 3, c + 1) = -1, C2(r + 3, c + 2) = -mu;
    C2(r + 4, c + 2) = -1;                          // fz >= 0
    C2(r + 5, c + 3) = 1, C2(r + 5, c + 2) = -half_y;  // CoP in the sole
    C2(r + 6, c + 3) = -1, C2(r + 6, c + 2) = -half_y;
    C2(r + 7, c + 4) = 1, C2(r + 7, c + 2) = -half_x;
    C2(r + 8, c + 4) = -1, C2(r + 8, c + 2) = -half_x;
  }
  l2.setConstant(-kInf);
  u2.setZero();
  double worst = 0.0;
  for (int t = 0; t < ticks; ++t) {
    const double phase = 0.002 * t;
    A1 << p.M.topRows(6), -p.J.transpose().topRows(6);  // eq. (65)
    b1 = -p.h.head(6);
    C1 << p.M.bottomRows(10), -p.J.transpose().bottomRows(10);  // tau = S_j (M qdd + h - J'w)
    l1 = VectorXd::Constant(10, -tau_max) - p.h.tail(10);
    u1 = VectorXd::Constant(10, tau_max) - p.h.tail(10);
    A2.setZero();
    A2.topLeftCorner(3, nv) = p.Ag;
    A2.block(3, 3, 3, 3).setIdentity();
    b2 << 5.0 * std::sin(phase), 3.0, 0.0, 0.5, -0.2 * std::cos(phase), 0.0;
    A3.setZero();
    A3.topLeftCorner(6, nv) = p.J.bottomRows(6);  // swing foot
    A3.block(6, nv, 12, 12).setIdentity();        // wrench regularisation
    b3.setZero();
    b3(8) = 45.0 * 9.81;  // stance foot carries the weight
    hqp.SetTask(0, A1, b1);
    hqp.SetInequalities(0, C1, l1, u1);
    hqp.SetTask(1, A2, b2);
    hqp.SetInequalities(1, C2, l2, u2);
    VectorXd w3 = VectorXd::Ones(18);
    w3.tail(12).setConstant(1e-2);
    hqp.SetTask(2, A3, b3, w3);
    const double c0 = ThreadCpuUs();
    const auto t0 = Clock::now();
    const stork::qp::Status s = hqp.Solve();
    const auto t1 = Clock::now();
    cpu_us->push_back(ThreadCpuUs() - c0);
    if (s != stork::qp::Status::kOptimal) ++*non_optimal;
    for (int lv = 0; lv < hqp.num_levels(); ++lv) {
      if (hqp.level_result(lv).proximal_iterations > 1) ++*proximal_levels;
    }
    const double us_t = std::chrono::duration<double, std::micro>(t1 - t0).count();
    us->push_back(us_t);
    worst = std::max(worst, us_t);
    p.h(6 + t % 10) += 0.01 * std::sin(0.01 * t);  // the state moves a little every tick
  }
  return worst;
}

}  // namespace

int main(int argc, char** argv) {
  std::string json;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--json") == 0 && i + 1 < argc) json = argv[++i];
  }
  const double dt = 0.02;
  const int ticks = 2000;
  const MpcRun r20 = RunMpc(20, dt, ticks, true);
  const MpcRun r10 = RunMpc(10, dt, ticks, false);
  const MpcRun r40 = RunMpc(40, dt, ticks, false);
  std::vector<double> hqp_us, hqp_cpu_us;
  int hqp_non_optimal = 0, hqp_proximal = 0;
  const double hqp_max = RunHqp(2000, &hqp_us, &hqp_cpu_us, &hqp_non_optimal, &hqp_proximal);

  const double p50 = Percentile(r20.us, 0.5);
  const double mx = *std::max_element(r20.us.begin(), r20.us.end());
  const double ref_p50 = Percentile(r20.ref_us, 0.5);
  std::printf("TP-MPC QP, N = 20 (120 variables, 160 inequalities), dt = %.3f s, %d ticks after a push\n",
              dt, ticks);
  std::printf("  dense QP:  p50 %.2f us  p99 %.2f us  max %.2f us  (non-optimal %d)\n", p50,
              Percentile(r20.us, 0.99), mx, r20.non_optimal);
  std::printf("  thread CPU time: p50 %.2f us  max %.2f us\n", Percentile(r20.cpu_us, 0.5),
              *std::max_element(r20.cpu_us.begin(), r20.cpu_us.end()));
  std::printf("  active constraints: mean %.2f, max %d, ticks with any active %d; max changes per solve %d\n",
              r20.mean_active, r20.max_active, r20.ticks_with_active, r20.max_iterations);
  std::printf("  Clp barrier on every 10th problem (%zu): p50 %.2f us vs ours %.2f us on the same problems (%.1fx); failures %d, max rel. objective diff %.2e\n",
              r20.ref_us.size(), ref_p50, Percentile(r20.us_at_ref, 0.5),
              ref_p50 / Percentile(r20.us_at_ref, 0.5), r20.ref_failures, r20.max_ref_rel_diff);
  std::printf("  horizon scaling p50: N=10 %.2f us  N=20 %.2f us  N=40 %.2f us (max %.1f / %.1f / %.1f)\n",
              Percentile(r10.us, 0.5), p50, Percentile(r40.us, 0.5),
              *std::max_element(r10.us.begin(), r10.us.end()), mx,
              *std::max_element(r40.us.begin(), r40.us.end()));
  std::printf("WBC-shaped HQP (28 variables, 3 levels, 28 inequalities): p50 %.2f us  max %.2f us  (non-optimal %d)\n",
              Percentile(hqp_us, 0.5), hqp_max, hqp_non_optimal);
  std::printf("  thread CPU time: p50 %.2f us  max %.2f us\n", Percentile(hqp_cpu_us, 0.5),
              *std::max_element(hqp_cpu_us.begin(), hqp_cpu_us.end()));
  std::printf("  level solves on the proximal (semidefinite) path: %d of %d\n", hqp_proximal,
              3 * static_cast<int>(hqp_us.size()));
  if (!json.empty()) {
    FILE* f = std::fopen(json.c_str(), "w");
    if (!f) return 1;
    std::fprintf(f,
                 "{\"qp_mpc_us_p50\": %.3f, \"qp_mpc_us_max\": %.3f, \"qp_ref_mpc_us_p50\": %.3f, "
                 "\"qp_mpc_n10_us_p50\": %.3f, \"qp_mpc_n20_us_p50\": %.3f, "
                 "\"qp_mpc_n40_us_p50\": %.3f, \"hqp_wbc_us_p50\": %.3f, "
                 "\"qp_mpc_cpu_us_p50\": %.3f, \"qp_mpc_cpu_us_max\": %.3f, "
                 "\"hqp_wbc_cpu_us_p50\": %.3f}\n",
                 p50, mx, ref_p50, Percentile(r10.us, 0.5), p50, Percentile(r40.us, 0.5),
                 Percentile(hqp_us, 0.5), Percentile(r20.cpu_us, 0.5),
                 *std::max_element(r20.cpu_us.begin(), r20.cpu_us.end()),
                 Percentile(hqp_cpu_us, 0.5));
    std::fclose(f);
  }
  return 0;
}
