// The WBC restart of issue 6 ("SIGKILL of the WBC ... restarting the WBC resumes control"), closed
// loop without processes: the simulator core and the WBC core on the exact state (wbc-only, the
// shipped configs). A first controller brings the robot onto one foot and "dies" in the hold; the
// simulator then does what stork-sim's realtime safe mode does (sim/safe_mode.h, feedforward_hold:
// a PD hold of the joint angles at that moment with sim.yaml's stance gains, plus the last applied
// command's torques) for the time a supervisor restart takes; then a fresh
// controller (the restarted stork-wbc) takes over from the robot as it is:
//   - through WholeBodyController::Resume (what stork-wbc does): the hold at once, and seconds
//     later the robot is still on one foot (swing sole above the ground, torso upright);
//   - without it (the old start, the control case): the double-support start brings the swing
//     foot down, which the same check sees.
#include <array>
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>

#include <catch2/catch.hpp>

#include "sim/safe_mode.h"
#include "sim/sim_config.h"
#include "sim/simulator.h"
#include "whole_body_controller.h"

namespace {

namespace sim = stork::sim;
namespace wbc = stork::wbc;

const std::string kConfigDir = STORK_SOURCE_DIR "/deploy/config";

constexpr double kKillTime = 4.5;     // the first controller's last tick [s] (hold from ~3 s)
constexpr double kSafeTime = 2.5;     // safe mode until the restart (slowest measured restart: 2.3 s) [s]
constexpr double kResumedTime = 4.0;  // the restarted controller runs this long [s]

struct AfterRestart {
  wbc::ResumeDecision decision;
  double min_swing_clearance = 1e9;  ///< lowest right-sole height above the ground [m]
  double min_safe_clearance = 1e9;   ///< ... during the safe mode [m]
  double max_torso_tilt = 0.0;       ///< [rad]
  double final_swing_clearance = 0.0;
  double final_com_height = 0.0;
  int non_hold_ticks = 0;  ///< ticks the restarted controller was not in the hold
  int safe_ticks = 0;
};

/// Sole height of foot f above the ground (the lowest point of its sole box; the foot frame sits
/// sole_depth above the sole).
double SoleClearance(const sim::GroundTruthSample& gt, int f, const wbc::ContactConfig& c) {
  const Eigen::Matrix3d R = gt.foot_orientation[f].toRotationMatrix();
  double lowest = 1e9;
  for (const double dx : {-0.5, 0.5}) {
    for (const double dy : {-0.5, 0.5}) {
      const Eigen::Vector3d corner =
          gt.foot_position[f] +
          R * Eigen::Vector3d(c.sole_centre_x + dx * c.sole_length, dy * c.sole_width, -c.sole_depth);
      lowest = std::min(lowest, corner.z());
    }
  }
  return lowest;
}

AfterRestart Run(bool resume) {
  const sim::SimConfig sc = sim::LoadSimConfig(kConfigDir + "/sim.yaml");
  wbc::WbcConfig wc = wbc::LoadWbcConfig(kConfigDir + "/wbc.yaml");
  wc.scheme = wbc::Scheme::kWbcOnly;
  sim::Simulator simulator(sc);
  const double dt = sc.control_period;
  const auto ticks = [&](double t) { return static_cast<int>(std::lround(t / dt)); };
  const auto state = [&] {
    stork::FloatingBaseState s = simulator.Truth().state;
    s.stamp = simulator.Truth().stamp;
    return s;
  };

  const int swing = static_cast<int>(wc.stand.stance == stork::Foot::kLeft ? stork::Foot::kRight
                                                                           : stork::Foot::kLeft);
  auto first = std::make_unique<wbc::WholeBodyController>(wc);
  stork::JointVector last_tau = stork::JointVector::Zero();
  for (int k = 0; k < ticks(kKillTime); ++k) {
    const wbc::WbcOutput& out = first->Step(state());
    REQUIRE(simulator.ApplyCommand(out.command).accepted());
    last_tau = simulator.applied_torque();
    simulator.Step();
  }
  REQUIRE(first->output().phase == wbc::StandPhase::kHold);
  first.reset();  // SIGKILL

  // stork-sim's safe mode, from the joint angles when it began.
  AfterRestart r;
  const stork::JointVector q_hold = simulator.Truth().state.joint_position;
  const sim::SafeModeGains gains = sim::SafeModeGainsOf(sc);
  for (int k = 0; k < ticks(kSafeTime); ++k) {
    const stork::SensorSample& s = simulator.Sense();
    const stork::JointVector tau =
        sim::SafeModeTorque(sim::SafeMode::kFeedforwardHold, gains, q_hold, s.joint_position, s.joint_velocity,
                            &last_tau, static_cast<std::uint64_t>(k));
    REQUIRE(simulator.ApplyCommand(simulator.tick(), tau.data(), tau.size()).accepted());
    simulator.Step();
    r.min_safe_clearance = std::min(r.min_safe_clearance, SoleClearance(simulator.Truth(), swing, wc.contact));
  }

  wbc::WholeBodyController restarted(wc);
  if (resume) {
    // The estimator's contact flags: the F/T normal force above its on-threshold (estimator.yaml).
    std::array<bool, stork::kNumFeet> contact{};
    for (int f = 0; f < stork::kNumFeet; ++f) {
      contact[f] = simulator.Sense().foot_wrench[f].force.z() > 40.0;
    }
    r.decision = restarted.Resume(state(), &contact);
  }
  for (int k = 0; k < ticks(kResumedTime); ++k) {
    const wbc::WbcOutput& out = restarted.Step(state());
    if (out.phase != wbc::StandPhase::kHold) ++r.non_hold_ticks;
    if (out.safe_mode) ++r.safe_ticks;
    REQUIRE(out.command.torque.allFinite());
    simulator.ApplyCommand(out.command);
    simulator.Step();
    const sim::GroundTruthSample& gt = simulator.Truth();
    r.min_swing_clearance = std::min(r.min_swing_clearance, SoleClearance(gt, swing, wc.contact));
    r.max_torso_tilt = std::max(r.max_torso_tilt, gt.torso_tilt);
  }
  r.final_swing_clearance = SoleClearance(simulator.Truth(), swing, wc.contact);
  r.final_com_height = simulator.Truth().com_position.z();
  return r;
}

}  // namespace

TEST_CASE("wbc resume: a restarted WBC resumes the one-foot hold after the simulator's safe mode and keeps the "
          "robot on one foot, where the old double-support start puts the swing foot down",
          "[integration][wbc][resume]") {
  const AfterRestart resumed = Run(true);
  INFO("resume: " << resumed.decision.assessment.reason << ", swing clearance at the restart "
                  << resumed.decision.assessment.swing_clearance << " m");
  CHECK(resumed.decision.phase == wbc::StandPhase::kHold);
  // The feedforward hold keeps the swing foot up through the 2.5 s (its sole ~0.12 m up at the kill).
  CHECK(resumed.min_safe_clearance > 0.06);
  CHECK(resumed.non_hold_ticks == 0);
  CHECK(resumed.safe_ticks == 0);
  // On one foot throughout the 4 s: the swing sole never lower than 2 cm, the torso upright.
  CHECK(resumed.min_swing_clearance > 0.02);
  CHECK(resumed.final_swing_clearance > 0.02);
  CHECK(resumed.max_torso_tilt < 0.35);
  CHECK(resumed.final_com_height > 0.5);

  const AfterRestart plain = Run(false);
  INFO("plain start: min swing clearance " << plain.min_swing_clearance << " m, max tilt "
                                           << plain.max_torso_tilt << " rad");
  // The control case: the same check fails for the old start (the swing foot comes down).
  CHECK(plain.min_swing_clearance < 0.01);
  std::printf("restart after %.1f s of the feedforward hold (swing sole >= %.3f m in it): resumed: swing "
              "sole >= %.3f m, tilt <= %.3f rad, CoM %.3f m; double-support start: swing sole down to "
              "%.3f m, tilt up to %.3f rad\n",
              kSafeTime, resumed.min_safe_clearance, resumed.min_swing_clearance, resumed.max_torso_tilt,
              resumed.final_com_height, plain.min_swing_clearance, plain.max_torso_tilt);
}
