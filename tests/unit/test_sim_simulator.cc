// The simulator core on the Stork biped: settled stance, commands, falls, disturbances,
// determinism.

#include <cmath>
#include <cstring>
#include <limits>
#include <vector>

#include <catch2/catch.hpp>

#include "alloc_counter.h"
#include "sim/simulator.h"

using namespace stork;
using namespace stork::sim;

namespace {

// The shipped config with ideal sensors: these tests check physics and exact sensor values.
SimConfig Config() {
  SimConfig cfg = LoadSimConfig(std::string(STORK_SOURCE_DIR) + "/deploy/config/sim.yaml");
  const std::uint32_t seed = cfg.sensors.seed;
  cfg.sensors = SensorConfig{};
  cfg.sensors.seed = seed;
  return cfg;
}

JointVector Hold(const Simulator& sim) {
  const SensorSample& s = sim.Sense();
  return StanceHoldTorque(sim.config().stance, s.joint_position, s.joint_velocity);
}

void HoldTicks(Simulator& sim, int ticks) {
  for (int k = 0; k < ticks; ++k) {
    const JointVector tau = Hold(sim);
    REQUIRE(sim.ApplyCommand(sim.tick(), tau.data(), kNumJoints).accepted());
    sim.Step();
  }
}

bool AllFinite(const GroundTruthSample& g) {
  return g.state.base_position.allFinite() && g.state.base_linear_velocity.allFinite() &&
         g.state.joint_position.allFinite() && g.state.joint_velocity.allFinite() &&
         g.com_position.allFinite();
}

}  // namespace

TEST_CASE("starts settled in double support and keeps the stance 2 s under a PD hold",
          "[integration][sim]") {
  Simulator sim(Config());
  const GroundTruthSample g0 = sim.Truth();
  CHECK(g0.stamp.tick == 0);
  CHECK(g0.com_position.z() == Approx(0.60).margin(0.02));
  CHECK(g0.state.base_linear_velocity.norm() == 0.0);
  const double weight = 45.0 * 9.81;
  for (int f = 0; f < kNumFeet; ++f) {
    CHECK(g0.foot_normal_force[f] == Approx(weight / 2).epsilon(0.05));
    CHECK(std::abs(g0.foot_position[f].z() - 0.05) < 2e-3);  // soles flat on the ground
    CHECK(g0.foot_orientation[f].angularDistance(Eigen::Quaterniond::Identity()) < 0.01);
  }
  // F/T sensors report the ground wrench on each foot in F; at rest they carry the weight.
  const SensorSample& s0 = sim.Sense();
  CHECK(s0.foot_wrench[0].force.z() + s0.foot_wrench[1].force.z() == Approx(weight).epsilon(0.01));
  CHECK(s0.imu_linear_acceleration.z() == Approx(9.81).margin(0.05));  // specific force at rest

  double max_motion = 0.0;
  for (int k = 0; k < 2000; ++k) {
    HoldTicks(sim, 1);
    max_motion = std::max(max_motion, (sim.Truth().com_position - g0.com_position).norm());
  }
  INFO("largest CoM motion " << max_motion << " m");
  CHECK(max_motion < 5e-3);
  CHECK(sim.Truth().alive);
  CHECK(sim.tick() == 2000);
  CHECK(sim.time() == Approx(2.0));
  CHECK(sim.Truth().fallback_ticks == 0);
}

TEST_CASE("the robot with zero torques falls and the verdict names the criterion",
          "[integration][sim]") {
  Simulator sim(Config());
  const double zero[kNumJoints] = {};
  for (int k = 0; k < 3000 && sim.verdict().alive; ++k) {
    sim.ApplyCommand(sim.tick(), zero, kNumJoints);
    sim.Step();
  }
  const Verdict& v = sim.verdict();
  INFO(v.Describe());
  REQUIRE_FALSE(v.alive);
  CHECK((v.failure == FailureReason::kBodyContact || v.failure == FailureReason::kTorsoTilt));
  const CriterionRecord& c = v.criteria[static_cast<int>(v.failure) - 1];
  CHECK(c.failed);
  CHECK(c.fail_value > c.limit);
  CHECK(v.Describe().find(ToString(v.failure)) != std::string::npos);
  CHECK_FALSE(sim.Truth().alive);
  CHECK(sim.Truth().failure == v.failure);
}

TEST_CASE("bad commands are rejected, counted and never integrated; torques are clipped",
          "[unit][sim]") {
  Simulator sim(Config());
  HoldTicks(sim, 5);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  JointVector tau = Hold(sim);

  tau[3] = nan;
  CommandResult r = sim.ApplyCommand(sim.tick(), tau.data(), kNumJoints);
  CHECK(r.status == CommandStatus::kRejectedNonFinite);
  sim.Step();  // falls back to damping
  CHECK(AllFinite(sim.Truth()));
  CHECK(sim.Sense().joint_torque.allFinite());
  CHECK(sim.Truth().rejected_commands == 1);
  CHECK(sim.Truth().fallback_ticks == 1);
  // The fallback is joint damping: -d * qd of the tick start, bounded.
  CHECK(sim.Sense().joint_torque.cwiseAbs().maxCoeff() < 50.0);

  tau = Hold(sim);
  CHECK(sim.ApplyCommand(sim.tick(), tau.data(), 9).status == CommandStatus::kRejectedWrongSize);
  CHECK(sim.ApplyCommand(sim.tick() - 1, tau.data(), kNumJoints).status ==
        CommandStatus::kRejectedOldTick);
  CHECK(sim.ApplyCommand(sim.tick() + 1, tau.data(), kNumJoints).status ==
        CommandStatus::kRejectedFutureTick);
  tau[0] = std::numeric_limits<double>::infinity();
  CHECK(sim.ApplyCommand(sim.tick(), tau.data(), kNumJoints).status ==
        CommandStatus::kRejectedNonFinite);
  CHECK(sim.Truth().rejected_commands == 5);
  tau = Hold(sim);
  CHECK(sim.ApplyCommand(sim.tick(), tau.data(), kNumJoints).accepted());
  CHECK(sim.ApplyCommand(sim.tick(), tau.data(), kNumJoints).status ==
        CommandStatus::kRejectedDuplicate);
  sim.Step();
  CHECK(sim.Truth().fallback_ticks == 1);
  CHECK(sim.Sense().joint_torque.isApprox(tau));

  // Clipping: one huge torque is clipped to its URDF effort limit and counted.
  tau = Hold(sim);
  tau[3] = 1e6;
  r = sim.ApplyCommand(sim.tick(), tau.data(), kNumJoints);
  CHECK(r.accepted());
  CHECK(r.clipped_joints == 1);
  CHECK(sim.Truth().clipped_commands == 1);
  sim.Step();
  CHECK(sim.Sense().joint_torque[3] == sim.effort_limits()[3]);
  CHECK(sim.effort_limits()[3] == 250.0);
  CHECK(AllFinite(sim.Truth()));
}

TEST_CASE("a command tick allocates nothing in ApplyCommand and Sense", "[unit][sim]") {
  Simulator sim(Config());
  HoldTicks(sim, 3);
  const JointVector tau = Hold(sim);
  std::size_t apply_allocs = 0, step_allocs = 0;
  {
    test::AllocationCounter c;
    sim.ApplyCommand(sim.tick(), tau.data(), kNumJoints);
    (void)sim.Sense();
    (void)sim.Truth();
    apply_allocs = c.count();
  }
  {
    test::AllocationCounter c;
    sim.Step();
    step_allocs = c.count();
  }
  WARN("allocations in one Step() (Simbody included): " << step_allocs);
  CHECK(apply_allocs == 0);
}

TEST_CASE("two runs of one scenario give bit-identical ground truth and sensors",
          "[integration][sim]") {
  SimConfig cfg = Config();
  cfg.sensors.encoder.std = 1e-4;
  cfg.sensors.gyro.std = 1e-3;
  cfg.sensors.foot_force.std = 1.0;
  auto run = [&cfg](std::vector<double>& out) {
    Simulator sim(cfg);
    PushSpec push;
    push.id = 7;
    push.force = 40.0;
    push.duration = 0.05;
    push.direction = Eigen::Vector3d(0, 1, 0);
    push.point = Eigen::Vector3d(0, 0, 0.2);
    for (int k = 0; k < 600; ++k) {
      if (k == 100) REQUIRE(sim.StartPush(push).state == DisturbanceState::kAccepted);
      const JointVector tau = Hold(sim);
      sim.ApplyCommand(sim.tick(), tau.data(), kNumJoints);
      sim.Step();
      const GroundTruthSample& g = sim.Truth();
      const SensorSample& s = sim.Sense();
      for (const double* p : {g.state.base_position.data(), g.com_position.data(),
                              g.centroidal_angular_momentum.data(), s.imu_angular_velocity.data(),
                              s.foot_wrench[0].force.data()}) {
        out.insert(out.end(), p, p + 3);
      }
      out.insert(out.end(), g.state.joint_velocity.data(), g.state.joint_velocity.data() + 10);
      out.insert(out.end(), s.joint_position.data(), s.joint_position.data() + 10);
    }
  };
  std::vector<double> a, b;
  run(a);
  run(b);
  REQUIRE(a.size() == b.size());
  CHECK(std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0);
}

TEST_CASE("a push delivers force x duration and is reported", "[integration][sim]") {
  Simulator sim(Config());
  HoldTicks(sim, 10);
  PushSpec bad;
  bad.force = -1.0;
  CHECK(sim.StartPush(bad).state == DisturbanceState::kRejected);
  bad.force = 10.0;
  bad.body = "no_such_link";
  const DisturbanceOutcome rej = sim.StartPush(bad);
  CHECK(rej.state == DisturbanceState::kRejected);
  CHECK(rej.message.find("no_such_link") != std::string::npos);

  PushSpec push;
  push.id = 3;
  push.force = 50.0;
  push.duration = 0.0125;  // not a whole number of ticks
  push.direction = Eigen::Vector3d(-1, 0, 0);
  push.body = "torso";
  push.point = Eigen::Vector3d(0.1, 0, 0.2);
  REQUIRE(sim.StartPush(push).state == DisturbanceState::kAccepted);
  std::optional<DisturbanceOutcome> done;
  for (int k = 0; k < 4000 && !done; ++k) {
    HoldTicks(sim, 1);
    done = sim.TakeFinishedDisturbance();
  }
  REQUIRE(done);
  CHECK(done->id == 3);
  CHECK(done->state == DisturbanceState::kDone);
  CHECK(done->impulse.x() == Approx(-50.0 * 0.0125).epsilon(1e-9));
  CHECK(done->impulse_norm == Approx(0.625).epsilon(1e-9));
  CHECK(done->contact_duration == Approx(0.0125).epsilon(1e-9));
  CHECK(done->peak_force == Approx(50.0));
  CHECK(done->survived);
  CHECK_FALSE(sim.TakeFinishedDisturbance());
}

TEST_CASE("the pendulum ball hits the torso from the front and the side", "[integration][sim]") {
  for (const BallFrom from : {BallFrom::kFront, BallFrom::kSide}) {
    Simulator sim(Config());
    BallSpec bad;
    bad.mass = -3.0;
    CHECK(sim.StartBall(bad).state == DisturbanceState::kRejected);
    bad.mass = std::numeric_limits<double>::quiet_NaN();
    CHECK(sim.StartBall(bad).message.find("mass") != std::string::npos);

    BallSpec ball;
    ball.id = 11;
    ball.mass = from == BallFrom::kFront ? 3.0 : 2.7;
    ball.drop_height = 0.05;
    ball.from = from;
    REQUIRE(sim.StartBall(ball).state == DisturbanceState::kAccepted);
    const double h = sim.config().ball.default_radius;
    (void)h;
    std::optional<DisturbanceOutcome> done;
    for (int k = 0; k < 6000 && !done; ++k) {
      HoldTicks(sim, 1);
      done = sim.TakeFinishedDisturbance();
    }
    REQUIRE(done);
    INFO("impulse " << done->impulse.transpose() << ", peak " << done->peak_force << " N, "
                    << done->contact_duration << " s, " << done->message);
    const double v_in = std::sqrt(2 * 9.81 * 0.05);
    const int axis = from == BallFrom::kFront ? 0 : 1;
    // The ball moves along -x (front) or -y (side): it pushes the robot that way, with an
    // impulse between m v (plastic) and 2 m v (elastic on a fixed wall).
    CHECK(done->impulse[axis] < 0.0);
    CHECK(done->impulse_norm > 0.5 * ball.mass * v_in);
    CHECK(done->impulse_norm < 2.0 * ball.mass * v_in);
    CHECK(std::abs(done->impulse[1 - axis]) < 0.2 * done->impulse_norm);
    CHECK(done->contact_duration > 0.0);
    CHECK(done->contact_duration < 0.1);
    CHECK(done->survived);
    CHECK(sim.BallPosition().z() < -50.0);  // caught after the hit
  }
}
