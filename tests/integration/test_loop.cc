// Integration tests of the in-process loop (sim core -> estimator -> planner -> WBC core).
#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include <catch2/catch.hpp>

#include "in_process_loop.h"

namespace {

stork::loop::LoopOptions Options(stork::wbc::Scheme scheme, double duration) {
  stork::loop::LoopOptions o;
  o.config_dir = STORK_SOURCE_DIR "/deploy/config";
  o.scheme = scheme;
  o.duration = duration;
  return o;
}

}  // namespace

TEST_CASE("the loop is deterministic: two runs give identical command streams", "[integration][loop]") {
  const stork::loop::LoopOptions o = Options(stork::wbc::Scheme::kTpmpc, 1.5);
  stork::loop::InProcessLoop a(o), b(o);
  a.set_record_commands(true);
  b.set_record_commands(true);
  a.Run();
  b.Run();
  REQUIRE(a.commands().size() == b.commands().size());
  REQUIRE(!a.commands().empty());
  for (std::size_t k = 0; k < a.commands().size(); ++k) {
    INFO("tick " << k);
    REQUIRE((a.commands()[k].array() == b.commands()[k].array()).all());
  }
}

// One-foot stance (issue 4, item 1): on one foot within 5 s, then held with the horizontal CoM
// within 5 mm of its target (relative to the stance foot, from 1 s into the hold) under both
// schemes. With the Kalman filter on noisy sensors (the case) 35 s simulated, so the hold
// is >= 30 s (~6 s wall per scheme on an idle machine); with perfect state 12 s.
void CheckStance(bool kf) {
  const double kDuration = kf ? 35.0 : 12.0;
  for (const auto scheme : {stork::wbc::Scheme::kWbcOnly, stork::wbc::Scheme::kTpmpc}) {
    stork::loop::LoopOptions o = Options(scheme, kDuration);
    o.kalman_filter = kf;
    stork::loop::InProcessLoop loop(o);
    const stork::loop::LoopSummary s = loop.Run();
    INFO("scheme " << stork::wbc::ToString(scheme) << (kf ? ", kf" : ", perfect") << ": "
                   << s.ToJson());
    CHECK(s.survived);
    CHECK(s.one_foot_time >= 0.0);
    CHECK(s.one_foot_time <= 5.0);
    CHECK(s.hold_time >= kDuration - 5.0);  // >= 30 s with the KF
    CHECK(s.max_com_error_hold_xy <= 0.005);
  }
}

TEST_CASE("one-foot stance with perfect state: reached within 5 s, CoM within 5 mm",
          "[integration][loop]") {
  CheckStance(false);
}

TEST_CASE("one-foot stance with the KF on noisy sensors: reached within 5 s, held 30 s, CoM within 5 mm",
          "[integration][loop]") {
  CheckStance(true);
}

namespace {
stork::loop::LoopSummary Ball(stork::wbc::Scheme scheme, stork::sim::BallFrom from, double mass) {
  stork::loop::LoopOptions o = Options(scheme, 8.0);
  o.ball = true;
  o.ball_mass = mass;
  o.ball_from = from;
  o.hit_time = 4.0;
  stork::loop::InProcessLoop loop(o);
  return loop.Run();
}
}  // namespace

// Ball limits, perfect state (docs/wbc.md "Ball limits", grids after the hold's swing-leg posture
// weight and the 1 rad torso-tilt limit): front, tpmpc survives every mass up to 6.025 kg and fails
// from 6.05 kg; wbc-only survives up to 5.80 kg, then mixed (fails 5.825, survives 5.85-5.875 and
// 5.906), fails every mass from 5.90 kg on a 0.025 kg grid; side, tpmpc survives up to 2.28 kg
// (0.01 kg grid; 2.29 fails, a bisection found 2.291 surviving: the edge is not sharp), wbc-only up
// to 2.22 kg; both fall by stance_tipped / stance_slipped. The window masses sit >= 0.3 kg inside
// both limits. 8 s simulated per run.
TEST_CASE("front ball: both schemes survive 5.2 kg and fail 6.4 kg", "[integration][loop]") {
  for (stork::wbc::Scheme scheme : {stork::wbc::Scheme::kTpmpc, stork::wbc::Scheme::kWbcOnly}) {
    const stork::loop::LoopSummary ok = Ball(scheme, stork::sim::BallFrom::kFront, 5.2);
    const stork::loop::LoopSummary bad = Ball(scheme, stork::sim::BallFrom::kFront, 6.4);
    INFO("survive: " << ok.ToJson() << "fail: " << bad.ToJson());
    CHECK(ok.impulse > 16.5);
    CHECK(ok.survived);
    // Recovered by the documented definition (CoM speed and distance to where it settles).
    CHECK(ok.recovery_time > 0.0);
    CHECK(ok.recovery_time < 3.0);
    CHECK(!bad.survived);
    // A fall after the hit, from the one-foot stance.
    CHECK(bad.one_foot_time >= 0.0);
    CHECK(bad.failure_time > bad.contact_time);
  }
}

// The paper's finding (section 4.2): in both directions a ball that wbc-only does not survive and
// tpmpc does. The masses sit in the middle of the bands that only tpmpc survives (front
// 5.925-6.025 kg, side 2.23-2.28 kg): the bands are thin (docs/wbc.md), so this fails on any change
// that takes TP-MPC's lead away, which is what it is for.
TEST_CASE("the paper's finding: tpmpc survives a front 5.975 kg and a side 2.25 kg ball, wbc-only does not",
          "[integration][loop]") {
  struct Hit {
    stork::sim::BallFrom from;
    double mass;
  };
  for (const Hit& h : {Hit{stork::sim::BallFrom::kFront, 5.975}, Hit{stork::sim::BallFrom::kSide, 2.25}}) {
    const stork::loop::LoopSummary mpc = Ball(stork::wbc::Scheme::kTpmpc, h.from, h.mass);
    const stork::loop::LoopSummary only = Ball(stork::wbc::Scheme::kWbcOnly, h.from, h.mass);
    INFO("tpmpc: " << mpc.ToJson() << "wbc-only: " << only.ToJson());
    CHECK(mpc.survived);
    CHECK(mpc.recovery_time > 0.0);
    CHECK(!only.survived);
    // A fall after the hit, from the one-foot stance, not a failure to stand.
    CHECK(only.one_foot_time >= 0.0);
    CHECK(only.contact_time > 0.0);
    CHECK(only.failure_time > only.contact_time);
    CHECK(mpc.impulse == Approx(only.impulse).epsilon(0.01));
  }
}

TEST_CASE("side ball: both schemes survive 1.9 kg and fail 2.6 kg", "[integration][loop]") {
  for (stork::wbc::Scheme scheme : {stork::wbc::Scheme::kTpmpc, stork::wbc::Scheme::kWbcOnly}) {
    const stork::loop::LoopSummary ok = Ball(scheme, stork::sim::BallFrom::kSide, 1.9);
    const stork::loop::LoopSummary bad = Ball(scheme, stork::sim::BallFrom::kSide, 2.6);
    INFO("survive: " << ok.ToJson() << "fail: " << bad.ToJson());
    CHECK(ok.impulse > 6.5);
    CHECK(ok.survived);
    CHECK(ok.recovery_time > 0.0);
    CHECK(!bad.survived);
    // A fall after the hit, from the one-foot stance.
    CHECK(bad.one_foot_time >= 0.0);
    CHECK(bad.failure_time > bad.contact_time);
  }
}

TEST_CASE("recovery time: speed and distance to the settled CoM, not to the pre-hit CoM",
          "[integration][loop]") {
  // A CoM that decays exponentially (tau 0.3 s) from a 5 cm excursion to a point 3 cm from where it
  // started: it never comes back within 1 cm of the pre-hit position, yet it settles; the
  // recovery time is where both the speed and the distance to the settled point stay inside.
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> jitter(-1e-4, 1e-4);
  const double tau = 0.3, t_c = 1.0, a = 0.02;
  std::vector<stork::loop::RecoverySample> v;
  for (int k = 0; k <= 3000; ++k) {
    stork::loop::RecoverySample r;
    r.t = t_c + 1e-3 * k;
    const double e = std::exp(-(r.t - t_c) / tau);
    r.com = Eigen::Vector2d(-0.03 - a * e + jitter(rng), 0.0);
    r.com_velocity = Eigen::Vector2d(a / tau * e, 0.0);
    v.push_back(r);
  }
  // Distance a e < 5 mm from t = tau ln(a / 0.005); speed a/tau e < 0.05 from tau ln(a / (0.05 tau)).
  const double expected = std::max(tau * std::log(a / stork::loop::kRecoveryDistance),
                                   tau * std::log(a / (stork::loop::kRecoverySpeed * tau)));
  const double rt = stork::loop::RecoveryTime(v, t_c);
  CHECK(std::abs(rt - expected) < 0.01);
  // Not settled at the end (still moving): no recovery time.
  v.back().com_velocity.x() = 0.2;
  CHECK(stork::loop::RecoveryTime(v, t_c) < 0.0);
  // Too short after contact to tell.
  std::vector<stork::loop::RecoverySample> shortrun(v.begin(), v.begin() + 300);
  CHECK(stork::loop::RecoveryTime(shortrun, t_c) < 0.0);
}

// Command gaps (a stalled controller CPU, LoopOptions::command_gaps): the simulator's safe mode
// (sim/safe_mode.h) as stork-sim applies it in realtime mode. In the hold, 200 ticks without the
// controllers: the feedforward hold (the last command's torques on top of the PD hold) keeps the
// swing foot where it was; the PD hold alone lets it sag. True swing-foot height from the
// simulator at the gap's first tick and at its end.
TEST_CASE("command gaps: through 200 ticks in the hold the feedforward hold keeps the swing foot up, "
          "the PD hold alone lets it sag", "[integration][loop]") {
  const auto swing_height = [](double duration, std::optional<stork::sim::SafeMode> mode) {
    stork::loop::LoopOptions o = Options(stork::wbc::Scheme::kTpmpc, duration);
    if (mode) {
      o.safe_mode = *mode;
      o.command_gaps.push_back({6.0, 200, 3});
    }
    stork::loop::InProcessLoop loop(o);
    const stork::loop::LoopSummary s = loop.Run();
    INFO(s.ToJson());
    REQUIRE(s.survived);
    CHECK(s.gap_ticks == (mode ? 200u : 0u));
    const int sw = 1 - static_cast<int>(stork::wbc::LoadWbcConfig(o.config_dir + "/wbc.yaml").stand.stance);
    return loop.simulator().Truth().foot_position[static_cast<std::size_t>(sw)].z();
  };
  const double z0 = swing_height(6.0, std::nullopt);
  const double z_ff = swing_height(6.2, stork::sim::SafeMode::kFeedforwardHold);
  const double z_pd = swing_height(6.2, stork::sim::SafeMode::kHold);
  INFO("swing foot frame height: at the gap " << z0 << " m, after it " << z_ff << " m (feedforward hold), "
                                              << z_pd << " m (PD hold)");
  CHECK(z0 > 0.1);  // on one foot, the swing foot up
  CHECK(std::abs(z_ff - z0) < 0.003);
  CHECK(z0 - z_pd > 0.01);
}

// In the lift the swing sole is only millimetres above the ground for ~0.6 s and the CoM sits over
// the stance sole's inner edge (docs/realtime.md "The realtime stance test and the machine's
// stalls"), so stalls of the controllers there can let the robot down. Seeded patterns of short
// stalls (3-25 ticks, exponentially spaced with mean 0.15 s, over t = 1.5-3.5 s: the machine's
// vCPU stalls, compressed), each run with the simulator's defaults (kDefaultCommandHoldTicks of
// the last command, then the feedforward hold with its PD gains ramped in) and with session 6's
// settings (3 ticks, then the full-gain feedforward hold). `deploy/stork experiment stalls` runs
// the same comparison on more patterns (docs/realtime.md "Safe mode").
std::vector<stork::loop::CommandGap> StallPattern(unsigned seed) {
  std::mt19937 rng(seed);
  std::exponential_distribution<double> spacing(1.0 / 0.15);
  std::uniform_int_distribution<int> length(3, 25);
  std::vector<stork::loop::CommandGap> gaps;
  for (double t = 1.5 + spacing(rng); t < 3.5; t += spacing(rng)) {
    const int n = length(rng);
    gaps.push_back({std::round(t * 1000.0) / 1000.0, n});
    t += n * 1e-3 + 0.002;  // the next stall after at least 2 controller ticks
  }
  return gaps;
}

TEST_CASE("command gaps: short stalls in the lift - the default command hold and ramped feedforward "
          "hold survive more patterns than session 6's 3-tick hold (Kalman filter)",
          "[integration][loop]") {
  constexpr unsigned kPatterns = 10;
  int survived_default = 0, survived_old = 0;
  for (unsigned seed = 1; seed <= kPatterns; ++seed) {
    for (const bool old : {false, true}) {
      stork::loop::LoopOptions o = Options(stork::wbc::Scheme::kTpmpc, 4.0);
      o.kalman_filter = true;
      o.command_gaps = StallPattern(seed);
      if (old) {
        for (auto& g : o.command_gaps) g.hold_ticks = 3;
        o.safe_mode_ramp_ticks = 0;
      }
      stork::loop::InProcessLoop loop(o);
      const stork::loop::LoopSummary s = loop.Run();
      (old ? survived_old : survived_default) += s.survived ? 1 : 0;
      std::printf("stall pattern %u (%zu stalls, %llu ticks), %s: %s %s\n", seed, o.command_gaps.size(),
                  static_cast<unsigned long long>(s.gap_ticks), old ? "3-tick hold, no ramp" : "defaults",
                  s.survived ? "survived" : "failed", s.failure.c_str());
    }
  }
  std::printf("short stalls in the lift: %d of %u survived with the defaults, %d with session 6's hold\n",
              survived_default, kPatterns, survived_old);
  std::fflush(stdout);
  CHECK(survived_default >= 8);
  CHECK(survived_default > survived_old);
}

// A single 40-tick stall early in the lift (the swing sole millimetres above the ground): ridden
// through by the default feedforward hold; the PD hold alone (no gravity compensation) after 3 ticks
// lets the swing foot down.
TEST_CASE("command gaps: a 40-tick stall early in the lift is survived with the feedforward hold, not "
          "the PD hold alone (Kalman filter)",
          "[integration][loop]") {
  int pd_failures = 0;
  for (const double t : {1.9, 2.1, 2.3}) {
    for (const auto mode : {stork::sim::SafeMode::kFeedforwardHold, stork::sim::SafeMode::kHold}) {
      stork::loop::LoopOptions o = Options(stork::wbc::Scheme::kTpmpc, 4.0);
      o.kalman_filter = true;
      o.safe_mode = mode;
      o.command_gaps.push_back({t, 40});
      if (mode == stork::sim::SafeMode::kHold) o.command_gaps.back().hold_ticks = 3;
      stork::loop::InProcessLoop loop(o);
      const stork::loop::LoopSummary s = loop.Run();
      INFO("gap at " << t << " s, " << stork::sim::ToString(mode) << ": " << s.ToJson());
      if (mode == stork::sim::SafeMode::kFeedforwardHold) {
        CHECK(s.survived);
        CHECK(s.one_foot_time <= 5.0);
      } else if (!s.survived) {
        ++pd_failures;
      }
    }
  }
  CHECK(pd_failures >= 2);
}

// The tick structure of a gap, from the torques given to the simulator: the last command
// (clipped) for hold_ticks ticks, then the safe mode's torque (its PD terms on top of that command),
// then the controllers' commands again; the check fails if the hold were one tick longer or shorter.
TEST_CASE("command gaps: hold_ticks of the last command, then the safe mode, then the controllers",
          "[integration][loop]") {
  stork::loop::LoopOptions o = Options(stork::wbc::Scheme::kTpmpc, 2.2);
  o.command_gaps = {{2.0, 40, 3}};
  stork::loop::InProcessLoop loop(o);
  loop.set_record_commands(true);
  const stork::loop::LoopSummary s = loop.Run();
  REQUIRE(loop.commands().size() == 2200u);
  CHECK(s.gap_ticks == 40u);
  const std::size_t g = 2000;
  const stork::JointVector& lim = loop.simulator().effort_limits();
  const stork::JointVector last = loop.commands()[g - 1].cwiseMax(-lim).cwiseMin(lim);
  for (std::size_t k = g; k < g + 3; ++k) {
    INFO("tick " << k);
    CHECK((loop.commands()[k].array() == last.array()).all());
  }
  // From the 4th tick: PD terms about the angles at that tick (-kd qd there, then kp (q0 - q) too).
  for (std::size_t k = g + 3; k < g + 40; ++k) {
    INFO("tick " << k);
    CHECK_FALSE((loop.commands()[k].array() == last.array()).all());
    CHECK((loop.commands()[k] - last).cwiseAbs().maxCoeff() < 50.0);  // a hold, not a jump
  }
  CHECK_FALSE((loop.commands()[g + 40].array() == loop.commands()[g + 39].array()).all());
}

TEST_CASE("command gaps: gaps out of order, back to back, before tick 1 or past the run are refused",
          "[integration][loop]") {
  using stork::loop::CommandGap;
  using stork::loop::CommandGapError;
  using stork::loop::ValidateCommandGaps;
  const double dt = 1e-3;
  CHECK_NOTHROW(ValidateCommandGaps({{0.001, 10, 3}, {0.012, 5, 3}, {0.995, 5, 0}}, dt, 1.0));
  CHECK_THROWS_AS(ValidateCommandGaps({{0.0, 10, 3}}, dt, 1.0), CommandGapError);          // no command yet
  CHECK_THROWS_AS(ValidateCommandGaps({{0.5, 10, 3}, {0.51, 5, 3}}, dt, 1.0), CommandGapError);  // back to back
  CHECK_THROWS_AS(ValidateCommandGaps({{0.5, 10, 3}, {0.4, 5, 3}}, dt, 1.0), CommandGapError);   // out of order
  CHECK_THROWS_AS(ValidateCommandGaps({{0.996, 5, 3}}, dt, 1.0), CommandGapError);         // past the end
  CHECK_THROWS_AS(ValidateCommandGaps({{0.5, 0, 3}}, dt, 1.0), CommandGapError);
  CHECK_THROWS_AS(ValidateCommandGaps({{0.5, 5, -1}}, dt, 1.0), CommandGapError);
  CHECK_THROWS_AS(ValidateCommandGaps({{std::nan(""), 5, 3}}, dt, 1.0), CommandGapError);
}

TEST_CASE("command gaps: runs with the same gaps give identical command streams", "[integration][loop]") {
  stork::loop::LoopOptions o = Options(stork::wbc::Scheme::kTpmpc, 2.5);
  o.kalman_filter = true;
  o.command_gaps = {{1.0, 25, 3}, {2.0, 40, 3}};
  stork::loop::InProcessLoop a(o), b(o);
  a.set_record_commands(true);
  b.set_record_commands(true);
  const stork::loop::LoopSummary sa = a.Run();
  b.Run();
  CHECK(sa.gap_ticks == 65u);
  REQUIRE(a.commands().size() == b.commands().size());
  REQUIRE(a.commands().size() == 2500u);
  for (std::size_t k = 0; k < a.commands().size(); ++k) {
    INFO("tick " << k);
    REQUIRE((a.commands()[k].array() == b.commands()[k].array()).all());
  }
}
