// TP-MPC (services/planner/tpmpc.h): the condensed QP against the paper's model and cost written
// out independently here, the leg-length rows, closed-loop recovery on the three-particle plant,
// fallbacks and allocation-free planning.

#include <cmath>
#include <fstream>
#include <string>
#include <limits>
#include <random>
#include <vector>

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <catch2/catch.hpp>

#include "alloc_counter.h"
#include "config/config.h"
#include "dynamics/dynamics.h"
#include "hold_reference.h"
#include "model/model.h"
#include "particle_state.h"
#include "stand_reference.h"
#include "planner_config.h"
#include "swing_planner.h"
#include "tpmpc.h"
#include "wbc_config.h"

using Eigen::MatrixXd;
using Eigen::Vector3d;
using Eigen::VectorXd;
using stork::Foot;
using stork::planner::HoldReference;
using stork::planner::HoldReferenceParams;
using stork::planner::ParticleState;
using stork::planner::StancePhase;
using stork::planner::SwingPlanResult;
using stork::planner::TpmpcParams;
using stork::planner::TpmpcPlanner;
using stork::planner::TpmpcReference;
using stork::planner::Vector12d;
using stork::qp::Status;

namespace {

// ---- The paper's model, written out here without the planner's matrices --------------------

struct Masses {
  double m_b, m_st, m_sw;
  double m() const { return m_b + m_st + m_sw; }
};

Masses MassesOf(const TpmpcParams& p) { return {p.torso_mass, p.stance_leg_mass, p.swing_leg_mass}; }

double Side(const TpmpcParams& p) { return p.stance == Foot::kLeft ? 1.0 : -1.0; }

// Hip positions for a torso CoM at p_b: (4)-(5), mirrored for a right stance.
Vector3d StanceHip(const TpmpcParams& p, const Vector3d& p_b) {
  const Vector3d& l = p.hip_offset;
  return p_b + Vector3d(l.x(), Side(p) * l.y(), -l.z());
}
Vector3d SwingHip(const TpmpcParams& p, const Vector3d& p_b) {
  const Vector3d& l = p.hip_offset;
  return p_b + Vector3d(l.x(), -Side(p) * l.y(), -l.z());
}

// CoM (4)-(7): each leg's mass at the midpoint of its hip and its foot.
Vector3d ParticleCom(const TpmpcParams& p, const Vector3d& p_b, const Vector3d& p_sw,
                     const Vector3d& p_st) {
  const Masses m = MassesOf(p);
  const Vector3d p_m_st = 0.5 * (StanceHip(p, p_b) + p_st);
  const Vector3d p_m_sw = 0.5 * (SwingHip(p, p_b) + p_sw);
  return (m.m_b * p_b + m.m_st * p_m_st + m.m_sw * p_m_sw) / m.m();
}

// Time derivative of (6) with the stance foot fixed.
Vector3d ParticleComVelocity(const TpmpcParams& p, const Vector3d& v_b, const Vector3d& v_sw) {
  const Masses m = MassesOf(p);
  return (m.m_b * v_b + 0.5 * m.m_st * v_b + 0.5 * m.m_sw * (v_b + v_sw)) / m.m();
}

// One step of (8): exact for a constant acceleration over dt.
Vector12d Step(const Vector12d& x, const Eigen::Matrix<double, 6, 1>& u, double dt) {
  Vector12d next;
  next.head<6>() = x.head<6>() + dt * x.tail<6>() + 0.5 * dt * dt * u;
  next.tail<6>() = x.tail<6>() + dt * u;
  return next;
}

double WeightedSquare(const Vector3d& e, const Vector3d& w) { return e.dot(w.cwiseProduct(e)); }

// The cost (10) of inputs U from x_0, by rolling out (8).
double PaperCost(const TpmpcParams& p, const ParticleState& s, const TpmpcReference& ref,
                 const VectorXd& U) {
  const auto& w = p.weights;
  Vector12d x = s.x();
  double J = 0.0;
  for (int k = 1; k <= p.horizon; ++k) {
    const Eigen::Matrix<double, 6, 1> u = U.segment<6>(6 * (k - 1));
    x = Step(x, u, p.dt);
    const Vector3d p_b = x.segment<3>(0), p_sw = x.segment<3>(3), v_b = x.segment<3>(6),
                   v_sw = x.segment<3>(9);
    const Vector3d com = ParticleCom(p, p_b, p_sw, s.p_st) + ref.com_offset;
    J += WeightedSquare(com - ref.p_com, w.Q);
    J += WeightedSquare(ParticleComVelocity(p, v_b, v_sw), w.T);
    J += WeightedSquare(p_sw - ref.p_sw, w.S_position) + WeightedSquare(v_sw - ref.v_sw, w.S_velocity);
    J += WeightedSquare(p_b - ref.p_b, w.W_position) + WeightedSquare(v_b - ref.v_b, w.W_velocity);
    J += WeightedSquare(u.head<3>(), w.R_torso) + WeightedSquare(u.tail<3>(), w.R_swing);
  }
  return J;
}

Vector3d RandomVector(std::mt19937& rng, double scale) {
  std::uniform_real_distribution<double> d(-scale, scale);
  return Vector3d(d(rng), d(rng), d(rng));
}

// A one-foot hold: stance foot frame at the left hip's side, swing foot 0.1 m up, the CoM target
// above the sole centre at 0.6 m and the torso where the model's CoM is on target.
struct Scenario {
  ParticleState x;
  TpmpcReference ref;
};

Scenario NominalHold(const TpmpcParams& p) {
  Scenario s;
  const double side = Side(p);
  s.x.p_st = Vector3d(0.0, side * 0.1, 0.05);
  s.x.p_sw = Vector3d(0.0, -side * 0.1, 0.15);
  s.ref.p_com = s.x.p_st + Vector3d(0.02, 0.0, -0.05 + 0.60);
  s.ref.p_sw = s.x.p_sw;
  // Solve (4)-(7) for p_b: the CoM is affine in p_b with slope (m_b + m_st/2 + m_sw/2)/m.
  const Masses m = MassesOf(p);
  const double slope = (m.m_b + 0.5 * m.m_st + 0.5 * m.m_sw) / m.m();
  const Vector3d com_at_zero = ParticleCom(p, Vector3d::Zero(), s.x.p_sw, s.x.p_st);
  s.ref.p_b = (s.ref.p_com - com_at_zero) / slope;
  s.x.p_b = s.ref.p_b;
  return s;
}

double LegManhattan(const TpmpcParams& p, const Vector3d& p_b, const Vector3d& p_sw) {
  return (SwingHip(p, p_b) - p_sw).lpNorm<1>();
}

// Closed loop: the three-particle model as the plant at 1 kHz, u_0 applied each tick.
struct LoopLog {
  std::vector<Vector3d> com, p_sw, p_b;
  std::vector<Vector3d> first_swing_acceleration;
  double max_leg = 0.0;
  int failures = 0;
};

LoopLog RunClosedLoop(const TpmpcParams& p, const Scenario& s0, const Vector3d& hit_velocity,
                      double duration) {
  TpmpcPlanner planner(p);
  Scenario s = s0;
  s.x.v_b += hit_velocity;  // the hit: an instantaneous torso velocity change
  constexpr double kPlantDt = 0.001;
  LoopLog log;
  const int ticks = static_cast<int>(std::lround(duration / kPlantDt));
  for (int i = 0; i < ticks; ++i) {
    const SwingPlanResult& plan = planner.Plan(s.x, s.ref);
    if (plan.status != Status::kOptimal) ++log.failures;
    const Eigen::Matrix<double, 6, 1> u0 = planner.U().head<6>();
    log.first_swing_acceleration.push_back(u0.tail<3>());
    for (int k = 0; k < p.horizon; ++k) {
      log.max_leg = std::max(log.max_leg, LegManhattan(p, plan.torso_position.col(k),
                                                       plan.swing_position.col(k)));
    }
    const Vector12d next = Step(s.x.x(), u0, kPlantDt);
    s.x.p_b = next.segment<3>(0);
    s.x.p_sw = next.segment<3>(3);
    s.x.v_b = next.segment<3>(6);
    s.x.v_sw = next.segment<3>(9);
    log.com.push_back(ParticleCom(p, s.x.p_b, s.x.p_sw, s.x.p_st));
    log.p_sw.push_back(s.x.p_sw);
    log.p_b.push_back(s.x.p_b);
  }
  return log;
}

}  // namespace

TEST_CASE("TP-MPC: the model matrices are those of (8), (9), (13)", "[unit]") {
  TpmpcParams p;
  for (Foot stance : {Foot::kLeft, Foot::kRight}) {
    p.stance = stance;
    TpmpcPlanner planner(p);
    std::mt19937 rng(7);
    for (int trial = 0; trial < 20; ++trial) {
      ParticleState s;
      s.p_b = RandomVector(rng, 1.0);
      s.p_sw = RandomVector(rng, 1.0);
      s.v_b = RandomVector(rng, 1.0);
      s.v_sw = RandomVector(rng, 1.0);
      s.p_st = RandomVector(rng, 1.0);
      Eigen::Matrix<double, 6, 1> u;
      u << RandomVector(rng, 5.0), RandomVector(rng, 5.0);
      const Vector12d x = s.x();
      CHECK((planner.A() * x + planner.B() * u - Step(x, u, p.dt)).norm() < 1e-12);
      const Vector3d com = planner.C() * x + planner.D(s.p_st);
      CHECK((com - ParticleCom(p, s.p_b, s.p_sw, s.p_st)).norm() < 1e-12);
      CHECK((planner.F() * x - ParticleComVelocity(p, s.v_b, s.v_sw)).norm() < 1e-12);
    }
  }
}

TEST_CASE("TP-MPC: condensed prediction A~ x0 + B~ U equals the rollout of (8)", "[unit]") {
  TpmpcParams p;
  p.horizon = 15;
  p.dt = 0.013;
  TpmpcPlanner planner(p);
  std::mt19937 rng(11);
  for (int trial = 0; trial < 10; ++trial) {
    Vector12d x0;
    x0 << RandomVector(rng, 1.0), RandomVector(rng, 1.0), RandomVector(rng, 1.0),
        RandomVector(rng, 1.0);
    VectorXd U(6 * p.horizon);
    for (int k = 0; k < 2 * p.horizon; ++k) U.segment<3>(3 * k) = RandomVector(rng, 10.0);
    const VectorXd X = planner.A_tilde() * x0 + planner.B_tilde() * U;
    Vector12d x = x0;
    for (int k = 0; k < p.horizon; ++k) {
      x = Step(x, U.segment<6>(6 * k), p.dt);
      CHECK((X.segment<12>(12 * k) - x).norm() < 1e-10);
    }
  }
}

TEST_CASE("TP-MPC: condensed cost 1/2 U'HU + g'U + c equals the cost (10) of the rollout",
          "[unit]") {
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> weight(0.1, 100.0);
  for (Foot stance : {Foot::kLeft, Foot::kRight}) {
    for (bool random_weights : {false, true}) {
      TpmpcParams p;
      p.stance = stance;
      p.horizon = 12;
      p.stance_leg_mass = 10.0;  // unequal legs exercise the l_y term of D
      if (random_weights) {
        auto& w = p.weights;
        for (Vector3d* v : {&w.Q, &w.T, &w.S_position, &w.S_velocity, &w.W_position,
                            &w.W_velocity, &w.R_torso, &w.R_swing}) {
          *v = Vector3d(weight(rng), weight(rng), weight(rng));
        }
      }
      TpmpcPlanner planner(p);
      const int nu = planner.num_variables();
      VectorXd g(nu), ub(planner.num_constraints());
      for (int trial = 0; trial < 10; ++trial) {
        ParticleState s;
        s.p_b = RandomVector(rng, 1.0);
        s.p_sw = RandomVector(rng, 1.0);
        s.v_b = RandomVector(rng, 1.0);
        s.v_sw = RandomVector(rng, 1.0);
        s.p_st = RandomVector(rng, 1.0);
        TpmpcReference ref;
        ref.p_com = RandomVector(rng, 1.0);
        ref.p_sw = RandomVector(rng, 1.0);
        ref.v_sw = RandomVector(rng, 0.5);
        ref.p_b = RandomVector(rng, 1.0);
        ref.v_b = RandomVector(rng, 0.5);
        ref.com_offset = RandomVector(rng, 0.02);
        planner.BuildLinearTerms(s, ref, g, ub);
        const double c = planner.CostConstant(s, ref);
        VectorXd U(nu);
        for (int k = 0; k < nu / 3; ++k) U.segment<3>(3 * k) = RandomVector(rng, 10.0);
        const double condensed = 0.5 * U.dot(planner.H() * U) + g.dot(U) + c;
        const double paper = PaperCost(p, s, ref, U);
        CHECK(std::abs(condensed - paper) <= 1e-9 * (1.0 + std::abs(paper)));
        // The U-dependent part alone (independent of c).
        const double paper0 = PaperCost(p, s, ref, VectorXd::Zero(nu));
        CHECK(std::abs((condensed - c) - (paper - paper0)) <= 1e-9 * (1.0 + std::abs(paper)));
      }
    }
  }
}

TEST_CASE("TP-MPC: leg-length rows are |hip - p_sw|_1 <= L at every step", "[unit]") {
  TpmpcParams p;
  p.horizon = 10;
  for (Foot stance : {Foot::kLeft, Foot::kRight}) {
    p.stance = stance;
    TpmpcPlanner planner(p);
    std::mt19937 rng(3);
    VectorXd g(planner.num_variables()), ub(planner.num_constraints());
    for (int trial = 0; trial < 20; ++trial) {
      const Scenario nominal = NominalHold(p);
      ParticleState s = nominal.x;
      s.v_b = RandomVector(rng, 0.5);
      s.v_sw = RandomVector(rng, 0.5);
      VectorXd U(planner.num_variables());
      for (int k = 0; k < 2 * p.horizon; ++k) U.segment<3>(3 * k) = RandomVector(rng, 20.0);
      planner.BuildLinearTerms(s, nominal.ref, g, ub);
      const VectorXd slack = ub - planner.A_qp() * U;  // >= 0 <=> the row holds
      Vector12d x = s.x();
      for (int k = 0; k < p.horizon; ++k) {
        x = Step(x, U.segment<6>(6 * k), p.dt);
        // The tightest of the eight rows is exactly L - |d|_1.
        const double margin = p.leg_length_max - LegManhattan(p, x.segment<3>(0), x.segment<3>(3));
        CHECK(std::abs(slack.segment<8>(8 * k).minCoeff() - margin) < 1e-9);
      }
    }
  }
}

TEST_CASE("TP-MPC: with a turned torso the hips turn with it (leg rows and D)", "[unit]") {
  // The hip offsets are fixed in the torso frame: hip = p_b + R_WT h. A random torso rotation must
  // give leg rows whose tightest one is L - |p_b + R h_sw - p_sw|_1 at every step, and
  // D = (m_st (p_st + R h_st) + m_sw R h_sw) / 2m.
  TpmpcParams p;
  p.horizon = 8;
  std::mt19937 rng(11);
  for (Foot stance : {Foot::kLeft, Foot::kRight}) {
    p.stance = stance;
    TpmpcPlanner planner(p);
    VectorXd g(planner.num_variables()), ub(planner.num_constraints());
    const double side = Side(p);
    const Vector3d h_sw(p.hip_offset.x(), -side * p.hip_offset.y(), -p.hip_offset.z());
    const Vector3d h_st(p.hip_offset.x(), side * p.hip_offset.y(), -p.hip_offset.z());
    const Masses m = MassesOf(p);
    for (int trial = 0; trial < 20; ++trial) {
      const Scenario nominal = NominalHold(p);
      ParticleState s = nominal.x;
      const Vector3d axis = RandomVector(rng, 1.0).normalized();
      s.hip_rotation = Eigen::AngleAxisd(0.4 * (trial + 1) / 20.0, axis).toRotationMatrix();
      s.v_sw = RandomVector(rng, 0.5);
      VectorXd U(planner.num_variables());
      for (int k = 0; k < 2 * p.horizon; ++k) U.segment<3>(3 * k) = RandomVector(rng, 20.0);
      planner.BuildLinearTerms(s, nominal.ref, g, ub);
      const VectorXd slack = ub - planner.A_qp() * U;
      Vector12d x = s.x();
      for (int k = 0; k < p.horizon; ++k) {
        x = Step(x, U.segment<6>(6 * k), p.dt);
        const Vector3d d = x.segment<3>(0) + s.hip_rotation * h_sw - x.segment<3>(3);
        CHECK(std::abs(slack.segment<8>(8 * k).minCoeff() - (p.leg_length_max - d.lpNorm<1>())) <
              1e-9);
      }
      const Vector3d D_expected =
          (m.m_st * (s.p_st + s.hip_rotation * h_st) + m.m_sw * (s.hip_rotation * h_sw)) / (2.0 * m.m());
      CHECK((planner.D(s) - D_expected).norm() < 1e-12);
      // Identity rotation: the upright model of the paper.
      s.hip_rotation.setIdentity();
      CHECK((planner.D(s) - planner.D(s.p_st)).norm() < 1e-15);
    }
  }
}

TEST_CASE("TP-MPC: inactive limit -> the unconstrained minimiser; active -> feasible and optimal",
          "[unit]") {
  TpmpcParams p;
  TpmpcPlanner planner(p);
  const int nu = planner.num_variables();
  VectorXd g(nu), ub(planner.num_constraints());
  const Eigen::LLT<MatrixXd> llt(planner.H());
  REQUIRE(llt.info() == Eigen::Success);

  SECTION("a hit from the front, the leg stays inside its limit") {
    Scenario s = NominalHold(p);
    s.x.v_b = Vector3d(-0.2, 0.0, 0.0);
    const SwingPlanResult& plan = planner.Plan(s.x, s.ref);
    REQUIRE(plan.status == Status::kOptimal);
    REQUIRE_FALSE(plan.shifted);
    planner.BuildLinearTerms(s.x, s.ref, g, ub);
    const VectorXd slack = ub - planner.A_qp() * planner.U();
    REQUIRE(slack.minCoeff() > 1e-6);  // inactive
    const VectorXd U_free = llt.solve(-g);
    CHECK((planner.U() - U_free).norm() <= 1e-8 * (1.0 + U_free.norm()));
    CHECK(plan.iterations == 0);
  }

  SECTION("a far swing reference, the leg limit binds") {
    Scenario s = NominalHold(p);
    s.ref.p_sw += Vector3d(0.5, -0.3, -0.1);
    planner.BuildLinearTerms(s.x, s.ref, g, ub);
    const VectorXd U_free = llt.solve(-g);
    REQUIRE((planner.A_qp() * U_free - ub).maxCoeff() > 1e-3);  // the free optimum violates it
    const SwingPlanResult& plan = planner.Plan(s.x, s.ref);
    REQUIRE(plan.status == Status::kOptimal);
    double max_leg = 0.0;
    for (int k = 0; k < p.horizon; ++k) {
      const double leg = LegManhattan(p, plan.torso_position.col(k), plan.swing_position.col(k));
      CHECK(leg <= p.leg_length_max + 1e-9);
      max_leg = std::max(max_leg, leg);
    }
    CHECK(max_leg > p.leg_length_max - 1e-6);  // it binds
    // Optimal over the feasible set: no feasible point on the segment to a feasible U_f (the
    // hold, U = 0: the robot at rest in its nominal pose) is cheaper.
    const VectorXd U_star = planner.U();
    const VectorXd U_f = VectorXd::Zero(nu);
    REQUIRE((planner.A_qp() * U_f - ub).maxCoeff() < 0.0);
    auto cost = [&](const VectorXd& U) { return 0.5 * U.dot(planner.H() * U) + g.dot(U); };
    for (double t : {1e-4, 1e-3, 1e-2, 0.1, 0.5, 1.0}) {
      CHECK(cost(U_star) <= cost(U_star + t * (U_f - U_star)) + 1e-9);
    }
  }
}

TEST_CASE("TP-MPC closed loop: a hit is recovered and the swing foot helps", "[unit]") {
  struct Hit {
    const char* name;
    Foot stance;
    Vector3d dv;
  };
  // Torso velocity changes of a ball hit: from the front (pushes -x) and from either side.
  for (const Hit& hit : {Hit{"front, left stance", Foot::kLeft, Vector3d(-0.5, 0, 0)},
                         Hit{"front, right stance", Foot::kRight, Vector3d(-0.5, 0, 0)},
                         Hit{"side from the left, left stance", Foot::kLeft, Vector3d(0, -0.3, 0)},
                         Hit{"side from the right, right stance", Foot::kRight,
                             Vector3d(0, 0.3, 0)}}) {
    INFO(hit.name);
    TpmpcParams p;
    p.stance = hit.stance;
    const Scenario s = NominalHold(p);
    const LoopLog log = RunClosedLoop(p, s, hit.dv, 3.0);
    CHECK(log.failures == 0);
    CHECK(log.max_leg <= p.leg_length_max + 1e-9);
    const Vector3d dir = hit.dv.normalized();
    // The CoM is pushed along the hit, then comes back to its target and stays there.
    double max_excursion = 0.0;
    for (const Vector3d& c : log.com) max_excursion = std::max(max_excursion, (c - s.ref.p_com).dot(dir));
    CHECK(max_excursion > 1e-3);
    CHECK((log.com.back() - s.ref.p_com).norm() < 1e-3);
    for (std::size_t i = 1000; i < log.com.size(); ++i) {
      CHECK((log.com[i] - s.ref.p_com).dot(dir) < 0.5 * max_excursion);  // within 1 s
    }
    // The swing foot first accelerates against the hit and moves against it, which pulls the CoM
    // back; it returns to its reference.
    CHECK(log.first_swing_acceleration.front().dot(dir) < 0.0);
    double min_swing = 0.0;
    for (const Vector3d& q : log.p_sw) min_swing = std::min(min_swing, (q - s.ref.p_sw).dot(dir));
    CHECK(min_swing < -1e-3);
    CHECK((log.p_sw.back() - s.ref.p_sw).norm() < 2e-3);
  }
}

TEST_CASE("TP-MPC closed loop: the swing leg shortens the recovery", "[unit]") {
  // The same hit with the swing foot pinned to its reference (a huge S): the CoM error integrated
  // over the recovery is larger.
  TpmpcParams p;
  const Scenario s = NominalHold(p);
  const Vector3d dv(-0.5, 0, 0);
  auto integrated_error = [&](const TpmpcParams& params) {
    const LoopLog log = RunClosedLoop(params, s, dv, 2.0);
    double e = 0.0;
    for (const Vector3d& c : log.com) e += (c - s.ref.p_com).norm() * 0.001;
    return e;
  };
  TpmpcParams pinned = p;
  pinned.weights.S_position *= 1e4;
  pinned.weights.S_velocity *= 1e4;
  CHECK(integrated_error(p) < integrated_error(pinned));
}

TEST_CASE("TP-MPC: a failed QP gives the previous plan shifted, flagged", "[unit]") {
  TpmpcParams p;
  p.max_qp_iterations = 1;
  p.warm_start = false;
  p.leg_length_max = 0.70;  // tighter than the default, so that `far` activates several rows
  Scenario s = NominalHold(p);
  Scenario far = s;
  far.ref.p_sw += Vector3d(0.5, -0.3, -0.1);  // needs several active rows

  SECTION("shift by one step when the control period is dt") {
    p.control_period = p.dt;
    TpmpcPlanner planner(p);
    s.x.v_b = Vector3d(-0.3, 0.1, 0.0);
    far.x = s.x;
    const SwingPlanResult first = planner.Plan(s.x, s.ref);
    REQUIRE(first.status == Status::kOptimal);
    const SwingPlanResult& second = planner.Plan(far.x, far.ref);
    CHECK(second.status == Status::kIterationLimit);
    CHECK(second.shifted);
    CHECK(second.valid);
    const int n = p.horizon;
    for (int k = 0; k + 1 < n; ++k) {
      INFO("entry " << k);
      CHECK((second.swing_position.col(k) - first.swing_position.col(k + 1)).norm() < 1e-12);
      CHECK((second.swing_velocity.col(k) - first.swing_velocity.col(k + 1)).norm() < 1e-12);
      CHECK((second.swing_acceleration.col(k) - first.swing_acceleration.col(k + 1)).norm() < 1e-12);
      CHECK((second.com_position.col(k) - first.com_position.col(k + 1)).norm() < 1e-12);
    }
    // Past the old horizon the foot holds its last position.
    CHECK((second.swing_position.col(n - 1) - first.swing_position.col(n - 1)).norm() < 1e-12);
    CHECK(second.swing_velocity.col(n - 1).norm() == 0.0);
    CHECK(second.swing_acceleration.col(n - 1).norm() == 0.0);
    // A later success is a fresh, unshifted plan again.
    const SwingPlanResult& third = planner.Plan(s.x, s.ref);
    CHECK(third.status == Status::kOptimal);
    CHECK_FALSE(third.shifted);
  }

  SECTION("advance by the control period along the old trajectory") {
    p.control_period = 0.001;
    TpmpcPlanner planner(p);
    s.x.v_b = Vector3d(-0.3, 0.1, 0.0);
    far.x = s.x;
    const SwingPlanResult first = planner.Plan(s.x, s.ref);
    REQUIRE(first.status == Status::kOptimal);
    const SwingPlanResult& second = planner.Plan(far.x, far.ref);
    REQUIRE(second.shifted);
    for (int k = 0; k + 1 < p.horizon; ++k) {
      // Entry k at (k+1) dt + 1 ms lies on the old step k+1: p = p_k + v_k s + a s^2 / 2.
      const double s_k = 0.001;
      const Vector3d expected = first.swing_position.col(k) + s_k * first.swing_velocity.col(k) +
                                0.5 * s_k * s_k * first.swing_acceleration.col(k + 1);
      CHECK((second.swing_position.col(k) - expected).norm() < 1e-12);
    }
  }
}

TEST_CASE("TP-MPC: non-finite input -> invalid, previous plan shifted, never NaN", "[unit]") {
  TpmpcParams p;
  TpmpcPlanner planner(p);
  const Scenario s = NominalHold(p);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  auto all_finite = [](const SwingPlanResult& r) {
    return r.swing_position.allFinite() && r.swing_velocity.allFinite() &&
           r.swing_acceleration.allFinite() && r.com_position.allFinite() &&
           r.torso_position.allFinite();
  };

  SECTION("before any plan") {
    ParticleState bad = s.x;
    bad.p_b.x() = nan;
    const SwingPlanResult& r = planner.Plan(bad, s.ref);
    CHECK(r.status == Status::kInvalidInput);
    CHECK(r.shifted);
    CHECK_FALSE(r.valid);
    CHECK(all_finite(r));
  }
  SECTION("after a plan") {
    planner.Plan(s.x, s.ref);
    ParticleState bad = s.x;
    bad.v_sw.y() = std::numeric_limits<double>::infinity();
    const SwingPlanResult& r = planner.Plan(bad, s.ref);
    CHECK(r.status == Status::kInvalidInput);
    CHECK(r.shifted);
    CHECK(r.valid);
    CHECK(all_finite(r));
    TpmpcReference bad_ref = s.ref;
    bad_ref.p_com.z() = nan;
    const SwingPlanResult& r2 = planner.Plan(s.x, bad_ref);
    CHECK(r2.status == Status::kInvalidInput);
    CHECK(all_finite(r2));
    CHECK(planner.Plan(s.x, s.ref).status == Status::kOptimal);
  }
}

TEST_CASE("TP-MPC: Plan() and Hold() make no heap allocation", "[unit]") {
  TpmpcParams p;
  TpmpcPlanner planner(p);
  Scenario s = NominalHold(p);
  Scenario far = s;
  far.ref.p_sw += Vector3d(0.5, -0.3, -0.1);
  ParticleState bad = s.x;
  bad.p_sw.z() = std::numeric_limits<double>::quiet_NaN();
  planner.Plan(s.x, s.ref);  // warm-up
  stork::test::AllocationCounter counter;
  for (int i = 0; i < 50; ++i) {
    s.x.v_b = Vector3d(-0.01 * i, 0.005 * i, 0.0);
    planner.Plan(s.x, s.ref);
  }
  planner.Plan(far.x, far.ref);  // active constraints
  planner.Plan(bad, s.ref);      // invalid input
  planner.Hold(s.x, s.ref);
  planner.Plan(s.x, s.ref);
  CHECK(counter.count() == 0);
}

TEST_CASE("TP-MPC: parameters are validated", "[unit]") {
  TpmpcParams p;
  p.horizon = 0;
  CHECK_THROWS_AS(TpmpcPlanner(p), std::invalid_argument);
  p = TpmpcParams();
  p.horizon = stork::planner::kMaxHorizon + 1;
  CHECK_THROWS_AS(TpmpcPlanner(p), std::invalid_argument);
  p = TpmpcParams();
  p.weights.R_swing.x() = 0.0;
  CHECK_THROWS_AS(TpmpcPlanner(p), std::invalid_argument);
  p = TpmpcParams();
  p.dt = -0.01;
  CHECK_THROWS_AS(TpmpcPlanner(p), std::invalid_argument);
}

TEST_CASE("Hold reference: phases, targets and a consistent torso reference", "[unit]") {
  TpmpcParams p;
  TpmpcPlanner planner(p);
  HoldReferenceParams hp;
  HoldReference reference(hp, planner);
  Scenario s = NominalHold(p);
  const Vector3d offset(0.003, -0.002, 0.001);

  // Double support: the swing foot on the ground.
  ParticleState x = s.x;
  x.p_sw.z() = x.p_st.z();
  CHECK(reference.Update(x, true, offset) == StancePhase::kDoubleSupport);
  // Lifting: off the ground but still low, then high but moving.
  CHECK(reference.Update(x, false, offset) == StancePhase::kLifting);
  x.p_sw.z() = x.p_st.z() + 0.1;
  x.v_sw = Vector3d(0, 0, 0.2);
  for (int i = 0; i < 500; ++i) CHECK(reference.Update(x, false, offset) == StancePhase::kLifting);
  // Settled for settle_time: the hold starts.
  x.v_sw.setZero();
  const int settle_ticks = static_cast<int>(std::lround(hp.settle_time / hp.control_period));
  for (int i = 0; i + 1 < settle_ticks; ++i) {
    CHECK(reference.Update(x, false, offset) == StancePhase::kLifting);
  }
  CHECK(reference.Update(x, false, offset) == StancePhase::kHold);
  const TpmpcReference& ref = reference.reference();
  CHECK((ref.p_com - (x.p_st + Vector3d(0.02, 0, 0.55))).norm() < 1e-12);
  CHECK((ref.p_sw - x.p_sw).norm() < 1e-12);  // captured
  CHECK(ref.v_sw.norm() == 0.0);
  CHECK((ref.com_offset - offset).norm() == 0.0);
  // The model's CoM is on target with the torso and the swing foot on their references.
  const Vector3d com = ParticleCom(p, ref.p_b, ref.p_sw, x.p_st) + offset;
  CHECK((com - ref.p_com).norm() < 1e-12);
  // The captured swing reference stays while the foot moves (a hit).
  ParticleState moved = x;
  moved.p_sw.x() += 0.1;
  CHECK(reference.Update(moved, false, offset) == StancePhase::kHold);
  CHECK((reference.reference().p_sw - x.p_sw).norm() < 1e-12);
  // A brief contact does not end the hold; a lasting one does.
  CHECK(reference.Update(moved, true, offset) == StancePhase::kHold);
  CHECK(reference.Update(moved, false, offset) == StancePhase::kHold);
  StancePhase phase = StancePhase::kHold;
  for (int i = 0; i < 100; ++i) phase = reference.Update(moved, true, offset);
  CHECK(phase == StancePhase::kDoubleSupport);
}

TEST_CASE("Hold reference: offset mode mirrors for a right stance", "[unit]") {
  for (Foot stance : {Foot::kLeft, Foot::kRight}) {
    TpmpcParams p;
    p.stance = stance;
    TpmpcPlanner planner(p);
    HoldReferenceParams hp;
    hp.swing_reference = stork::planner::SwingReferenceMode::kOffset;
    hp.swing_offset = Vector3d(0.01, 0.2, 0.1);
    hp.settle_time = 0.0;
    HoldReference reference(hp, planner);
    Scenario s = NominalHold(p);
    REQUIRE(reference.Update(s.x, false, Vector3d::Zero()) == StancePhase::kHold);
    const double side = stance == Foot::kLeft ? 1.0 : -1.0;
    const Vector3d expected = s.x.p_st + Vector3d(0.01, -side * 0.2, 0.1);
    CHECK((reference.reference().p_sw - expected).norm() < 1e-12);
  }
}

// ---- The robot side: model parameters, particle state, config, the service core -------------

namespace {

stork::dyn::Model LoadStork() {
  return stork::dyn::LoadUrdfModel(
      STORK_URDF, std::vector<std::string>(stork::kJointNames.begin(), stork::kJointNames.end()));
}

stork::FloatingBaseState RandomRobotState(std::mt19937& rng) {
  std::uniform_real_distribution<double> d(-0.4, 0.4);
  stork::FloatingBaseState s;
  s.base_position = Vector3d(d(rng), d(rng), 0.7 + d(rng));
  s.base_orientation = Eigen::Quaterniond(Eigen::AngleAxisd(d(rng), Vector3d::UnitZ()) *
                                          Eigen::AngleAxisd(d(rng), Vector3d::UnitY()) *
                                          Eigen::AngleAxisd(d(rng), Vector3d::UnitX()));
  s.base_linear_velocity = RandomVector(rng, 0.5);
  s.base_angular_velocity = RandomVector(rng, 1.0);
  for (int j = 0; j < stork::kNumJoints; ++j) {
    s.joint_position(j) = d(rng);
    s.joint_velocity(j) = 2.0 * d(rng);
  }
  return s;
}

// The state advanced by h along its velocity (base rotation by w_WT in W).
stork::FloatingBaseState Advance(const stork::FloatingBaseState& s, double h) {
  stork::FloatingBaseState out = s;
  out.base_position += h * s.base_linear_velocity;
  const Vector3d w = s.base_angular_velocity * h;
  const Eigen::Quaterniond dq(w.norm() > 0 ? Eigen::AngleAxisd(w.norm(), w.normalized())
                                           : Eigen::AngleAxisd::Identity());
  out.base_orientation = (dq * s.base_orientation).normalized();
  out.joint_position += h * s.joint_velocity;
  return out;
}

}  // namespace

TEST_CASE("Planner: model parameters from the URDF", "[unit]") {
  const stork::dyn::Model model = LoadStork();
  for (Foot stance : {Foot::kLeft, Foot::kRight}) {
    TpmpcParams p;
    p.stance = stance;
    stork::planner::ModelParamsFromUrdf(model, p);
    CHECK(p.torso_mass == Approx(22.0));
    CHECK(p.stance_leg_mass == Approx(11.5));
    CHECK(p.swing_leg_mass == Approx(11.5));
    CHECK(p.torso_mass + p.stance_leg_mass + p.swing_leg_mass == Approx(model.TotalMass()));
    // Torso CoM (0.02, 0, 0.18) in T, hip pitch axes at (0, +-0.1, -0.05).
    CHECK((p.hip_offset - Vector3d(-0.02, 0.06, 0.23)).norm() < 1e-12);
    // The shipped defaults are the URDF's.
    const TpmpcParams defaults;
    CHECK(defaults.torso_mass == Approx(p.torso_mass));
    CHECK((defaults.hip_offset - p.hip_offset).norm() < 1e-12);
  }
}

TEST_CASE("Planner: particle state from the robot state", "[unit]") {
  const stork::dyn::Model model = LoadStork();
  stork::dyn::Data data(model);
  std::mt19937 rng(5);
  for (Foot stance : {Foot::kLeft, Foot::kRight}) {
    stork::planner::ParticleKinematics kin(model, stance);
    const int swing_frame = model.FrameIndex(stork::kFootLinkNames[stance == Foot::kLeft ? 1 : 0]);
    const int stance_frame = model.FrameIndex(stork::kFootLinkNames[stance == Foot::kLeft ? 0 : 1]);
    for (int trial = 0; trial < 10; ++trial) {
      const stork::FloatingBaseState s = RandomRobotState(rng);
      const ParticleState x = kin.Compute(s);
      // Positions against the model's forward kinematics.
      Eigen::VectorXd q(model.nq);
      q << s.base_position, s.base_orientation.w(), s.base_orientation.x(), s.base_orientation.y(),
          s.base_orientation.z(), s.joint_position;
      stork::dyn::ForwardKinematics(model, data, q);
      CHECK((x.p_sw - stork::dyn::FramePose(model, data, swing_frame).translation()).norm() < 1e-12);
      CHECK((x.p_st - stork::dyn::FramePose(model, data, stance_frame).translation()).norm() < 1e-12);
      CHECK((x.p_b - (s.base_position + s.base_orientation * Vector3d(0.02, 0, 0.18))).norm() <
            1e-12);
      // Velocities against central differences of the positions.
      constexpr double h = 1e-6;
      const ParticleState xp = kin.Compute(Advance(s, h));
      const ParticleState xm = kin.Compute(Advance(s, -h));
      CHECK((x.v_b - (xp.p_b - xm.p_b) / (2 * h)).norm() < 1e-6);
      CHECK((x.v_sw - (xp.p_sw - xm.p_sw) / (2 * h)).norm() < 1e-6);
    }
  }
}

TEST_CASE("Planner: the three-particle CoM is close to the robot's", "[unit]") {
  // Standing straight (zero joints): (4)-(5) put each leg's mass midway between the hip pitch
  // axis and the ankle; the real legs' CoM is 13 mm higher, so the model is ~7 mm low (the
  // com_offset of the service removes this).
  const stork::dyn::Model model = LoadStork();
  stork::dyn::Data data(model);
  TpmpcParams p;
  TpmpcPlanner planner(p);
  stork::planner::ParticleKinematics kin(model, Foot::kLeft);
  stork::FloatingBaseState s;
  s.base_position = Vector3d(0, 0, 0.70);
  const ParticleState x = kin.Compute(s);
  Eigen::VectorXd q = model.NeutralConfiguration();
  q.head<3>() = s.base_position;
  stork::dyn::ForwardKinematics(model, data, q);
  stork::dyn::CompositeRigidBody(model, data);
  const Vector3d model_com = planner.C() * x.x() + planner.D(x.p_st);
  CHECK((model_com - data.p_WCm).head<2>().norm() < 5e-3);
  CHECK(std::abs(model_com.z() - data.p_WCm.z()) < 1.5e-2);
}

TEST_CASE("Planner: deploy/config/planner.yaml loads, holds the documented defaults", "[unit]") {
  const auto cfg = stork::planner::LoadPlannerConfig(STORK_SOURCE_DIR "/deploy/config/planner.yaml");
  const TpmpcParams d;
  CHECK(cfg.tpmpc.horizon == d.horizon);
  CHECK(cfg.tpmpc.dt == d.dt);
  CHECK(cfg.tpmpc.leg_length_max == d.leg_length_max);
  CHECK(cfg.tpmpc.weights.Q == d.weights.Q);
  CHECK(cfg.tpmpc.weights.T == d.weights.T);
  CHECK(cfg.tpmpc.weights.S_position == d.weights.S_position);
  CHECK(cfg.tpmpc.weights.S_velocity == d.weights.S_velocity);
  CHECK(cfg.tpmpc.weights.W_position == d.weights.W_position);
  CHECK(cfg.tpmpc.weights.W_velocity == d.weights.W_velocity);
  CHECK(cfg.tpmpc.weights.R_torso == d.weights.R_torso);
  CHECK(cfg.tpmpc.weights.R_swing == d.weights.R_swing);
  const HoldReferenceParams h;
  CHECK(cfg.reference.com_height == h.com_height);
  CHECK(cfg.reference.settle_time == h.settle_time);
  CHECK(cfg.tpmpc.stance == Foot::kLeft);
  CHECK(std::ifstream(cfg.urdf).good());

  CHECK_THROWS_AS(stork::planner::LoadPlannerConfigString("tpmpc: {horizn: 3}\n", "t.yaml", "."),
                  stork::config::ConfigError);
  CHECK_THROWS_AS(stork::planner::LoadPlannerConfigString("tpmpc: {horizon: 65}\n", "t.yaml", "."),
                  stork::config::ConfigError);
  CHECK_THROWS_AS(
      stork::planner::LoadPlannerConfigString("tpmpc: {weights: {R_torso: [0, 1, 1]}}\n", "t.yaml", "."),
      stork::config::ConfigError);
  CHECK_THROWS_AS(stork::planner::LoadPlannerConfigString("stance_foot: middle\n", "t.yaml", "."),
                  stork::config::ConfigError);
}

TEST_CASE("Planner: the stance foot and CoM target come from the WBC's config (stand_config)",
          "[unit]") {
  const std::string dir = STORK_SOURCE_DIR "/deploy/config";
  const auto cfg = stork::planner::LoadPlannerConfigWithStand(dir + "/planner.yaml");
  REQUIRE(cfg.stand_config == dir + "/wbc.yaml");
  const stork::wbc::WbcConfig w = stork::wbc::LoadWbcConfig(cfg.stand_config);
  CHECK(cfg.tpmpc.stance == w.stand.stance);
  CHECK(cfg.reference.com_height == w.stand.com_offset.z());
  CHECK(cfg.reference.sole_centre_in_foot.x() ==
        w.contact.sole_centre_x + w.stand.com_offset.x());
  CHECK(cfg.reference.sole_centre_in_foot.z() == -w.contact.sole_depth);
  // A right stance with a lateral offset: y towards the swing side (+y for a right stance).
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-0.05, 0.05);
  for (int i = 0; i < 20; ++i) {
    stork::wbc::WbcConfig r = w;
    r.stand.stance = i % 2 ? Foot::kRight : Foot::kLeft;
    r.stand.com_offset = Vector3d(u(rng), u(rng), 0.5 + u(rng));
    r.contact.sole_centre_x = u(rng);
    r.contact.sole_depth = 0.05 + u(rng);
    stork::planner::PlannerConfig p = cfg;
    stork::planner::ApplyStandReference(r, p);
    const double side = r.stand.stance == Foot::kLeft ? 1.0 : -1.0;
    CHECK(p.tpmpc.stance == r.stand.stance);
    CHECK(p.reference.sole_centre_in_foot.isApprox(
        Vector3d(r.contact.sole_centre_x + r.stand.com_offset.x(), -side * r.stand.com_offset.y(),
                 -r.contact.sole_depth)));
    CHECK(p.reference.com_height == r.stand.com_offset.z());
  }
  // One place: with stand_config, planner.yaml may not set them itself.
  for (const char* text : {"stand_config: wbc.yaml\nstance_foot: left\n",
                           "stand_config: wbc.yaml\nreference: {com_height: 0.6}\n",
                           "stand_config: wbc.yaml\nreference: {sole_centre_in_foot: [0, 0, 0]}\n",
                           "stand_config: \"\"\n"}) {
    CHECK_THROWS_AS(stork::planner::LoadPlannerConfigString(text, "t.yaml", dir),
                    stork::config::ConfigError);
  }
  CHECK_THROWS_AS(stork::planner::LoadPlannerConfigWithStand(dir + "/no_such_planner.yaml"),
                  stork::config::ConfigError);
}

TEST_CASE("Planner service core: hold plan before the hold, TP-MPC in it, no allocation",
          "[unit]") {
  stork::planner::PlannerConfig cfg;
  cfg.urdf = STORK_URDF;
  stork::planner::SwingPlanner planner(cfg);
  // Standing on the left foot with the right leg bent: knee flexed, foot lifted.
  stork::planner::PlannerInput in;
  in.state.base_position = Vector3d(0, 0, 0.68);
  in.state.joint_position(8) = 1.0;   // right knee
  in.state.joint_position(7) = -0.5;  // right hip pitch
  in.state.joint_position(9) = -0.5;  // right ankle pitch
  in.foot_contact = {true, true};
  stork::dyn::Model model = LoadStork();
  stork::dyn::Data data(model);
  Eigen::VectorXd q = model.NeutralConfiguration();
  q.head<3>() = in.state.base_position;
  q.tail<10>() = in.state.joint_position;
  stork::dyn::ForwardKinematics(model, data, q);
  stork::dyn::CompositeRigidBody(model, data);
  in.com_position = data.p_WCm;

  const SwingPlanResult& r0 = planner.Step(in);
  CHECK(planner.phase() == StancePhase::kDoubleSupport);
  CHECK(r0.status == Status::kOptimal);
  CHECK(r0.iterations == 0);
  for (int k = 0; k < r0.horizon; ++k) {
    CHECK((r0.swing_position.col(k) - planner.particles().p_sw).norm() == 0.0);
    CHECK(r0.swing_velocity.col(k).norm() == 0.0);
  }
  in.foot_contact = {true, false};
  stork::test::AllocationCounter counter;
  for (int i = 0; i < 200; ++i) planner.Step(in);
  CHECK(planner.phase() == StancePhase::kHold);
  in.state.base_linear_velocity = Vector3d(-0.3, 0.0, 0.0);
  const SwingPlanResult& r1 = planner.Step(in);
  const Status status_1 = r1.status;
  const bool shifted_1 = r1.shifted;
  // With the CoM offset, the predicted CoM at the first entry is close to the measured one.
  const double com_error_1 = (r1.com_position.col(0) - in.com_position).norm();
  in.state.joint_velocity(0) = std::numeric_limits<double>::quiet_NaN();
  const SwingPlanResult& r2 = planner.Step(in);  // the same object as r1, updated
  CHECK(counter.count() == 0);
  CHECK(status_1 == Status::kOptimal);
  CHECK_FALSE(shifted_1);
  CHECK(com_error_1 < 0.02);
  CHECK(r2.status == Status::kInvalidInput);
  CHECK(r2.shifted);
  CHECK(r2.swing_position.allFinite());
}
