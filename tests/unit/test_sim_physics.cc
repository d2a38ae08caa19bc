// Physics checks of the simulator's building blocks with the integrator the simulator uses
// (sim/integrator.h with the default IntegratorConfig): free fall, a frictionless pendulum's
// energy, and the sphere-box contact's measured impulse against the ball's momentum change.

#include <cmath>
#include <vector>

#include <catch2/catch.hpp>
#include <Simbody.h>

#include "sim/contact_forces.h"
#include "sim/integrator.h"
#include "sim/sim_config.h"

using namespace SimTK;
using stork::sim::ComputeSphereBoxContact;
using stork::sim::IntegratorConfig;
using stork::sim::MakeIntegrator;
using stork::sim::SphereBoxForce;

namespace {
constexpr double kG = 9.81;
constexpr double kTick = 1e-3;

void StepTicks(stork::sim::TimeStepper& integ, int ticks) {
  const double t0 = integ.getTime();
  for (int k = 1; k <= ticks; ++k) {
    while (integ.getTime() < t0 + k * kTick) integ.stepTo(t0 + k * kTick);
  }
}
}  // namespace

TEST_CASE("sphere-box geometry: faces, edges and a centre inside", "[unit][sim]") {
  const Vec3 h(0.1, 0.15, 0.21);
  // Clear of the front face.
  CHECK_FALSE(ComputeSphereBoxContact(Vec3(0.21, 0, 0), 0.1, h).touching);
  // 1 cm into the front face: normal +x, contact point in the middle of the overlap.
  auto c = ComputeSphereBoxContact(Vec3(0.19, 0.02, 0.05), 0.1, h);
  REQUIRE(c.touching);
  CHECK(c.depth == Approx(0.01));
  CHECK((c.normal - Vec3(1, 0, 0)).norm() < 1e-12);
  CHECK(c.point[0] == Approx(0.095));
  // Near the front-left vertical edge: the normal points diagonally.
  c = ComputeSphereBoxContact(Vec3(0.1 + 0.05, 0.15 + 0.05, 0), 0.1, h);
  REQUIRE(c.touching);
  CHECK(c.depth == Approx(0.1 - std::sqrt(0.005)));
  CHECK(c.normal[0] == Approx(std::sqrt(0.5)));
  CHECK(c.normal[1] == Approx(std::sqrt(0.5)));
  // Centre inside, nearest face is the left one (y).
  c = ComputeSphereBoxContact(Vec3(0, 0.14, 0), 0.1, h);
  REQUIRE(c.touching);
  CHECK((c.normal - Vec3(0, 1, 0)).norm() < 1e-12);
  CHECK(c.depth == Approx(0.11));
}

TEST_CASE("a ball in free fall matches the closed form", "[unit][sim]") {
  MultibodySystem system;
  SimbodyMatterSubsystem matter(system);
  GeneralForceSubsystem forces(system);
  Force::Gravity(forces, matter, -ZAxis, kG);
  MobilizedBody::Translation ball(matter.Ground(), Transform(),
                                  Body::Rigid(MassProperties(9.0, Vec3(0), Inertia(0))),
                                  Transform());
  system.realizeTopology();
  State s = system.getDefaultState();
  const Vec3 p0(0.3, -0.2, 5.0), v0(1.0, 0.5, 2.0);
  ball.setQ(s, p0);
  ball.setU(s, v0);
  auto integ = MakeIntegrator(system, IntegratorConfig());
  integ->initialize(s);
  double worst = 0.0;
  for (int k = 0; k < 10; ++k) {
    StepTicks(*integ, 100);
    const double t = integ->getTime();
    const Vec3 expected = p0 + v0 * t + 0.5 * t * t * Vec3(0, 0, -kG);
    const State& st = integ->getState();
    system.realize(st, Stage::Position);
    worst = std::max(worst, (ball.getBodyOriginLocation(st) - expected).norm());
    CHECK((ball.getBodyOriginVelocity(st) - (v0 + t * Vec3(0, 0, -kG))).norm() < 1e-9);
  }
  // Velocities are exact; positions carry the first-order error of semi-explicit Euler steps
  // (g h t / 4 with h = 1 ms: 2.5 mm after a 2.9 m fall), within the accuracy of 1e-3.
  const double t = integ->getTime();
  const double travelled = (v0 * t + 0.5 * t * t * Vec3(0, 0, -kG)).norm();
  INFO("largest position error over 1 s: " << worst << " m of " << travelled << " m travelled");
  CHECK(worst < 1e-3 * travelled);
}

TEST_CASE("a frictionless pendulum keeps its energy to 0.1 % over 2 s", "[unit][sim]") {
  MultibodySystem system;
  SimbodyMatterSubsystem matter(system);
  GeneralForceSubsystem forces(system);
  Force::Gravity(forces, matter, -ZAxis, kG);
  const double L = 1.0, m = 9.0;
  // Point mass on a massless rod about a horizontal (y) axis: the ball pendulum's dynamics.
  MobilizedBody::Pin rod(matter.Ground(), Transform(Rotation(-Pi / 2, XAxis), Vec3(0, 0, 2)),
                         Body::Rigid(MassProperties(m, Vec3(0), Inertia(0))),
                         Transform(Rotation(-Pi / 2, XAxis), Vec3(0, 0, L)));
  system.realizeTopology();
  State s = system.getDefaultState();
  rod.setAngle(s, 1.0);  // ~57 degrees
  auto integ = MakeIntegrator(system, IntegratorConfig());
  integ->initialize(s);
  system.realize(integ->getState(), Stage::Dynamics);
  const double e0 = system.calcEnergy(integ->getState());
  const double swing = m * kG * L * (1.0 - std::cos(1.0));  // energy of the motion
  double worst = 0.0;
  for (int k = 0; k < 2000; ++k) {
    StepTicks(*integ, 1);
    system.realize(integ->getState(), Stage::Dynamics);
    worst = std::max(worst, std::abs(system.calcEnergy(integ->getState()) - e0));
  }
  INFO("worst energy error " << worst << " J of " << swing << " J swing energy");
  CHECK(worst / swing < 1e-3);
}

TEST_CASE("impulse measured on a fixed box equals the ball's momentum change", "[unit][sim]") {
  // A unit-mass ball body with the contact force scaled by 1/m behaves as a ball of mass m
  // (the simulator's way of changing the ball mass at run time).
  for (const double mass : {2.7, 11.0}) {
    MultibodySystem system;
    SimbodyMatterSubsystem matter(system);
    GeneralForceSubsystem forces(system);
    MobilizedBody::Translation ball(matter.Ground(), Transform(),
                                    Body::Rigid(MassProperties(1.0, Vec3(0), Inertia(0))),
                                    Transform());
    auto* contact = new SphereBoxForce(forces, matter.Ground(), Transform(Vec3(0, 0, 0.21)),
                                       Vec3(0.1, 0.15, 0.21), ball, 2e6, 0.3);
    contact->set_radius(0.1);
    contact->set_ball_force_scale(1.0 / mass);
    Force::Custom(forces, contact);
    system.realizeTopology();
    State s = system.getDefaultState();
    const Vec3 v_in(-2.4, -0.3, 0.0);
    ball.setQ(s, Vec3(0.25, 0.0, 0.25));
    ball.setU(s, v_in);
    auto integ = MakeIntegrator(system, IntegratorConfig());
    integ->initialize(s);
    StepTicks(*integ, 300);
    const State& st = integ->getState();
    system.realize(st, Stage::Velocity);
    const Vec3 dp = mass * (ball.getBodyOriginVelocity(st) - v_in);  // ball's momentum change
    const Vec3 impulse_on_box = contact->Impulse(st);
    INFO("mass " << mass << ": impulse on box " << impulse_on_box << ", -m dv " << -dp);
    REQUIRE(dp.norm() > 0.5 * mass * 2.4);  // it did bounce
    CHECK((impulse_on_box + dp).norm() < 0.02 * dp.norm());
  }
}

namespace {
// A 10 kg block on four sole spheres (the simulator's contact law), pushed horizontally at the
// sole plane by f = ratio * mu_s * m g. Returns the block's x position at `t_check` and at the end
// (2 s), and its x velocity at the end.
struct BlockRun {
  double x_check = 0, x_end = 0, v_end = 0;
};
BlockRun PushBlock(stork::sim::FrictionModel model, double ratio, double t_check) {
  using namespace stork::sim;
  MultibodySystem system;
  SimbodyMatterSubsystem matter(system);
  GeneralForceSubsystem forces(system);
  Force::Gravity(forces, matter, -ZAxis, kG);
  const double m = 10.0, r = 0.01;
  MobilizedBody::Free block(matter.Ground(), Transform(),
                            Body::Rigid(MassProperties(m, Vec3(0), Inertia::brick(0.11, 0.05, 0.05) * m)),
                            Transform());
  std::vector<SoleSphere> spheres;
  for (const double x : {-0.1, 0.1}) {
    for (const double y : {-0.05, 0.05}) spheres.push_back({0, block, Vec3(x, y, -0.05 + r)});
  }
  GroundContactParams p;
  p.friction = model;
  auto* ground = new GroundContactForce(forces, spheres, p);
  Force::Custom(forces, ground);
  const double push = ratio * p.static_friction * m * kG;
  Force::ConstantForce(forces, block, Vec3(0, 0, -0.05), Vec3(push, 0, 0));
  system.realizeTopology();
  State s = system.getDefaultState();
  const double depth = std::pow(m * kG / 4 / p.stiffness, 2.0 / 3.0);
  block.setQToFitTranslation(s, Vec3(0, 0, 0.05 - depth));
  IntegratorConfig ic;  // the stepper bristle friction is made for (sim.yaml's alternative)
  ic.method = "symplectic_euler";
  ic.max_step = 5e-4;
  auto integ = MakeIntegrator(system, ic);
  integ->setPostStepHook([ground](State& st) { ground->UpdateAnchors(st); });
  integ->initialize(s);
  BlockRun out;
  for (int k = 1; k <= 2000; ++k) {
    StepTicks(*integ, 1);
    if (k == static_cast<int>(std::lround(t_check / kTick))) {
      system.realize(integ->getState(), Stage::Position);
      out.x_check = block.getBodyOriginLocation(integ->getState())[0];
    }
  }
  const State& st = integ->getState();
  system.realize(st, Stage::Velocity);
  out.x_end = block.getBodyOriginLocation(st)[0];
  out.v_end = block.getBodyOriginVelocity(st)[0];
  return out;
}
}  // namespace

TEST_CASE("bristle friction holds a load below mu_s f_n without creep and slides above it",
          "[unit][sim]") {
  using stork::sim::FrictionModel;
  // Half the static limit: the bristle springs deflect once (~0.25 mm) and then hold still; the
  // regularised law creeps at about ratio * transition_velocity (5 mm/s).
  const BlockRun stuck = PushBlock(FrictionModel::kBristle, 0.5, 0.5);
  const BlockRun creep = PushBlock(FrictionModel::kRegularised, 0.5, 0.5);
  INFO("bristle: x(0.5 s) " << stuck.x_check << " m, x(2 s) " << stuck.x_end
                            << " m; regularised: " << creep.x_check << " -> " << creep.x_end);
  CHECK(std::abs(stuck.x_end) < 1e-3);
  CHECK(std::abs(stuck.x_end - stuck.x_check) < 1e-5);
  CHECK(creep.x_end - creep.x_check > 3e-3);
  // 1.2 x the static limit: it slides with a = (1.2 mu_s - mu_d) g.
  const BlockRun slide = PushBlock(FrictionModel::kBristle, 1.2, 1.0);
  const double a = (1.2 * 0.9 - 0.8) * kG;
  INFO("sliding: v(2 s) " << slide.v_end << " m/s, expected about " << a * 2.0);
  CHECK(slide.v_end == Approx(a * 2.0).epsilon(0.03));
}
