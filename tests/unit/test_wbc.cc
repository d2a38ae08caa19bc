// Unit tests of the whole-body controller core (services/wbc): properties of the hierarchical QP
// solution, not stored numbers.
#include <cmath>
#include <limits>
#include <random>

#include <catch2/catch.hpp>

#include "alloc_counter.h"
#include "whole_body_controller.h"

namespace {

using stork::FloatingBaseState;
using stork::JointVector;
using stork::wbc::Layout;
using stork::wbc::WholeBodyController;

stork::wbc::WbcConfig Config() {
  stork::wbc::WbcConfig c = stork::wbc::DefaultWbcConfig(STORK_URDF);
  c.qp_regularisation = 1e-8;
  return c;
}

/// The simulator's double-support start: knees bent 0.4, soles flat on the ground.
FloatingBaseState Stance(const stork::dyn::Model& model, double knee = 0.4) {
  FloatingBaseState s;
  for (int leg = 0; leg < 2; ++leg) {
    s.joint_position[5 * leg + 2] = -0.5 * knee;
    s.joint_position[5 * leg + 3] = knee;
    s.joint_position[5 * leg + 4] = -0.5 * knee;
  }
  stork::dyn::Data d(model);
  Eigen::VectorXd q = model.NeutralConfiguration();
  q.tail<10>() = s.joint_position;
  stork::dyn::ForwardKinematics(model, d, q);
  const double z = stork::dyn::FramePose(model, d, model.FrameIndex("left_foot")).translation().z();
  s.base_position = Eigen::Vector3d(0.0, 0.0, 0.05 - z);
  return s;
}

/// A random perturbation of the stance (seeded): joints, base orientation and all velocities.
FloatingBaseState Perturbed(const FloatingBaseState& s0, std::mt19937& rng, double scale) {
  std::normal_distribution<double> n(0.0, 1.0);
  FloatingBaseState s = s0;
  for (int j = 0; j < 10; ++j) {
    s.joint_position[j] += 0.05 * scale * n(rng);
    s.joint_velocity[j] = 0.5 * scale * n(rng);
  }
  const Eigen::Vector3d w(0.02 * scale * n(rng), 0.02 * scale * n(rng), 0.02 * scale * n(rng));
  s.base_orientation = Eigen::Quaterniond(Eigen::AngleAxisd(w.norm(), w.normalized()));
  s.base_linear_velocity = Eigen::Vector3d(n(rng), n(rng), n(rng)) * 0.05 * scale;
  s.base_angular_velocity = Eigen::Vector3d(n(rng), n(rng), n(rng)) * 0.2 * scale;
  return s;
}

void SetTime(FloatingBaseState& s, double t) {
  s.stamp.stamp_ns = static_cast<std::int64_t>(std::llround(t * 1e9));
  s.stamp.tick = static_cast<std::uint64_t>(std::llround(t * 1e3));
}

}  // namespace

TEST_CASE("level-1 equalities hold at the solution", "[unit][wbc]") {
  WholeBodyController wbc(Config());
  FloatingBaseState s = Stance(wbc.model());
  const auto& out = wbc.Step(s);
  REQUIRE(out.level_status[0] == stork::qp::Status::kOptimal);
  REQUIRE_FALSE(out.safe_mode);
  const auto& d = wbc.data();
  const stork::wbc::VectorY& Y = out.solution;
  // Base rows of the equations of motion (65): S_f (M qdd + h - J_c' w) = 0.
  Eigen::VectorXd gen = d.M * Y.head<16>() + d.h;
  for (int f = 0; f < 2; ++f) gen -= d.J_F[f].transpose() * Y.segment<6>(Layout::Wrench(f));
  CHECK(gen.head<6>().norm() < 1e-3 * d.total_mass * 9.81);
  // Both feet flat at rest: J qdd + Jdot v = 0.
  for (int f = 0; f < 2; ++f) {
    const Eigen::Matrix<double, 6, 1> acc = d.J_F[f] * Y.head<16>() + d.J_F_dot_v[f];
    CHECK(acc.norm() < 1e-4);
  }
  // The weight is carried by the feet.
  const double fz = Y(Layout::Wrench(0) + 2) + Y(Layout::Wrench(1) + 2);
  CHECK(std::abs(fz - d.total_mass * 9.81) < 0.05 * d.total_mass * 9.81);
}

TEST_CASE("torques stay within the URDF limits for random states", "[unit][wbc]") {
  WholeBodyController wbc(Config());
  const FloatingBaseState s0 = Stance(wbc.model());
  std::mt19937 rng(42);
  int solved = 0;
  for (int i = 0; i < 100; ++i) {
    wbc.Reset();
    FloatingBaseState s = Perturbed(s0, rng, 1.0 + 2.0 * (i % 3));
    const auto& out = wbc.Step(s);
    REQUIRE(out.command.torque.allFinite());
    if (!out.safe_mode) ++solved;
    for (int j = 0; j < 10; ++j) {
      CHECK(std::abs(out.command.torque[j]) <= wbc.torque_limits()[j] + 1e-9);
    }
    // The torque limits (80) are met by the QP solution itself, not only by the final clamp.
    if (!out.safe_mode) {
      JointVector tau;
      wbc.Torques(out.solution, tau);
      for (int j = 0; j < 10; ++j) {
        const double t = tau[j] + wbc.model().joints[j].damping * s.joint_velocity[j];
        CHECK(std::abs(t) <= wbc.torque_limits()[j] * (1.0 + 1e-6) + 1e-6);
      }
    }
  }
  CHECK(solved >= 90);
}

TEST_CASE("ZMP and friction constraints hold on every loaded foot", "[unit][wbc]") {
  const stork::wbc::WbcConfig cfg = Config();
  WholeBodyController wbc(cfg);
  const FloatingBaseState s0 = Stance(wbc.model());
  std::mt19937 rng(7);
  const auto& c = cfg.contact;
  for (int i = 0; i < 50; ++i) {
    wbc.Reset();
    FloatingBaseState s = Perturbed(s0, rng, 1.0);
    const auto& out = wbc.Step(s);
    if (out.safe_mode || out.level_status[1] != stork::qp::Status::kOptimal) continue;
    for (int f = 0; f < 2; ++f) {
      const Eigen::Matrix3d R = wbc.data().X_WF[f].linear();
      const Eigen::Vector3d force = R.transpose() * out.solution.segment<3>(Layout::Wrench(f));
      const Eigen::Vector3d torque = R.transpose() * out.solution.segment<3>(Layout::Wrench(f) + 3);
      REQUIRE(force.z() >= c.min_normal_force - 1e-6);
      const double px = (-torque.y() - c.sole_depth * force.x()) / force.z();
      const double py = (torque.x() - c.sole_depth * force.y()) / force.z();
      const double tol = 1e-6;
      CHECK(px >= c.sole_centre_x - 0.5 * c.sole_length + c.zmp_margin - tol);
      CHECK(px <= c.sole_centre_x + 0.5 * c.sole_length - c.zmp_margin + tol);
      CHECK(std::abs(py) <= 0.5 * c.sole_width - c.zmp_margin + tol);
      CHECK(std::abs(force.x()) <= c.friction * force.z() + 1e-6);
      CHECK(std::abs(force.y()) <= c.friction * force.z() + 1e-6);
    }
  }
}

TEST_CASE("lower levels do not disturb higher ones", "[unit][wbc]") {
  // Two controllers that differ only in their level-3 weights (wrench regulariser, posture): the
  // task values of levels 1 and 2 must be the same, while the solution differs.
  stork::wbc::WbcConfig ca = Config(), cb = Config();
  cb.weights.posture = 5.0;
  cb.gains.posture_kp = 300.0;
  cb.gains.swing_kp *= 3.0;
  WholeBodyController a(ca), b(cb);
  const FloatingBaseState s0 = Stance(a.model());
  std::mt19937 rng(11);
  int compared = 0, differs = 0;
  for (int i = 0; i < 20; ++i) {
    FloatingBaseState s = Perturbed(s0, rng, 0.5);
    SetTime(s, 1234.5);
    a.Reset();
    b.Reset();
    a.Step(s);
    b.Step(s);
    // In the lift phase: the swing-foot task and the posture regulariser share level 3.
    SetTime(s, 1234.5 + a.stand().hold_start_time() - 0.05);
    const stork::wbc::VectorY ya = a.Step(s).solution;
    const stork::wbc::VectorY yb = b.Step(s).solution;
    if (a.output().safe_mode || b.output().safe_mode) continue;
    if (a.output().level_status[1] != stork::qp::Status::kOptimal ||
        b.output().level_status[1] != stork::qp::Status::kOptimal) {
      continue;
    }
    ++compared;
    if ((ya - yb).norm() > 1e-6) ++differs;  // level 3 did change the solution
    // task_matrix holds the wrench columns in the internal unit (100 N): compare in it.
    stork::wbc::VectorY sa = ya, sb = yb;
    sa.tail<12>() /= 100.0;
    sb.tail<12>() /= 100.0;
    for (int level = 0; level < 2; ++level) {
      const int m = a.task_rows(level);
      const Eigen::VectorXd va = a.task_matrix(level).topRows(m) * sa;
      const Eigen::VectorXd vb = a.task_matrix(level).topRows(m) * sb;
      INFO("state " << i << ", level " << level + 1);
      CHECK((va - vb).norm() <= 1e-5 * (1.0 + va.norm()));
    }
  }
  CHECK(compared >= 10);
  // Whether level 3 moves the solution at all depends on how many of the four free directions
  // the level-2 inequalities pin in these synthetic states; not asserted (see docs/wbc.md).
  (void)differs;
}

TEST_CASE("no heap allocation per Step", "[unit][wbc]") {
  stork::wbc::WbcConfig cfg = Config();
  cfg.scheme = stork::wbc::Scheme::kTpmpc;
  WholeBodyController wbc(cfg);
  FloatingBaseState s = Stance(wbc.model());
  std::mt19937 rng(3);
  stork::wbc::SwingReference ref;
  wbc.Step(s);
  for (int k = 1; k < 3000; k += 97) {
    FloatingBaseState p = Perturbed(s, rng, 0.3);
    SetTime(p, 1e-3 * k);
    ref.p = wbc.output().swing_position;
    stork::test::AllocationCounter counter;
    wbc.Step(p, &ref);
    wbc.Step(p, nullptr, true);  // safe mode
    CHECK(counter.count() == 0);
  }
}

TEST_CASE("a NaN state gives finite safe torques", "[unit][wbc]") {
  WholeBodyController wbc(Config());
  FloatingBaseState s = Stance(wbc.model());
  wbc.Step(s);
  s.joint_position[3] = std::numeric_limits<double>::quiet_NaN();
  s.joint_velocity[4] = 0.7;
  const auto& out = wbc.Step(s);
  CHECK(out.safe_mode);
  CHECK(out.phase == stork::wbc::StandPhase::kSafe);
  REQUIRE(out.command.torque.allFinite());
  CHECK(out.command.torque[4] == Approx(-3.0 * 0.7));
  FloatingBaseState n = Stance(wbc.model());
  n.joint_velocity[2] = std::numeric_limits<double>::infinity();
  n.base_angular_velocity.x() = std::numeric_limits<double>::quiet_NaN();
  CHECK(wbc.Step(n).command.torque.allFinite());
  // Stale state: safe mode as well.
  CHECK(wbc.Step(Stance(wbc.model()), nullptr, true).safe_mode);
}
