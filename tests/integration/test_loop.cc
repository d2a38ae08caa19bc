// Integration tests of the in-process loop (sim core -> estimator -> planner -> WBC core).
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

// The paper's finding (sec. 4.2.1, 4.3) for the front ball, perfect state: a 4.5 kg ball that the
// TP-MPC scheme survives and the WBC-only scheme does not (bisections in docs/wbc.md: wbc-only
// survives 4.31 kg, fails 4.4 and 4.5 kg by swing touchdown; tpmpc survives 4.4-4.56 kg, fails
// 4.69 kg). 8 s simulated per scheme, about 5 s wall each.
TEST_CASE("tpmpc survives a front ball that wbc-only does not", "[integration][loop]") {
  auto run = [](stork::wbc::Scheme scheme) {
    stork::loop::LoopOptions o = Options(scheme, 8.0);
    o.ball = true;
    o.ball_mass = 4.5;
    o.ball_from = stork::sim::BallFrom::kFront;
    o.hit_time = 4.0;
    stork::loop::InProcessLoop loop(o);
    return loop.Run();
  };
  const stork::loop::LoopSummary tp = run(stork::wbc::Scheme::kTpmpc);
  const stork::loop::LoopSummary wo = run(stork::wbc::Scheme::kWbcOnly);
  INFO("tpmpc: " << tp.ToJson() << "wbc-only: " << wo.ToJson());
  CHECK(tp.impulse > 14.0);
  CHECK(tp.survived);
  CHECK(!wo.survived);
}

// The same for the side ball (issue 4, item 2, side direction), perfect state: 1.2 kg lies between
// the two schemes' limits. Bisections (docs/wbc.md, sim of commit 5e6566c, tol 0.05 kg): tpmpc
// survives 1.228 kg and fails 1.270 kg (stance_slipped); wbc-only survives 1.144 kg and fails
// 1.186 and 1.228 kg (swing_touchdown). The window is thin (tpmpc margin ~0.03 kg, wbc-only
// ~0.015 kg): a change of the simulator or the gains may close it, which this test is there to
// show. 8 s simulated per scheme.
TEST_CASE("tpmpc survives a side ball that wbc-only does not", "[integration][loop]") {
  auto run = [](stork::wbc::Scheme scheme) {
    stork::loop::LoopOptions o = Options(scheme, 8.0);
    o.ball = true;
    o.ball_mass = 1.2;
    o.ball_from = stork::sim::BallFrom::kSide;
    o.hit_time = 4.0;
    stork::loop::InProcessLoop loop(o);
    return loop.Run();
  };
  const stork::loop::LoopSummary tp = run(stork::wbc::Scheme::kTpmpc);
  const stork::loop::LoopSummary wo = run(stork::wbc::Scheme::kWbcOnly);
  INFO("tpmpc: " << tp.ToJson() << "wbc-only: " << wo.ToJson());
  CHECK(tp.impulse > 4.0);
  CHECK(tp.survived);
  CHECK(!wo.survived);
  CHECK(wo.failure != "no_one_foot_stance");
}
