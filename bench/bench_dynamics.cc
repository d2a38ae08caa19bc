// Time of one WBC dynamics tick for the Stork robot: kinematics + M + h + both foot Jacobians and
// their biases + A_G, from common/dynamics (dyn::Update) and from Simbody in the same run.
//
//   bench_dynamics [--json FILE] [--iterations N]
//
// Writes one flat JSON object: dynamics_update_us_p50, simbody_update_us_p50 (and p90s, speedup).

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "dynamics/dynamics.h"
#include "model/model.h"
#include "simbody_model.h"
#include "types/robot_types.h"

namespace {

using Clock = std::chrono::steady_clock;

struct Sample {
  Eigen::VectorXd q;
  Eigen::VectorXd v;
};

std::vector<Sample> RandomSamples(const stork::dyn::Model& model, int count) {
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  std::normal_distribution<double> normal(0.0, 1.0);
  std::vector<Sample> samples;
  for (int n = 0; n < count; ++n) {
    Sample s{Eigen::VectorXd(model.nq), Eigen::VectorXd(model.nv)};
    for (int i = 0; i < 3; ++i) s.q[i] = unit(rng);
    s.q.segment<4>(3) = Eigen::Vector4d(normal(rng), normal(rng), normal(rng), normal(rng)).normalized();
    for (const stork::dyn::Joint& j : model.joints) {
      s.q[j.q_index] = std::uniform_real_distribution<double>(j.lower, j.upper)(rng);
    }
    for (int i = 0; i < model.nv; ++i) s.v[i] = 2.0 * unit(rng);
    samples.push_back(std::move(s));
  }
  return samples;
}

double Percentile(std::vector<double> x, double p) {
  std::sort(x.begin(), x.end());
  return x[static_cast<std::size_t>(p * static_cast<double>(x.size() - 1))];
}

// The same quantities from Simbody, with its most efficient explicit-matrix calls.
class SimbodyTick {
 public:
  explicit SimbodyTick(stork::sim::SimbodyRobot& robot) : robot_(robot) {
    robot_.system.realizeTopology();
    s_ = robot_.system.getDefaultState();
    robot_.system.realizeModel(s_);
    for (const char* foot : stork::kFootLinkNames) {
      feet_.push_back(robot_.link_index.at(foot));
      foot_stations_.push_back(SimTK::Vec3(0));
    }
    const int nb = robot_.matter.getNumBodies();
    for (int b = 1; b < nb; ++b) bodies_.push_back(SimTK::MobilizedBodyIndex(b));
    body_forces_.resize(nb);
    body_forces_.setToZero();
    A_G_.resize(6, robot_.nv());
    u_of_v_ = robot_.UIndexOfV(s_);
  }

  void Run(const Sample& sample) {
    const auto& matter = robot_.matter;
    robot_.SetState(s_, sample.q, sample.v);
    robot_.system.realize(s_, SimTK::Stage::Dynamics);  // kinematics, velocities, gravity
    matter.calcM(s_, M_);
    matter.calcResidualForceIgnoringConstraints(
        s_, SimTK::Vector(), robot_.system.getRigidBodyForces(s_, SimTK::Stage::Dynamics),
        SimTK::Vector(), h_);
    matter.calcFrameJacobian(s_, feet_, foot_stations_, J_feet_);
    matter.calcBiasForFrameJacobian(s_, feet_, foot_stations_, J_feet_dot_u_);
    // A_G row r is (J^T F_r)^T with F_r the body wrenches whose power with the body velocities
    // is e_r . h_G: six O(n) multiplyBySystemJacobianTranspose calls, cheaper than forming the
    // Jacobians of all bodies.
    const SimTK::Vec3 com = matter.calcSystemMassCenterLocationInGround(s_);
    for (int r = 0; r < 6; ++r) {
      const SimTK::Vec3 e = SimTK::Vec3(r % 3 == 0, r % 3 == 1, r % 3 == 2);
      for (std::size_t k = 0; k < bodies_.size(); ++k) {
        const SimTK::MobilizedBody& mobod = matter.getMobilizedBody(bodies_[k]);
        const SimTK::MassProperties& mp = mobod.getBodyMassProperties(s_);
        const double m = mp.getMass();
        const SimTK::Rotation& R = mobod.getBodyRotation(s_);
        const SimTK::Vec3 c = R * mp.getMassCenter();  // body origin to CoM, in G
        SimTK::SpatialVec& F = body_forces_[static_cast<int>(bodies_[k])];
        if (r < 3) {
          F = SimTK::SpatialVec(m * SimTK::cross(c, e), m * e);
        } else {
          const SimTK::Vec3 d = mobod.getBodyOriginLocation(s_) + c - com;
          const SimTK::Vec3 exd = SimTK::cross(e, d);
          const SimTK::Mat33 I_W = mp.calcCentralInertia().reexpress(~R).toMat33();
          F = SimTK::SpatialVec(I_W * e + m * SimTK::cross(c, exd), m * exd);
        }
      }
      matter.multiplyBySystemJacobianTranspose(s_, body_forces_, row_);
      for (int u = 0; u < row_.size(); ++u) A_G_(r, u) = row_[u];
    }
  }

  const SimTK::Matrix& A_G() const { return A_G_; }
  /// A_G in Stork's column order.
  stork::dyn::Matrix6Xd A_G_stork() const {
    stork::dyn::Matrix6Xd out(6, A_G_.ncol());
    for (int r = 0; r < 6; ++r) {
      for (int i = 0; i < A_G_.ncol(); ++i) out(r, i) = A_G_(r, u_of_v_[static_cast<std::size_t>(i)]);
    }
    return out;
  }

 private:
  stork::sim::SimbodyRobot& robot_;
  SimTK::State s_;
  SimTK::Array_<SimTK::MobilizedBodyIndex> feet_, bodies_;
  SimTK::Array_<SimTK::Vec3> foot_stations_;
  SimTK::Vector_<SimTK::SpatialVec> body_forces_;
  SimTK::Matrix M_, J_feet_, A_G_;
  SimTK::Vector h_, J_feet_dot_u_, row_;
  std::vector<int> u_of_v_;
};

int DoMain(int argc, char** argv) {
  CLI::App app{"Stork dynamics benchmark"};
  std::string json_path;
  int iterations = 20000;
  app.add_option("--json", json_path, "write the figures to this file as one flat JSON object");
  app.add_option("--iterations", iterations, "timed calls per implementation")->check(CLI::PositiveNumber);
  CLI11_PARSE(app, argc, argv);

  const std::vector<std::string> order(stork::kJointNames.begin(), stork::kJointNames.end());
  const stork::dyn::Model model = stork::dyn::LoadUrdfModel(STORK_URDF, order);
  stork::dyn::Data data(model, {model.FrameIndex(stork::kFootLinkNames[0]),
                                model.FrameIndex(stork::kFootLinkNames[1])});
  auto robot = stork::sim::BuildSimbodyRobot(STORK_URDF, order);
  SimbodyTick simbody(*robot);
  const std::vector<Sample> samples = RandomSamples(model, 100);

  // Both compute the same A_G (a check that the benchmark times the right thing).
  stork::dyn::Update(model, data, samples[0].q, samples[0].v);
  simbody.Run(samples[0]);
  const double a_g_err = (simbody.A_G_stork() - data.A_G).norm() / data.A_G.norm();
  if (!(a_g_err < 1e-9)) {
    std::fprintf(stderr, "bench_dynamics: Simbody and dyn A_G differ (relative %.3g)\n", a_g_err);
    return 1;
  }

  std::printf("A_G from Simbody vs dyn::Update: relative difference %.2g\n", a_g_err);

  // Warm up both, then interleave blocks so both see the same machine load.
  for (const Sample& s : samples) {
    stork::dyn::Update(model, data, s.q, s.v);
    simbody.Run(s);
  }
  std::vector<double> ours, theirs;
  ours.reserve(static_cast<std::size_t>(iterations));
  theirs.reserve(static_cast<std::size_t>(iterations));
  double sink = 0.0;
  constexpr int kBlock = 500;
  for (int done = 0; done < iterations; done += kBlock) {
    const int n = std::min(kBlock, iterations - done);
    for (int i = 0; i < n; ++i) {
      const Sample& s = samples[static_cast<std::size_t>((done + i) % 100)];
      const auto t0 = Clock::now();
      stork::dyn::Update(model, data, s.q, s.v);
      const auto t1 = Clock::now();
      ours.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
      sink += data.M(6, 6) + data.A_G(3, 3);
    }
    for (int i = 0; i < n; ++i) {
      const Sample& s = samples[static_cast<std::size_t>((done + i) % 100)];
      const auto t0 = Clock::now();
      simbody.Run(s);
      const auto t1 = Clock::now();
      theirs.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
      sink += simbody.A_G()(3, 3);
    }
  }

  const double ours_p50 = Percentile(ours, 0.5);
  const double theirs_p50 = Percentile(theirs, 0.5);
  const double ours_p90 = Percentile(ours, 0.9);
  const double theirs_p90 = Percentile(theirs, 0.9);
  std::printf("dyn::Update (kinematics + M + h + 2 foot J and J-dot v + A_G + A_G-dot v), %d calls:\n",
              iterations);
  std::printf("  dynamics_update_us_p50 %.3f   p90 %.3f\n", ours_p50, ours_p90);
  std::printf("Simbody, same quantities, %d calls:\n", iterations);
  std::printf("  simbody_update_us_p50  %.3f   p90 %.3f\n", theirs_p50, theirs_p90);
  std::printf("speed-up %.1fx   (checksum %.6g)\n", theirs_p50 / ours_p50, sink);

  if (!json_path.empty()) {
    std::ofstream out(json_path);
    if (!out) {
      std::fprintf(stderr, "bench_dynamics: cannot write %s\n", json_path.c_str());
      return 1;
    }
    out << "{\"dynamics_update_us_p50\": " << ours_p50 << ", \"dynamics_update_us_p90\": " << ours_p90
        << ", \"simbody_update_us_p50\": " << theirs_p50 << ", \"simbody_update_us_p90\": " << theirs_p90
        << ", \"dynamics_speedup_vs_simbody\": " << theirs_p50 / ours_p50 << "}\n";
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) { return DoMain(argc, argv); }
