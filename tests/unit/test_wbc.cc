// Unit tests of the whole-body controller core (services/wbc): properties of the hierarchical QP
// solution, not stored numbers.
#include <array>
#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>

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

/// The double-support stance with the right (swing) leg folded: the right sole lifted off the
/// ground, the left foot flat, the state at rest.
FloatingBaseState OneFoot(const stork::dyn::Model& model) {
  FloatingBaseState s = Stance(model);
  s.joint_position[5 + 2] = -0.9;  // right hip pitch
  s.joint_position[5 + 3] = 1.3;   // right knee
  s.joint_position[5 + 4] = -0.4;  // right ankle pitch
  return s;
}

/// Foot frame origins and CoM of a state (forward kinematics).
struct Kinematics {
  std::array<Eigen::Vector3d, 2> foot;
  Eigen::Vector3d com;
};
Kinematics Kinematic(const stork::dyn::Model& model, const FloatingBaseState& s) {
  stork::dyn::Data d(model, {model.FrameIndex("left_foot"), model.FrameIndex("right_foot")});
  Eigen::VectorXd q = model.NeutralConfiguration();
  q.head<3>() = s.base_position;
  const Eigen::Quaterniond o = s.base_orientation.normalized();
  q[3] = o.w();
  q[4] = o.x();
  q[5] = o.y();
  q[6] = o.z();
  q.tail<10>() = s.joint_position;
  stork::dyn::Update(model, d, q, Eigen::VectorXd::Zero(model.nv));
  return {{d.X_WF[0].translation(), d.X_WF[1].translation()}, d.p_WCm};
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

// ---- Resume (a restarted stork-wbc): where the stand sequence begins -----------------------------

using stork::wbc::StandPhase;

TEST_CASE("wbc resume on one foot: the hold at once, the swing foot held where it is, the CoM and torso "
          "blending from where they are to the hold targets, bounded torques", "[unit][wbc][resume]") {
  const stork::wbc::WbcConfig cfg = Config();
  WholeBodyController wbc(cfg);
  const FloatingBaseState s0 = OneFoot(wbc.model());
  const Kinematics k0 = Kinematic(wbc.model(), s0);
  const std::array<bool, 2> contact{{true, false}};  // left (stance) loaded, right free
  FloatingBaseState s = s0;
  const double t0 = 812.25;  // a restart: the stamps do not start at 0
  SetTime(s, t0);
  const stork::wbc::ResumeDecision d = wbc.Resume(s, &contact);
  INFO(d.assessment.reason);
  REQUIRE(d.phase == StandPhase::kHold);
  CHECK(d.assessment.on_one_foot);
  CHECK(d.assessment.swing_clearance >= cfg.stand.resume_min_clearance);
  CHECK(wbc.stand().resumed());
  // The robot as it is: the targets start at the state and end at the hold's.
  const double T = cfg.stand.resume_blend_time;
  for (const double t : {0.0, 0.25 * T, 0.5 * T, T, T + 0.5}) {
    SetTime(s, t0 + t);
    const auto& out = wbc.Step(s);
    INFO("t = " << t);
    REQUIRE(out.phase == StandPhase::kHold);
    REQUIRE_FALSE(out.safe_mode);
    CHECK(out.level_status[0] == stork::qp::Status::kOptimal);
    CHECK((out.swing_target - k0.foot[1]).norm() < 1e-12);  // held where it is
    if (t == 0.0) {
      CHECK((out.com_target - k0.com).norm() < 1e-12);
      CHECK(out.torso_error.norm() < 1e-9);
    }
    if (t >= T) CHECK((out.com_target - wbc.stand().com_hold()).norm() < 1e-12);
    if (t > 0.0 && t < T) {
      // Strictly between the two (the quintic blend is monotonic).
      const double a = (out.com_target - k0.com).norm(), b = (out.com_target - wbc.stand().com_hold()).norm();
      CHECK(a > 0.0);
      CHECK(b > 0.0);
      CHECK(a + b == Approx((wbc.stand().com_hold() - k0.com).norm()).epsilon(1e-9));
    }
  }
  // Random states around the resumed pose over the blend: the hold throughout, never the safe
  // torque, torques within the URDF limits.
  std::mt19937 rng(2026);
  int solved = 0;
  for (int i = 0; i < 150; ++i) {
    FloatingBaseState p = Perturbed(s0, rng, 0.5);
    SetTime(p, t0 + T * (i / 100.0));
    const auto& out = wbc.Step(p);
    REQUIRE(out.phase == StandPhase::kHold);
    REQUIRE(out.command.torque.allFinite());
    for (int j = 0; j < 10; ++j) CHECK(std::abs(out.command.torque[j]) <= wbc.torque_limits()[j]);
    if (!out.safe_mode) ++solved;
  }
  CHECK(solved == 150);
}

TEST_CASE("wbc resume with both soles down: the full sequence, bit for bit the normal start",
          "[unit][wbc][resume]") {
  const stork::wbc::WbcConfig cfg = Config();
  WholeBodyController plain(cfg), resumed(cfg), unknown(cfg);
  const FloatingBaseState s0 = Stance(plain.model());
  const std::array<bool, 2> both{{true, true}};
  const auto d = resumed.Resume(s0, &both);
  INFO(d.assessment.reason);
  CHECK(d.phase == StandPhase::kDoubleSupport);
  CHECK_FALSE(d.assessment.on_one_foot);
  CHECK(std::abs(d.assessment.swing_clearance) < 0.005);  // both soles on the ground
  CHECK(unknown.Resume(s0, nullptr).phase == StandPhase::kDoubleSupport);
  CHECK_FALSE(resumed.stand().resumed());
  std::mt19937 rng(99);
  std::vector<StandPhase> phases;
  const double end = plain.stand().hold_start_time() + 0.3;
  for (double t = 0.0; t < end; t += 0.007) {
    FloatingBaseState p = Perturbed(s0, rng, 0.3);
    SetTime(p, t);
    const auto& a = plain.Step(p);
    const auto& b = resumed.Step(p);
    const auto& c = unknown.Step(p);
    REQUIRE(a.phase == b.phase);
    // Bit for bit: == on every torque, not a tolerance.
    for (int j = 0; j < 10; ++j) {
      REQUIRE(a.command.torque[j] == b.command.torque[j]);
      REQUIRE(a.command.torque[j] == c.command.torque[j]);
    }
    if (phases.empty() || phases.back() != a.phase) phases.push_back(a.phase);
  }
  const std::vector<StandPhase> sequence{StandPhase::kDoubleSupport, StandPhase::kShift,
                                         StandPhase::kLift, StandPhase::kHold};
  CHECK(phases == sequence);
}

TEST_CASE("wbc resume decides on one foot only when kinematics and contacts agree", "[unit][wbc][resume]") {
  WholeBodyController wbc(Config());
  const FloatingBaseState s = OneFoot(wbc.model());
  const auto decide = [&](const std::array<bool, 2>* contact) {
    wbc.Reset();
    return wbc.Resume(s, contact);
  };
  const std::array<bool, 2> swing_loaded{{true, true}}, stance_free{{false, false}},
      wrong_foot{{false, true}};
  CHECK(decide(nullptr).phase == StandPhase::kHold);  // contacts unknown: kinematics decide
  CHECK(decide(&swing_loaded).phase == StandPhase::kDoubleSupport);
  CHECK(decide(&stance_free).phase == StandPhase::kDoubleSupport);
  CHECK(decide(&wrong_foot).phase == StandPhase::kDoubleSupport);
  // The configured stance foot lifted instead (the robot on its other foot): not the hold.
  stork::wbc::WbcConfig right = Config();
  right.stand.stance = stork::Foot::kRight;
  WholeBodyController other(right);
  const auto d = other.Resume(s, nullptr);
  CHECK(d.phase == StandPhase::kDoubleSupport);
  CHECK(d.assessment.swing_clearance < 0.0);
  // A lift below the threshold is double support.
  stork::wbc::WbcConfig high = Config();
  const double clearance = decide(nullptr).assessment.swing_clearance;
  CHECK(clearance > 0.02);
  high.stand.resume_min_clearance = clearance + 0.005;
  WholeBodyController strict(high);
  CHECK(strict.Resume(s, nullptr).phase == StandPhase::kDoubleSupport);
  // A non-finite state: no decision (double support); Step answers it with the safe torque.
  FloatingBaseState bad = s;
  bad.joint_position[2] = std::numeric_limits<double>::quiet_NaN();
  wbc.Reset();
  CHECK(wbc.Resume(bad, nullptr).phase == StandPhase::kDoubleSupport);
  CHECK(wbc.Step(bad).safe_mode);
  // Only before the first Step (or after Reset).
  CHECK_FALSE(wbc.Step(s).safe_mode);
  CHECK_THROWS_AS(wbc.Resume(s, nullptr), std::logic_error);
  wbc.Reset();
  CHECK(wbc.Resume(s, nullptr).phase == StandPhase::kHold);
}

TEST_CASE("the hold's swing-leg posture weight acts in the hold only; absent, it is the posture weight",
          "[unit][wbc]") {
  stork::wbc::WbcConfig cfg = Config();
  cfg.weights.posture = 0.5;
  stork::wbc::WbcConfig same = cfg, light = cfg;
  same.weights.hold_swing_posture = cfg.weights.posture;  // cfg keeps the default -1: "= posture"
  light.weights.hold_swing_posture = 0.01;
  WholeBodyController a(cfg), b(same), c(light);
  const FloatingBaseState s0 = Stance(a.model());
  std::mt19937 rng(7);
  const double hold = a.stand().hold_start_time();
  int hold_ticks = 0, differing = 0;
  for (double t = 0.0; t < hold + 0.3; t += 0.007) {
    FloatingBaseState p = Perturbed(s0, rng, 0.3);
    SetTime(p, t);
    const auto& oa = a.Step(p);
    const auto& ob = b.Step(p);
    const auto& oc = c.Step(p);
    REQUIRE(oa.phase == oc.phase);
    bool differs = false;
    for (int j = 0; j < 10; ++j) {
      REQUIRE(oa.command.torque[j] == ob.command.torque[j]);  // bit for bit
      if (oa.command.torque[j] != oc.command.torque[j]) differs = true;
    }
    if (oa.phase != StandPhase::kHold) {
      REQUIRE_FALSE(differs);  // lift and before: the weight is not used
    } else {
      ++hold_ticks;
      if (differs) ++differing;
      // The posture rows are level 3's last ten, in joint order (left 0-4, right 5-9): the swing
      // leg's carry the hold weight, the stance leg's keep `posture`.
      const int n = c.task_rows(2);
      const Eigen::VectorXd w = c.task_weights(2).segment(n - 10, 10);
      const int sw = static_cast<int>(c.stand().swing());
      for (int j = 0; j < 10; ++j) {
        INFO("joint " << j << ", swing leg " << sw);
        CHECK(w[j] == (j / 5 == sw ? light.weights.hold_swing_posture : cfg.weights.posture));
      }
    }
  }
  REQUIRE(hold_ticks > 10);
  CHECK(differing == hold_ticks);
}

TEST_CASE("wbc config: hold_swing_posture is read and must be positive", "[unit][wbc]") {
  const std::string head = std::string("urdf: ") + STORK_URDF + "\n";
  const auto ok = stork::wbc::LoadWbcConfigString(head + "weights: {hold_swing_posture: 0.05}\n",
                                                  "wbc.yaml", "/");
  CHECK(ok.weights.hold_swing_posture == 0.05);
  CHECK(stork::wbc::LoadWbcConfigString(head, "wbc.yaml", "/").weights.hold_swing_posture < 0.0);
  try {
    (void)stork::wbc::LoadWbcConfigString(head + "weights: {hold_swing_posture: -0.1}\n", "wbc.yaml", "/");
    FAIL("a negative weight was accepted");
  } catch (const std::exception& e) {
    CHECK(std::string(e.what()).find("weights.hold_swing_posture") != std::string::npos);
  }
}
