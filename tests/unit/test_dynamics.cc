// common/dynamics against Simbody (an independent implementation) on seeded random states, plus
// properties: M symmetric positive definite, A_G-dot v equal to a finite difference of A_G v,
// no heap allocation in Update().

#include <cmath>
#include <random>
#include <string>
#include <vector>

#include <catch2/catch.hpp>
#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>

#include "alloc_counter.h"
#include "dynamics/dynamics.h"
#include "model/model.h"
#include "simbody_model.h"
#include "types/robot_types.h"

namespace {

using stork::dyn::Matrix6Xd;
using stork::dyn::Vector6d;

constexpr int kNumStates = 120;
constexpr double kRelTol = 1e-9;

std::vector<std::string> StorkJointOrder() {
  return std::vector<std::string>(stork::kJointNames.begin(), stork::kJointNames.end());
}

// Relative error ||a - b|| / ||b|| (Frobenius).
template <typename A, typename B>
double RelErr(const A& a, const B& b) {
  return (a - b).norm() / std::max(b.norm(), 1e-300);
}

struct State {
  Eigen::VectorXd q;
  Eigen::VectorXd v;
  Eigen::VectorXd v_dot;
};

State RandomState(const stork::dyn::Model& model, std::mt19937& rng) {
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  std::normal_distribution<double> normal(0.0, 1.0);
  State st;
  st.q.resize(model.nq);
  st.v.resize(model.nv);
  st.v_dot.resize(model.nv);
  for (int i = 0; i < 3; ++i) st.q[i] = unit(rng);
  Eigen::Vector4d quat(normal(rng), normal(rng), normal(rng), normal(rng));
  st.q.segment<4>(3) = quat.normalized();
  for (const stork::dyn::Joint& j : model.joints) {
    std::uniform_real_distribution<double> in_limits(j.lower, j.upper);
    st.q[j.q_index] = in_limits(rng);
  }
  for (int i = 0; i < model.nv; ++i) {
    st.v[i] = 2.0 * unit(rng);
    st.v_dot[i] = 5.0 * unit(rng);
  }
  return st;
}

Eigen::Vector3d ToEigen(const SimTK::Vec3& x) { return Eigen::Vector3d(x[0], x[1], x[2]); }

// [linear; angular] from a Simbody SpatialVec (angular, linear).
Vector6d ToLinAng(const SimTK::SpatialVec& s) {
  Vector6d out;
  out << ToEigen(s[1]), ToEigen(s[0]);
  return out;
}

// Everything the comparison needs, once.
struct Fixture {
  stork::dyn::Model model = stork::dyn::LoadUrdfModel(STORK_URDF, StorkJointOrder());
  std::unique_ptr<stork::sim::SimbodyRobot> robot =
      stork::sim::BuildSimbodyRobot(STORK_URDF, StorkJointOrder());
  SimTK::State s;
  std::vector<int> u_of_v;
  std::vector<int> frames;
  std::vector<SimTK::MobilizedBodyIndex> frame_mobod;
  std::vector<SimTK::Vec3> frame_station;

  Fixture() {
    robot->system.realizeTopology();
    s = robot->system.getDefaultState();
    robot->system.realizeModel(s);
    u_of_v = robot->UIndexOfV(s);
    // Feet, plus a sole-corner frame and the torso, so that frame offsets are exercised too.
    Eigen::Isometry3d X_FS = Eigen::Isometry3d::Identity();
    X_FS.translation() << 0.13, -0.05, -0.05;
    X_FS.linear() = Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    model.AddFrame("left_sole_corner", "left_foot", X_FS);
    for (const char* name : {"left_foot", "right_foot", "left_sole_corner", "torso", "left_thigh"}) {
      const int f = model.FrameIndex(name);
      frames.push_back(f);
      const stork::dyn::Frame& frame = model.frames[static_cast<std::size_t>(f)];
      frame_mobod.push_back(robot->link_index.at(model.bodies[static_cast<std::size_t>(frame.body)].name));
      frame_station.push_back(SimTK::Vec3(frame.p_BF.x(), frame.p_BF.y(), frame.p_BF.z()));
    }
  }

  // Stork-ordered nv x nv matrix from a Simbody nu x nu one.
  Eigen::MatrixXd FromSimbody(const SimTK::Matrix& A) const {
    const int nv = model.nv;
    Eigen::MatrixXd out(nv, nv);
    for (int i = 0; i < nv; ++i) {
      for (int j = 0; j < nv; ++j) out(i, j) = A(u_of_v[static_cast<std::size_t>(i)], u_of_v[static_cast<std::size_t>(j)]);
    }
    return out;
  }
  Eigen::VectorXd FromSimbody(const SimTK::Vector& x) const {
    Eigen::VectorXd out(model.nv);
    for (int i = 0; i < model.nv; ++i) out[i] = x[u_of_v[static_cast<std::size_t>(i)]];
    return out;
  }
  SimTK::Vector ToSimbody(const Eigen::VectorXd& x) const {
    SimTK::Vector out(model.nv);
    for (int i = 0; i < model.nv; ++i) out[u_of_v[static_cast<std::size_t>(i)]] = x[i];
    return out;
  }
};

Fixture& GetFixture() {
  static Fixture fixture;
  return fixture;
}

// Centroidal momentum matrix at q, alone (used for finite differences).
Matrix6Xd CentroidalMatrix(const stork::dyn::Model& model, const Eigen::VectorXd& q) {
  stork::dyn::Data data(model);
  stork::dyn::ForwardKinematics(model, data, q);
  stork::dyn::CompositeRigidBody(model, data);
  return data.A_G;
}

// q(t) for constant v: the base twist is in W, so R(t) = exp(t [w]x) R(0).
Eigen::VectorXd Integrate(const Eigen::VectorXd& q, const Eigen::VectorXd& v, double t) {
  Eigen::VectorXd out = q;
  out.head<3>() += t * v.head<3>();
  const Eigen::Vector3d w = v.segment<3>(3);
  const Eigen::Quaterniond quat0(q[3], q[4], q[5], q[6]);
  const Eigen::Quaterniond dq(Eigen::AngleAxisd(t * w.norm(), w.normalized()));
  const Eigen::Quaterniond quat = dq * quat0;
  out.segment<4>(3) << quat.w(), quat.x(), quat.y(), quat.z();
  out.tail(q.size() - 7) += t * v.tail(v.size() - 6);
  return out;
}

}  // namespace

TEST_CASE("Dynamics agree with Simbody on random states", "[unit]") {
  Fixture& fx = GetFixture();
  const stork::dyn::Model& model = fx.model;
  stork::dyn::Data data(model, fx.frames);
  std::mt19937 rng(20240521);
  double worst_M = 0, worst_h = 0, worst_id = 0, worst_J = 0, worst_Jdot = 0, worst_X = 0;
  double worst_com = 0, worst_vcom = 0, worst_hG = 0, worst_AGv = 0, worst_JCm = 0;
  for (int trial = 0; trial < kNumStates; ++trial) {
    const State st = RandomState(model, rng);
    stork::dyn::Update(model, data, st.q, st.v);

    SimTK::State& s = fx.s;
    fx.robot->SetState(s, st.q, st.v);
    fx.robot->system.realize(s, SimTK::Stage::Dynamics);
    const auto& matter = fx.robot->matter;

    SimTK::Matrix M_s;
    matter.calcM(s, M_s);
    worst_M = std::max(worst_M, RelErr(data.M, fx.FromSimbody(M_s)));

    // h = residual at zero v-dot with gravity as the only applied force; then inverse dynamics.
    const SimTK::Vector_<SimTK::SpatialVec>& gravity =
        fx.robot->system.getRigidBodyForces(s, SimTK::Stage::Dynamics);
    SimTK::Vector residual;
    matter.calcResidualForceIgnoringConstraints(s, SimTK::Vector(), gravity, SimTK::Vector(), residual);
    worst_h = std::max(worst_h, RelErr(data.h, fx.FromSimbody(residual)));
    matter.calcResidualForceIgnoringConstraints(s, SimTK::Vector(), gravity, fx.ToSimbody(st.v_dot),
                                                residual);
    const Eigen::VectorXd tau = data.M * st.v_dot + data.h;
    worst_id = std::max(worst_id, RelErr(tau, fx.FromSimbody(residual)));

    for (std::size_t k = 0; k < fx.frames.size(); ++k) {
      SimTK::Matrix JF;
      matter.calcFrameJacobian(s, fx.frame_mobod[k], fx.frame_station[k], JF);
      Matrix6Xd J_s(6, model.nv);
      for (int i = 0; i < model.nv; ++i) {
        const int u = fx.u_of_v[static_cast<std::size_t>(i)];
        for (int r = 0; r < 3; ++r) {
          J_s(r, i) = JF(3 + r, u);  // linear
          J_s(3 + r, i) = JF(r, u);  // angular
        }
      }
      worst_J = std::max(worst_J, RelErr(data.J_F[k], J_s));
      const Vector6d bias_s =
          ToLinAng(matter.calcBiasForFrameJacobian(s, fx.frame_mobod[k], fx.frame_station[k]));
      worst_Jdot = std::max(worst_Jdot, RelErr(data.J_F_dot_v[k], bias_s));
      // Pose and velocity of the frame origin.
      const SimTK::MobilizedBody& mobod = matter.getMobilizedBody(fx.frame_mobod[k]);
      const Eigen::Vector3d p_s = ToEigen(mobod.findStationLocationInGround(s, fx.frame_station[k]));
      worst_X = std::max(worst_X, RelErr(data.X_WF[k].translation(), p_s));
      const Vector6d V_F = stork::dyn::FrameVelocity(model, data, fx.frames[k]);
      CHECK(RelErr(Vector6d(data.J_F[k] * st.v), V_F) < kRelTol);
      Vector6d V_s;
      V_s << ToEigen(mobod.findStationVelocityInGround(s, fx.frame_station[k])),
          ToEigen(mobod.getBodyAngularVelocity(s));
      CHECK(RelErr(V_F, V_s) < kRelTol);
    }

    const Eigen::Vector3d com_s = ToEigen(matter.calcSystemMassCenterLocationInGround(s));
    const Eigen::Vector3d vcom_s = ToEigen(matter.calcSystemMassCenterVelocityInGround(s));
    worst_com = std::max(worst_com, RelErr(data.p_WCm, com_s));
    worst_vcom = std::max(worst_vcom, RelErr(data.v_WCm, vcom_s));
    worst_JCm = std::max(worst_JCm, RelErr(Eigen::Vector3d(data.J_Cm * st.v), vcom_s));
    const Vector6d hG_s = ToLinAng(matter.calcSystemCentralMomentum(s));
    worst_hG = std::max(worst_hG, RelErr(data.h_G, hG_s));
    worst_AGv = std::max(worst_AGv, RelErr(Vector6d(data.A_G * st.v), hG_s));
  }
  INFO("worst relative errors: M " << worst_M << ", h " << worst_h << ", M vdot + h " << worst_id
       << ", J " << worst_J << ", Jdot v " << worst_Jdot << ", p_WF " << worst_X << ", CoM "
       << worst_com << ", CoM velocity " << worst_vcom << ", J_Cm v " << worst_JCm << ", h_G "
       << worst_hG << ", A_G v " << worst_AGv);
  CHECK(worst_M < kRelTol);
  CHECK(worst_h < kRelTol);
  CHECK(worst_id < kRelTol);
  CHECK(worst_J < kRelTol);
  CHECK(worst_Jdot < kRelTol);
  CHECK(worst_X < kRelTol);
  CHECK(worst_com < kRelTol);
  CHECK(worst_vcom < kRelTol);
  CHECK(worst_JCm < kRelTol);
  CHECK(worst_hG < kRelTol);
  CHECK(worst_AGv < kRelTol);
}

TEST_CASE("Frame orientations agree with Simbody", "[unit]") {
  Fixture& fx = GetFixture();
  stork::dyn::Data data(fx.model, fx.frames);
  std::mt19937 rng(3);
  for (int trial = 0; trial < kNumStates; ++trial) {
    const State st = RandomState(fx.model, rng);
    stork::dyn::Update(fx.model, data, st.q, st.v);
    fx.robot->SetState(fx.s, st.q, st.v);
    fx.robot->system.realize(fx.s, SimTK::Stage::Position);
    for (std::size_t k = 0; k < fx.frames.size(); ++k) {
      const SimTK::Rotation& R_WB = fx.robot->matter.getMobilizedBody(fx.frame_mobod[k]).getBodyRotation(fx.s);
      const stork::dyn::Frame& f = fx.model.frames[static_cast<std::size_t>(fx.frames[k])];
      Eigen::Matrix3d R_s;
      for (int r = 0; r < 3; ++r) {
        for (int c = 0; c < 3; ++c) R_s(r, c) = R_WB[r][c];
      }
      CHECK((data.X_WF[k].linear() - R_s * f.R_BF).norm() < 1e-12);
    }
  }
}

TEST_CASE("Mass matrix is symmetric positive definite", "[unit]") {
  Fixture& fx = GetFixture();
  stork::dyn::Data data(fx.model);
  std::mt19937 rng(5);
  for (int trial = 0; trial < kNumStates; ++trial) {
    const State st = RandomState(fx.model, rng);
    stork::dyn::Update(fx.model, data, st.q, st.v);
    CHECK((data.M - data.M.transpose()).norm() == 0.0);
    const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(data.M);
    CHECK(eig.eigenvalues().minCoeff() > 0.0);
    CHECK(Eigen::LLT<Eigen::MatrixXd>(data.M).info() == Eigen::Success);
  }
}

TEST_CASE("A_G-dot v agrees with a finite difference of A_G v", "[unit]") {
  Fixture& fx = GetFixture();
  stork::dyn::Data data(fx.model);
  std::mt19937 rng(9);
  constexpr double kDt = 1e-5;
  double worst = 0.0;
  for (int trial = 0; trial < kNumStates; ++trial) {
    const State st = RandomState(fx.model, rng);
    stork::dyn::Update(fx.model, data, st.q, st.v);
    const Vector6d plus = CentroidalMatrix(fx.model, Integrate(st.q, st.v, kDt)) * st.v;
    const Vector6d minus = CentroidalMatrix(fx.model, Integrate(st.q, st.v, -kDt)) * st.v;
    const Vector6d fd = (plus - minus) / (2.0 * kDt);
    worst = std::max(worst, RelErr(data.A_G_dot_v, fd));
  }
  INFO("worst relative error " << worst);
  CHECK(worst < 1e-7);
}

TEST_CASE("Update makes no heap allocation", "[unit]") {
  Fixture& fx = GetFixture();
  stork::dyn::Data data(fx.model, fx.frames);
  std::mt19937 rng(13);
  const State st = RandomState(fx.model, rng);
  stork::dyn::Update(fx.model, data, st.q, st.v);  // warm-up
  std::size_t allocations = 0;
  {
    stork::test::AllocationCounter counter;
    for (int i = 0; i < 10; ++i) stork::dyn::Update(fx.model, data, st.q, st.v);
    allocations = counter.count();
  }
  REQUIRE(allocations == 0);
}

TEST_CASE("Size mismatches are reported with a clear message", "[unit]") {
  Fixture& fx = GetFixture();
  stork::dyn::Data data(fx.model);
  const Eigen::VectorXd q = fx.model.NeutralConfiguration();
  const Eigen::VectorXd v = Eigen::VectorXd::Zero(fx.model.nv);
  CHECK_THROWS_WITH(stork::dyn::Update(fx.model, data, v, v), Catch::Contains("q has size 16, expected 17"));
  CHECK_THROWS_WITH(stork::dyn::Update(fx.model, data, q, q), Catch::Contains("v has size 17, expected 16"));
  Eigen::VectorXd q_zero_quat = q;
  q_zero_quat[3] = 0.0;
  CHECK_THROWS_AS(stork::dyn::Update(fx.model, data, q_zero_quat, v), std::invalid_argument);
  stork::dyn::Data fresh(fx.model);
  CHECK_THROWS_AS(stork::dyn::NonlinearEffects(fx.model, fresh), std::logic_error);
  CHECK_THROWS_AS(stork::dyn::Data(fx.model, {1000}), std::out_of_range);
}
