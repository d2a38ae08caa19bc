// The survival evaluation as pure logic: one-foot phase detection, each criterion, first failure.

#include <catch2/catch.hpp>

#include "sim/survival.h"

using namespace stork::sim;

namespace {
SurvivalInput Standing(double t) {
  SurvivalInput in;
  in.time = t;
  in.normal_force = {220.0, 220.0};
  in.sole_position = {Eigen::Vector3d(0.02, 0.1, 0), Eigen::Vector3d(0.02, -0.1, 0)};
  in.lowest_body_point = 0.3;
  in.com = Eigen::Vector3d(0.02, 0, 0.6);
  return in;
}
// Left foot lifted at t = 0.1 s, right foot carries the robot.
SurvivalMonitor OnRightFoot(const SurvivalConfig& c, double& t) {
  SurvivalMonitor m(c);
  for (t = 0.0; t < 0.2; t += 1e-3) {
    SurvivalInput in = Standing(t);
    if (t >= 0.1) in.normal_force = {0.0, 440.0};
    m.Update(in);
  }
  return m;
}
}  // namespace

TEST_CASE("one-foot phase starts after the foot stays unloaded for liftoff_time", "[unit][sim]") {
  SurvivalConfig c;
  double t = 0;
  SurvivalMonitor m = OnRightFoot(c, t);
  CHECK(m.one_foot_phase());
  CHECK(m.stance_foot() == 1);
  CHECK(m.verdict().alive);
}

TEST_CASE("swing touchdown after lift-off is the named failure", "[unit][sim]") {
  SurvivalConfig c;
  double t = 0;
  SurvivalMonitor m = OnRightFoot(c, t);
  SurvivalInput in = Standing(t);
  in.normal_force = {30.0, 410.0};
  m.Update(in);
  // A later torso tilt does not replace the first failure.
  in.time += 1e-3;
  in.torso_tilt = c.torso_tilt_limit + 0.1;
  m.Update(in);
  CHECK_FALSE(m.verdict().alive);
  CHECK(m.verdict().failure == FailureReason::kSwingTouchdown);
  CHECK(m.verdict().criteria[static_cast<int>(FailureReason::kTorsoTilt) - 1].failed);
}

TEST_CASE("the failure's description gives the value at the failure, not the last one", "[unit][sim]") {
  SurvivalConfig c;
  double t = 0;
  SurvivalMonitor m = OnRightFoot(c, t);
  SurvivalInput in = Standing(t);
  in.normal_force = {30.0, 410.0};  // swing touchdown with 30 N ...
  m.Update(in);
  in.time += 1e-3;
  in.normal_force = {0.0, 440.0};  // ... and the foot up again
  m.Update(in);
  const CriterionRecord& r = m.verdict().criteria[static_cast<int>(FailureReason::kSwingTouchdown) - 1];
  CHECK(r.value == 0.0);
  CHECK(r.fail_value == 30.0);
  INFO(m.verdict().Describe());
  CHECK(m.verdict().Describe().find("(30 > 20)") != std::string::npos);
}

TEST_CASE("stance slip, stance tilt and body contact are detected", "[unit][sim]") {
  SurvivalConfig c;
  double t = 0;
  SurvivalMonitor slip = OnRightFoot(c, t);
  SurvivalInput in = Standing(t);
  in.normal_force = {0.0, 440.0};
  in.sole_position[1].x() += 0.03;
  slip.Update(in);
  CHECK(slip.verdict().failure == FailureReason::kStanceSlipped);
  CHECK(slip.stance_slip() == Approx(0.03));

  SurvivalMonitor tip = OnRightFoot(c, t);
  in = Standing(t);
  in.normal_force = {0.0, 440.0};
  in.sole_tilt[1] = 0.2;
  tip.Update(in);
  CHECK(tip.verdict().failure == FailureReason::kStanceTipped);

  SurvivalMonitor body(c);
  in = Standing(0.0);
  in.lowest_body_point = -0.001;
  body.Update(in);
  CHECK(body.verdict().failure == FailureReason::kBodyContact);
}

TEST_CASE("the CoM must be back near its pre-hit position when the window ends", "[unit][sim]") {
  SurvivalConfig c;
  c.com_recovery_time = 1.0;
  for (const double final_offset : {0.01, 0.10}) {
    SurvivalMonitor m(c);
    m.Update(Standing(0.0));
    m.MarkHit(0.0, Standing(0.0).com);
    for (double t = 1e-3; t < 1.5; t += 1e-3) {
      SurvivalInput in = Standing(t);
      in.com.x() += t < 0.5 ? 0.2 * t : final_offset;  // pushed away, then settles
      m.Update(in);
    }
    CHECK(m.recovery_window_over(1.5));
    CHECK(m.verdict().alive == (final_offset < c.com_recovery_tolerance));
    if (!m.verdict().alive) CHECK(m.verdict().failure == FailureReason::kComNotRecovered);
  }
}
