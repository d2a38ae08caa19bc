// The estimator on the simulator core's sensor samples, in process: the robot stands in double
// support under a joint PD hold computed here from the encoders, sensor noise on (the shipped
// deploy/config/sim.yaml), and is hit mid-run. Against Simulator::Truth() over the whole run,
// impact included: base-velocity RMSE <= 0.05 m/s and CoM position error <= 1 cm (issue 4, item 4).

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include <catch2/catch.hpp>

#include "estimator.h"
#include "estimator_config.h"
#include "model/model.h"
#include "sim/sim_config.h"
#include "sim/simulator.h"
#include "types/robot_types.h"

namespace {

namespace est = stork::estimator;
namespace sim = stork::sim;

constexpr double kVelocityRmseLimit = 0.05;  // [m/s]
constexpr double kComErrorLimit = 0.01;      // [m]

// Sensor noise of the run: the shipped sim.yaml's if it has any, else this set (a small robot's
// sensors: 17-bit encoders, differentiated joint rates, a MEMS IMU with a little bias, F/T).
sim::SimConfig LoadSim() {
  const std::string path = STORK_SOURCE_DIR "/deploy/config/sim.yaml";
  REQUIRE(std::filesystem::exists(path));
  sim::SimConfig c = sim::LoadSimConfig(path);
  sim::SensorConfig& s = c.sensors;
  const double total = s.encoder.std + s.joint_velocity.std + s.imu_orientation.std + s.gyro.std +
                       s.accelerometer.std + s.foot_force.std;
  if (total == 0.0) {
    static bool told = false;
    if (!told) {
      std::printf("[estimator-sim] deploy/config/sim.yaml has no sensor noise; using the test's set\n");
      told = true;
    }
    s.encoder = {1e-4, 0.0};
    s.joint_velocity = {0.02, 0.0};
    s.imu_orientation = {0.002, 0.0};
    s.gyro = {0.005, 0.002};
    s.accelerometer = {0.05, 0.02};
    s.foot_force = {2.0, 0.0};
    s.foot_torque = {0.2, 0.0};
  }
  return c;
}

struct RunResult {
  double velocity_rmse = 0.0;         // over the run [m/s]
  double velocity_rmse_impact = 0.0;  // over the 0.5 s after first contact [m/s]
  double velocity_max_error = 0.0;    // [m/s]
  double com_max_error = 0.0;         // over the run [m]
  double com_velocity_rmse = 0.0;     // [m/s]
  double position_max_error = 0.0;    // base position [m]
  double impulse = 0.0;               // delivered [N s]
  double peak_true_speed = 0.0;       // largest true base speed [m/s]
  std::uint64_t samples = 0;
  std::uint64_t rejected = 0;
  bool alive = true;
};

enum class Hit { kBallFront, kBallSide, kPush };

// Runs `seconds` of simulated time; the disturbance starts at `hit_time`.
RunResult Run(Hit hit, double seconds, double hit_time, double ball_mass = 0.0) {
  const sim::SimConfig sc = LoadSim();
  sim::Simulator simulator(sc);
  const est::EstimatorFileConfig ec =
      est::LoadEstimatorConfig(STORK_SOURCE_DIR "/deploy/config/estimator.yaml");
  const stork::dyn::Model model = stork::dyn::LoadUrdfModel(
      ec.urdf_path, std::vector<std::string>(stork::kJointNames.begin(), stork::kJointNames.end()),
      sc.gravity);
  est::Estimator estimator(ec.estimator, model);

  RunResult r;
  double sum_v2 = 0.0, sum_v2_impact = 0.0, sum_cv2 = 0.0;
  std::uint64_t n_impact = 0;
  const auto ticks = static_cast<std::uint64_t>(std::llround(seconds / sc.control_period));
  const auto hit_tick = static_cast<std::uint64_t>(std::llround(hit_time / sc.control_period));
  for (std::uint64_t k = 0; k < ticks; ++k) {
    if (k == hit_tick) {
      sim::DisturbanceOutcome o;
      if (hit == Hit::kPush) {
        sim::PushSpec p;
        p.id = 1;
        p.force = 50.0;
        p.duration = 0.1;
        p.direction = Eigen::Vector3d(0.0, 1.0, 0.0);
        p.body = "torso";
        p.point = Eigen::Vector3d(0.0, 0.0, 0.3);
        o = simulator.StartPush(p);
      } else {
        sim::BallSpec b;
        b.id = 1;
        b.mass = ball_mass > 0.0 ? ball_mass : (hit == Hit::kBallFront ? 4.0 : 2.0);
        b.from = hit == Hit::kBallFront ? sim::BallFrom::kFront : sim::BallFrom::kSide;
        o = simulator.StartBall(b);
      }
      REQUIRE(o.state == sim::DisturbanceState::kAccepted);
    }
    const stork::SensorSample& s = simulator.Sense();
    const sim::GroundTruthSample& gt = simulator.Truth();
    const est::RobotStateEstimate& e = estimator.Update(s);
    REQUIRE(e.valid);
    REQUIRE(e.state.stamp.tick == gt.stamp.tick);

    const double ev = (e.state.base_linear_velocity - gt.state.base_linear_velocity).norm();
    sum_v2 += ev * ev;
    sum_cv2 += (e.com_velocity - gt.com_velocity).squaredNorm();
    r.velocity_max_error = std::max(r.velocity_max_error, ev);
    r.com_max_error = std::max(r.com_max_error, (e.com_position - gt.com_position).norm());
    r.position_max_error =
        std::max(r.position_max_error, (e.state.base_position - gt.state.base_position).norm());
    r.peak_true_speed = std::max(r.peak_true_speed, gt.state.base_linear_velocity.norm());
    const auto& d = simulator.CurrentDisturbance();
    if (d && d->contact_start_time >= 0.0 && simulator.time() >= d->contact_start_time &&
        simulator.time() < d->contact_start_time + 0.5) {
      sum_v2_impact += ev * ev;
      ++n_impact;
    }
    ++r.samples;

    const stork::JointVector tau =
        sim::StanceHoldTorque(sc.stance, s.joint_position, s.joint_velocity);
    REQUIRE(simulator.ApplyCommand(k, tau.data(), tau.size()).accepted());
    simulator.Step();
  }
  r.velocity_rmse = std::sqrt(sum_v2 / static_cast<double>(r.samples));
  r.com_velocity_rmse = std::sqrt(sum_cv2 / static_cast<double>(r.samples));
  r.velocity_rmse_impact = n_impact > 0 ? std::sqrt(sum_v2_impact / static_cast<double>(n_impact)) : -1.0;
  if (const auto& d = simulator.CurrentDisturbance()) r.impulse = d->impulse_norm;
  r.rejected = estimator.stats().rejected();
  r.alive = simulator.verdict().alive;
  return r;
}

void Report(const char* name, const RunResult& r) {
  std::printf(
      "[estimator-sim] %s: %llu samples, impulse %.2f N s, peak true base speed %.3f m/s | "
      "base velocity RMSE %.4f m/s (0.5 s after contact %.4f, max %.4f) | CoM max error %.4f m | "
      "CoM velocity RMSE %.4f m/s | base position max error %.4f m | rejected %llu | %s\n",
      name, static_cast<unsigned long long>(r.samples), r.impulse, r.peak_true_speed,
      r.velocity_rmse, r.velocity_rmse_impact, r.velocity_max_error, r.com_max_error,
      r.com_velocity_rmse, r.position_max_error, static_cast<unsigned long long>(r.rejected),
      r.alive ? "robot alive" : "robot failed");
  std::fflush(stdout);
}

void CheckAccuracy(const RunResult& r) {
  CHECK(r.rejected == 0);
  CHECK(r.impulse > 1.0);  // the hit really happened
  CHECK(r.velocity_rmse <= kVelocityRmseLimit);
  CHECK(r.velocity_rmse_impact >= 0.0);
  CHECK(r.velocity_rmse_impact <= kVelocityRmseLimit);
  CHECK(r.com_max_error <= kComErrorLimit);
  CHECK(r.alive);  // a fallen robot has no stance foot to estimate from
}

}  // namespace

TEST_CASE("estimator on the simulator: frontal ball hit", "[integration]") {
  const RunResult r = Run(Hit::kBallFront, 3.0, 0.5);
  Report("frontal ball 4 kg", r);
  CheckAccuracy(r);
}

TEST_CASE("estimator on the simulator: side ball hit", "[integration]") {
  const RunResult r = Run(Hit::kBallSide, 3.0, 0.5);
  Report("side ball 2 kg", r);
  CheckAccuracy(r);
}

TEST_CASE("estimator on the simulator: lateral push", "[integration]") {
  const RunResult r = Run(Hit::kPush, 3.0, 1.0);
  Report("push 50 N x 0.1 s", r);
  CheckAccuracy(r);
}

// Not run by default ([.]): how the estimate degrades with harder hits (double support
// under the PD hold, which the heavier balls knock over). Prints, asserts nothing.
TEST_CASE("estimator on the simulator: frontal ball mass sweep", "[.][integration][sweep]") {
  for (double mass : {2.0, 4.0, 6.0, 9.0, 11.0}) {
    const RunResult r = Run(Hit::kBallFront, 3.0, 0.5, mass);
    const std::string name = "frontal ball " + std::to_string(mass).substr(0, 4) + " kg";
    Report(name.c_str(), r);
  }
  for (double mass : {1.0, 2.0, 3.0, 4.0}) {
    const RunResult r = Run(Hit::kBallSide, 3.0, 0.5, mass);
    const std::string name = "side ball " + std::to_string(mass).substr(0, 4) + " kg";
    Report(name.c_str(), r);
  }
}
