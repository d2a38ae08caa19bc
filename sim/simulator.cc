#include "sim/simulator.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>
#include <vector>

#include <Simbody.h>
#include <urdf_parser/urdf_parser.h>

#include "sim/contact_forces.h"
#include "sim/integrator.h"
#include "sim/simbody_model.h"
#include "sim/survival.h"

namespace stork::sim {

using SimTK::MobilizedBody;
using SimTK::Stage;
using SimTK::State;
using SimTK::Vec3;

const char* ToString(CommandStatus status) {
  switch (status) {
    case CommandStatus::kAccepted: return "accepted";
    case CommandStatus::kRejectedNonFinite: return "rejected: non-finite torque";
    case CommandStatus::kRejectedWrongSize: return "rejected: wrong number of torques";
    case CommandStatus::kRejectedOldTick: return "rejected: old tick";
    case CommandStatus::kRejectedFutureTick: return "rejected: future tick";
    case CommandStatus::kRejectedDuplicate: return "rejected: second command for this tick";
  }
  return "unknown";
}

std::optional<std::string> CheckBallSpec(const BallSpec& spec, double rod_length) {
  if (!std::isfinite(spec.mass) || spec.mass <= 0.0) {
    return "ball mass must be a finite number > 0 kg, got " + std::to_string(spec.mass);
  }
  if (spec.mass > 1000.0) return "ball mass must be <= 1000 kg, got " + std::to_string(spec.mass);
  if (!std::isfinite(spec.radius) || spec.radius < 0.0 || spec.radius > 0.5) {
    return "ball radius must be in (0, 0.5] m (0 = default), got " + std::to_string(spec.radius);
  }
  if (!std::isfinite(spec.drop_height) || spec.drop_height < 0.0 || spec.drop_height > rod_length) {
    return "ball drop height must be in (0, " + std::to_string(rod_length) +
           "] m (0 = default), got " + std::to_string(spec.drop_height);
  }
  if (spec.from != BallFrom::kFront && spec.from != BallFrom::kSide) {
    return "ball direction must be front or side";
  }
  return std::nullopt;
}

std::optional<std::string> CheckPushSpec(const PushSpec& spec) {
  if (!std::isfinite(spec.force) || spec.force < 0.0) {
    return "push force must be a finite number >= 0 N, got " + std::to_string(spec.force);
  }
  if (!std::isfinite(spec.duration) || spec.duration <= 0.0 || spec.duration > 10.0) {
    return "push duration must be in (0, 10] s, got " + std::to_string(spec.duration);
  }
  if (!spec.direction.allFinite() || std::abs(spec.direction.norm() - 1.0) > 1e-3) {
    return "push direction must be a unit vector";
  }
  if (!spec.point.allFinite()) return "push point must be finite";
  if (spec.body.empty()) return "push body must name a URDF link";
  return std::nullopt;
}

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

enum class Shape { kBox, kCylinder, kSphere };
struct CollisionShape {
  SimTK::MobilizedBodyIndex body;
  SimTK::Transform X_BG;  // geometry frame in the body frame
  Shape shape = Shape::kBox;
  Vec3 dims{0, 0, 0};     // box half extents; cylinder (radius, half length, -); sphere radius
};

SimTK::Transform ToTransform(const urdf::Pose& pose) {
  const urdf::Rotation& r = pose.rotation;
  return SimTK::Transform(SimTK::Rotation(SimTK::Quaternion(r.w, r.x, r.y, r.z)),
                          Vec3(pose.position.x, pose.position.y, pose.position.z));
}

Eigen::Vector3d ToEigen(const Vec3& v) { return {v[0], v[1], v[2]}; }
Vec3 ToVec3(const Eigen::Vector3d& v) { return Vec3(v[0], v[1], v[2]); }
Eigen::Quaterniond ToEigen(const SimTK::Rotation& R) {
  const SimTK::Quaternion q = R.convertRotationToQuaternion();
  return Eigen::Quaterniond(q[0], q[1], q[2], q[3]);
}
double TiltOf(const SimTK::Rotation& R) {
  return std::acos(std::clamp(R[2][2], -1.0, 1.0));  // angle between the frame's z and W's z
}

enum class BallPhase { kIdle, kSwinging, kContact, kAfter };

}  // namespace

struct Simulator::Impl {
  explicit Impl(const SimConfig& c);

  void BuildModel();
  void ParkBall(State& s) const;
  double StepIntegratorTo(double t_end);
  void SetTorques(const JointVector& tau);
  void UpdateOutputs();
  void UpdateDisturbance();
  void FinishDisturbance(const std::string& message);
  JointVector FallbackTorque() const;
  double Noise(const NoiseConfig& n) {
    return n.std > 0.0 ? n.bias + n.std * normal_(rng_) : n.bias;
  }

  SimConfig config_;
  std::unique_ptr<SimbodyRobot> robot_;
  SimTK::Force::DiscreteForces actuators_;
  GroundContactForce* ground_ = nullptr;  // owned by the force subsystem
  SphereBoxForce* ball_contact_ = nullptr;
  PushForce* push_ = nullptr;
  MobilizedBody::Translation pivot_;
  MobilizedBody::Universal ball_;
  std::unique_ptr<TimeStepper> integ_;

  std::vector<SimTK::MobilizedBodyIndex> robot_bodies_;
  std::array<SimTK::MobilizedBodyIndex, kNumFeet> feet_;
  std::array<Vec3, kNumFeet> sole_centre_F_;
  std::vector<CollisionShape> shapes_;  // every non-foot collision geometry
  SimTK::Transform X_TBox_;             // torso collision box centre in T
  Vec3 torso_half_;                     // its half extents
  JointVector effort_;
  double robot_mass_ = 0.0;

  std::uint64_t tick_ = 0;
  JointVector tau_ = JointVector::Zero();       // for the current tick
  JointVector tau_last_ = JointVector::Zero();  // applied during the previous tick
  bool command_this_tick_ = false;
  bool has_accepted_ = false;
  std::uint64_t last_accepted_tick_ = 0;
  std::uint32_t rejected_ = 0, clipped_ = 0, fallback_ticks_ = 0;

  std::mt19937 rng_;
  std::normal_distribution<double> normal_{0.0, 1.0};
  SensorSample sensor_;
  GroundTruthSample truth_;
  SurvivalMonitor survival_;

  // Disturbances.
  std::optional<DisturbanceOutcome> current_;
  std::optional<DisturbanceOutcome> finished_;
  BallPhase ball_phase_ = BallPhase::kIdle;
  double expected_hit_time_ = 0.0;
  double last_ball_force_time_ = -1.0;
  bool push_running_ = false;
  double push_end_ = 0.0;
  bool disturbance_active_ = false;
  bool hit_marked_ = false;
};

Simulator::Impl::Impl(const SimConfig& c) : config_(c), survival_(c.survival) { BuildModel(); }

void Simulator::Impl::BuildModel() {
  std::vector<std::string> names(kJointNames.begin(), kJointNames.end());
  robot_ = BuildSimbodyRobot(config_.urdf_path, names, config_.gravity);
  SimbodyRobot& r = *robot_;
  const urdf::ModelInterfaceSharedPtr model = urdf::parseURDFFile(config_.urdf_path);
  if (!model) throw std::runtime_error("Simulator: cannot parse URDF '" + config_.urdf_path + "'");

  actuators_ = SimTK::Force::DiscreteForces(r.forces, r.matter);
  for (int j = 0; j < kNumJoints; ++j) {
    const urdf::JointConstSharedPtr uj = model->getJoint(kJointNames[j]);
    effort_[j] = uj->limits ? uj->limits->effort : kInf;
    if (!(effort_[j] > 0.0)) effort_[j] = kInf;
    if (config_.joints.urdf_damping && uj->dynamics && uj->dynamics->damping > 0.0) {
      SimTK::Force::MobilityLinearDamper(r.forces, r.joints[j], SimTK::MobilizerUIndex(0),
                                         uj->dynamics->damping);
    }
    if (config_.joints.limit_stiffness > 0.0 && uj->limits && uj->type == urdf::Joint::REVOLUTE) {
      SimTK::Force::MobilityLinearStop(r.forces, r.joints[j], SimTK::MobilizerQIndex(0),
                                       config_.joints.limit_stiffness,
                                       config_.joints.limit_dissipation, uj->limits->lower,
                                       uj->limits->upper);
    }
  }

  // Geometry from the URDF collision elements.
  bool have_torso_box = false;
  std::vector<SoleSphere> spheres;
  for (const auto& [name, index] : r.link_index) {
    robot_bodies_.push_back(index);
    const urdf::LinkConstSharedPtr link = model->getLink(name);
    const int foot = name == kFootLinkNames[0] ? 0 : name == kFootLinkNames[1] ? 1 : -1;
    for (const urdf::CollisionSharedPtr& col : link->collision_array) {
      if (!col || !col->geometry) continue;
      const SimTK::Transform X_BG = ToTransform(col->origin);
      CollisionShape cs;
      cs.body = index;
      cs.X_BG = X_BG;
      if (col->geometry->type == urdf::Geometry::BOX) {
        const auto& b = static_cast<const urdf::Box&>(*col->geometry);
        cs.shape = Shape::kBox;
        cs.dims = Vec3(b.dim.x / 2, b.dim.y / 2, b.dim.z / 2);
      } else if (col->geometry->type == urdf::Geometry::CYLINDER) {
        const auto& cy = static_cast<const urdf::Cylinder&>(*col->geometry);
        cs.shape = Shape::kCylinder;
        cs.dims = Vec3(cy.radius, cy.length / 2, 0);
      } else if (col->geometry->type == urdf::Geometry::SPHERE) {
        cs.shape = Shape::kSphere;
        cs.dims = Vec3(static_cast<const urdf::Sphere&>(*col->geometry).radius, 0, 0);
      } else {
        continue;  // meshes: not used by the Stork robot
      }
      if (foot >= 0) {
        if (cs.shape != Shape::kBox) continue;
        // Sole spheres on a points_x x points_y grid over the sole (corners included), their
        // lowest points on the sole plane.
        const GroundContactConfig& g = config_.ground_contact;
        const Vec3 c = X_BG.p();
        sole_centre_F_[foot] = Vec3(c[0], c[1], c[2] - cs.dims[2]);
        for (int ix = 0; ix < g.points_x; ++ix) {
          for (int iy = 0; iy < g.points_y; ++iy) {
            const double fx = -1.0 + 2.0 * ix / (g.points_x - 1);
            const double fy = -1.0 + 2.0 * iy / (g.points_y - 1);
            if (ix > 0 && ix < g.points_x - 1 && iy > 0 && iy < g.points_y - 1) continue;  // rim only
            SoleSphere s;
            s.foot = foot;
            s.body = r.matter.getMobilizedBody(index);
            s.p_BS = X_BG * Vec3(fx * cs.dims[0], fy * cs.dims[1], -cs.dims[2] + g.sphere_radius);
            spheres.push_back(s);
          }
        }
        feet_[foot] = index;
      } else {
        shapes_.push_back(cs);
        if (name == kBaseLinkName && cs.shape == Shape::kBox && !have_torso_box) {
          X_TBox_ = X_BG;
          torso_half_ = cs.dims;
          have_torso_box = true;
        }
      }
    }
  }
  std::sort(robot_bodies_.begin(), robot_bodies_.end());
  if (!have_torso_box) throw std::runtime_error("Simulator: the torso has no collision box in " + config_.urdf_path);
  for (int f = 0; f < kNumFeet; ++f) {
    if (!feet_[f].isValid()) {
      throw std::runtime_error(std::string("Simulator: foot link '") + kFootLinkNames[f] +
                               "' has no collision box in " + config_.urdf_path);
    }
  }

  const GroundContactConfig& g = config_.ground_contact;
  GroundContactParams gp;
  gp.stiffness = g.stiffness;
  gp.dissipation = g.dissipation;
  gp.static_friction = g.static_friction;
  gp.dynamic_friction = g.dynamic_friction;
  gp.viscous_friction = g.viscous_friction;
  gp.transition_velocity = g.transition_velocity;
  gp.radius = g.sphere_radius;
  gp.friction = g.friction == "regularised" ? FrictionModel::kRegularised : FrictionModel::kBristle;
  gp.tangential_stiffness_ratio = g.tangential_stiffness_ratio;
  gp.tangential_dissipation = g.tangential_dissipation;
  ground_ = new GroundContactForce(r.forces, std::move(spheres), gp);
  SimTK::Force::Custom(r.forces, ground_);

  // The pendulum ball: Ground -> pivot (Translation, locked where the ball is released) ->
  // rod (Universal at the pivot) -> a unit point mass at rod_length below the pivot.
  pivot_ = MobilizedBody::Translation(
      r.matter.Ground(), SimTK::Transform(),
      SimTK::Body::Rigid(SimTK::MassProperties(1.0, Vec3(0), SimTK::Inertia(0.01))),
      SimTK::Transform());
  ball_ = MobilizedBody::Universal(
      pivot_, SimTK::Transform(),
      SimTK::Body::Rigid(SimTK::MassProperties(1.0, Vec3(0), SimTK::Inertia(0))),
      SimTK::Transform(Vec3(0, 0, config_.ball.rod_length)));
  ball_contact_ = new SphereBoxForce(r.forces, r.base, X_TBox_, torso_half_, ball_,
                                     config_.ball.stiffness, config_.ball.dissipation);
  ball_contact_->set_enabled(false);
  SimTK::Force::Custom(r.forces, ball_contact_);
  push_ = new PushForce(r.matter);
  SimTK::Force::Custom(r.forces, push_);

  r.system.realizeTopology();
  State s = r.system.getDefaultState();
  r.system.realize(s, Stage::Position);
  robot_mass_ = 0.0;
  for (SimTK::MobilizedBodyIndex b : robot_bodies_) {
    robot_mass_ += r.matter.getMobilizedBody(b).getBodyMass(s);
  }
  integ_ = MakeIntegrator(r.system, config_.integrator);
  if (gp.friction == FrictionModel::kBristle) {
    integ_->setPostStepHook([this](State& st) { ground_->UpdateAnchors(st); });
  }
}

void Simulator::Impl::ParkBall(State& s) const {
  pivot_.lockAt(s, Vec3(0, 0, -100.0 - config_.ball.rod_length));  // far below the ground
  ball_.lockAt(s, SimTK::Vec2(0, 0));
}

void Simulator::Impl::SetTorques(const JointVector& tau) {
  State& s = integ_->updAdvancedState();
  for (int j = 0; j < kNumJoints; ++j) {
    actuators_.setOneMobilityForce(s, robot_->joints[j], SimTK::MobilizerUIndex(0), tau[j]);
  }
  integ_->reinitialize(Stage::Dynamics);
}

JointVector Simulator::Impl::FallbackTorque() const {
  const State& s = integ_->getAdvancedState();
  JointVector tau;
  for (int j = 0; j < kNumJoints; ++j) {
    tau[j] = -config_.command.fallback_damping * robot_->joints[j].getRate(s);
  }
  return tau;
}

// Integrates to t_end, sampling disturbance forces after every internal step. Returns the time.
double Simulator::Impl::StepIntegratorTo(double t_end) {
  while (integ_->getTime() < t_end) {
    const double t0 = integ_->getTime();
    integ_->stepTo(t_end);
    const double h = integ_->getTime() - t0;
    if (h <= 0.0) continue;
    if (!current_ || current_->done) continue;
    const State& s = integ_->getState();
    if (ball_phase_ == BallPhase::kSwinging || ball_phase_ == BallPhase::kContact) {
      const double f = ball_contact_->ForceOnBox(s).norm();
      if (f > 0.0) {
        current_->contact_duration += h;
        current_->peak_force = std::max(current_->peak_force, f);
        if (current_->contact_start_time < 0.0) current_->contact_start_time = integ_->getTime() - h;
        last_ball_force_time_ = integ_->getTime();
      }
    }
    if (push_running_ && push_->active()) {
      const Vec3& f = push_->force();
      current_->impulse += h * ToEigen(f);
      current_->contact_duration += h;
      current_->peak_force = std::max(current_->peak_force, f.norm());
    }
  }
  return integ_->getTime();
}

void Simulator::Impl::UpdateDisturbance() {
  if (!current_ || current_->done) return;
  const double t = integ_->getTime();
  DisturbanceOutcome& o = *current_;
  if (o.kind == DisturbanceKind::kBall) {
    State& s = integ_->updAdvancedState();
    if (ball_phase_ == BallPhase::kSwinging) {
      if (o.contact_start_time >= 0.0) {
        ball_phase_ = BallPhase::kContact;
        survival_.MarkHit(o.contact_start_time, truth_.com_position);
      } else if (t > o.start_time + 3.0 * expected_hit_time_ + 0.5) {
        ParkBall(s);
        ball_contact_->set_enabled(false);
        integ_->reinitialize(Stage::Instance);
        ball_phase_ = BallPhase::kIdle;
        FinishDisturbance("ball did not hit the torso");
        return;
      }
    }
    if (ball_phase_ == BallPhase::kContact && t - last_ball_force_time_ >= 2e-3 - 1e-12) {
      // Contact over: read the impulse, catch the ball so it cannot strike again.
      o.impulse = ToEigen(ball_contact_->Impulse(s));
      o.impulse_norm = o.impulse.norm();
      ParkBall(s);
      ball_contact_->set_enabled(false);
      integ_->reinitialize(Stage::Instance);
      ball_phase_ = BallPhase::kAfter;
    }
    if (ball_phase_ == BallPhase::kAfter &&
        (survival_.recovery_window_over(t) || !survival_.verdict().alive)) {
      ball_phase_ = BallPhase::kIdle;
      FinishDisturbance("");
    }
  } else {
    o.impulse_norm = o.impulse.norm();
    if (!push_running_ && (survival_.recovery_window_over(t) || !survival_.verdict().alive)) {
      FinishDisturbance("");
    }
  }
}

void Simulator::Impl::FinishDisturbance(const std::string& message) {
  DisturbanceOutcome& o = *current_;
  o.done = true;
  o.state = DisturbanceState::kDone;
  o.impulse_norm = o.impulse.norm();
  o.survived = survival_.verdict().alive;
  o.failure = survival_.verdict().failure;
  o.message = message.empty() ? survival_.verdict().Describe() : message;
  if (o.message.size() > 95) o.message.resize(95);
  finished_ = o;
  disturbance_active_ = false;
}

void Simulator::Impl::UpdateOutputs() {
  SimbodyRobot& r = *robot_;
  const State& s = integ_->getAdvancedState();
  r.system.realize(s, Stage::Acceleration);
  const double t = s.getTime();
  const TickStamp stamp{tick_, static_cast<std::int64_t>(std::llround(t * 1e9))};

  // Ground truth: base and joints.
  GroundTruthSample& g = truth_;
  g.stamp = stamp;
  g.state.stamp = stamp;
  const SimTK::Transform& X_WT = r.base.getBodyTransform(s);
  g.state.base_position = ToEigen(X_WT.p());
  g.state.base_orientation = ToEigen(X_WT.R());
  g.state.base_linear_velocity = ToEigen(r.base.getBodyOriginVelocity(s));
  g.state.base_angular_velocity = ToEigen(r.base.getBodyAngularVelocity(s));
  for (int j = 0; j < kNumJoints; ++j) {
    g.state.joint_position[j] = r.joints[j].getAngle(s);
    g.state.joint_velocity[j] = r.joints[j].getRate(s);
  }
  // Robot-only CoM and centroidal momentum (the ball bodies are not part of the robot).
  Vec3 mc(0), mv(0);
  for (SimTK::MobilizedBodyIndex b : robot_bodies_) {
    const MobilizedBody& mb = r.matter.getMobilizedBody(b);
    const SimTK::MassProperties& mp = mb.getBodyMassProperties(s);
    mc += mp.getMass() * mb.findStationLocationInGround(s, mp.getMassCenter());
    mv += mp.getMass() * mb.findStationVelocityInGround(s, mp.getMassCenter());
  }
  const Vec3 com = mc / robot_mass_, vcom = mv / robot_mass_;
  Vec3 h(0);
  for (SimTK::MobilizedBodyIndex b : robot_bodies_) {
    const MobilizedBody& mb = r.matter.getMobilizedBody(b);
    const SimTK::MassProperties& mp = mb.getBodyMassProperties(s);
    const SimTK::Rotation& R = mb.getBodyRotation(s);
    const SimTK::Inertia I_W = mp.calcCentralInertia().reexpress(~R);
    const Vec3 w = mb.getBodyAngularVelocity(s);
    const Vec3 pc = mb.findStationLocationInGround(s, mp.getMassCenter()) - com;
    const Vec3 vc = mb.findStationVelocityInGround(s, mp.getMassCenter()) - vcom;
    h += I_W * w + mp.getMass() * SimTK::cross(pc, vc);
  }
  g.com_position = ToEigen(com);
  g.com_velocity = ToEigen(vcom);
  g.centroidal_angular_momentum = ToEigen(h);

  // Feet: poses and ground wrenches (about F's origin) from the sole spheres.
  std::array<Vec3, kNumFeet> f_W{Vec3(0), Vec3(0)}, m_W{Vec3(0), Vec3(0)};
  std::array<SimTK::Transform, kNumFeet> X_WF;
  for (int f = 0; f < kNumFeet; ++f) X_WF[f] = r.matter.getMobilizedBody(feet_[f]).getBodyTransform(s);
  for (std::size_t i = 0; i < ground_->spheres().size(); ++i) {
    Vec3 fi(0), pi(0);
    if (!ground_->SphereForce(s, i, fi, pi)) continue;
    const int f = ground_->spheres()[i].foot;
    f_W[f] += fi;
    m_W[f] += SimTK::cross(pi - X_WF[f].p(), fi);
  }
  SurvivalInput in;
  in.time = t;
  for (int f = 0; f < kNumFeet; ++f) {
    g.foot_position[f] = ToEigen(X_WF[f].p());
    g.foot_orientation[f] = ToEigen(X_WF[f].R());
    g.foot_normal_force[f] = f_W[f][2];
    in.normal_force[f] = f_W[f][2];
    in.sole_position[f] = ToEigen(X_WF[f] * sole_centre_F_[f]);
    in.sole_tilt[f] = TiltOf(X_WF[f].R());
  }
  g.torso_tilt = TiltOf(X_WT.R());
  in.torso_tilt = g.torso_tilt;
  in.com = g.com_position;
  double lowest = kInf;
  for (const CollisionShape& cs : shapes_) {
    const SimTK::Transform X_WG = r.matter.getMobilizedBody(cs.body).getBodyTransform(s) * cs.X_BG;
    const SimTK::Rotation& R = X_WG.R();
    double z = X_WG.p()[2];
    if (cs.shape == Shape::kBox) {
      for (int k = 0; k < 3; ++k) z -= cs.dims[k] * std::abs(R[2][k]);
    } else if (cs.shape == Shape::kCylinder) {
      const double az = std::abs(R[2][2]);  // cylinder axis = geometry z
      z -= cs.dims[1] * az + cs.dims[0] * std::sqrt(std::max(0.0, 1.0 - az * az));
    } else {
      z -= cs.dims[0];
    }
    lowest = std::min(lowest, z);
  }
  in.lowest_body_point = lowest;
  survival_.Update(in);
  const Verdict& v = survival_.verdict();
  g.stance_slip = survival_.stance_slip();
  g.stance_tilt = survival_.stance_tilt();
  g.com_excursion = survival_.com_excursion();
  g.one_foot_phase = survival_.one_foot_phase();
  g.stance_foot = survival_.stance_foot();
  g.alive = v.alive;
  g.failure = v.failure;
  g.rejected_commands = rejected_;
  g.clipped_commands = clipped_;
  g.fallback_ticks = fallback_ticks_;

  // Sensors.
  SensorSample& y = sensor_;
  y.stamp = stamp;
  for (int j = 0; j < kNumJoints; ++j) {
    y.joint_position[j] = g.state.joint_position[j] + Noise(config_.sensors.encoder);
    y.joint_velocity[j] = g.state.joint_velocity[j] + Noise(config_.sensors.joint_velocity);
  }
  y.joint_torque = tau_last_;
  const SensorConfig& sc = config_.sensors;
  Eigen::Vector3d dtheta(Noise(sc.imu_orientation), Noise(sc.imu_orientation), Noise(sc.imu_orientation));
  Eigen::Quaterniond q_noise = Eigen::Quaterniond::Identity();
  if (dtheta.norm() > 0.0) q_noise = Eigen::Quaterniond(Eigen::AngleAxisd(dtheta.norm(), dtheta.normalized()));
  y.imu_orientation = (g.state.base_orientation * q_noise).normalized();
  const SimTK::Rotation& R_WT = X_WT.R();
  const Vec3 w_T = ~R_WT * r.base.getBodyAngularVelocity(s);
  const Vec3 a_W = r.base.getBodyOriginAcceleration(s);
  const Vec3 spec_T = ~R_WT * (a_W + Vec3(0, 0, config_.gravity));
  for (int k = 0; k < 3; ++k) {
    y.imu_angular_velocity[k] = w_T[k] + Noise(sc.gyro);
    y.imu_linear_acceleration[k] = spec_T[k] + Noise(sc.accelerometer);
  }
  for (int f = 0; f < kNumFeet; ++f) {
    const Vec3 fF = ~X_WF[f].R() * f_W[f];
    const Vec3 mF = ~X_WF[f].R() * m_W[f];
    for (int k = 0; k < 3; ++k) {
      y.foot_wrench[f].force[k] = fF[k] + Noise(sc.foot_force);
      y.foot_wrench[f].torque[k] = mF[k] + Noise(sc.foot_torque);
    }
  }
}

// ---- Simulator ----------------------------------------------------------------------------

Simulator::Simulator(const SimConfig& config) : impl_(std::make_unique<Impl>(config)) { Reset(); }
Simulator::~Simulator() = default;

void Simulator::Reset() {
  Impl& m = *impl_;
  SimbodyRobot& r = *m.robot_;
  State s = r.system.getDefaultState();
  m.ParkBall(s);
  m.ball_contact_->set_enabled(false);
  m.push_->Clear();
  r.system.realize(s, Stage::Instance);
  Eigen::VectorXd q = Eigen::VectorXd::Zero(r.nq()), v = Eigen::VectorXd::Zero(r.nv());
  q[3] = 1.0;
  q.tail<kNumJoints>() = StanceJointTargets(m.config_.stance);
  r.SetState(s, q, v);
  r.system.realize(s, Stage::Position);
  // Lift the robot so that the soles sit at the static contact depth of an even load.
  double z_min = kInf;
  for (const SoleSphere& sp : m.ground_->spheres()) {
    z_min = std::min(z_min, sp.body.findStationLocationInGround(s, sp.p_BS)[2] -
                                m.config_.ground_contact.sphere_radius);
  }
  const double load = m.robot_mass_ * m.config_.gravity / static_cast<double>(m.ground_->spheres().size());
  const double depth = std::pow(load / m.config_.ground_contact.stiffness, 2.0 / 3.0);
  q[2] = -z_min - depth;
  r.SetState(s, q, v);
  for (int j = 0; j < kNumJoints; ++j) {
    m.actuators_.setOneMobilityForce(s, r.joints[j], SimTK::MobilizerUIndex(0), 0.0);
  }
  s.setTime(0.0);
  m.integ_->initialize(s);
  m.current_.reset();
  m.ball_phase_ = BallPhase::kIdle;
  m.push_running_ = false;

  // Settle under the stance PD hold, then start at rest at t = 0.
  const double dt = m.config_.control_period;
  const int n = static_cast<int>(std::llround(m.config_.stance.settle_time / dt));
  for (int k = 0; k < n; ++k) {
    const State& a = m.integ_->getAdvancedState();
    JointVector jq, jqd;
    for (int j = 0; j < kNumJoints; ++j) {
      jq[j] = r.joints[j].getAngle(a);
      jqd[j] = r.joints[j].getRate(a);
    }
    m.SetTorques(StanceHoldTorque(m.config_.stance, jq, jqd));
    m.StepIntegratorTo((k + 1) * dt);
  }
  // Start at rest with the hold torques of the settled pose applied, so that the first
  // sensor sample (accelerometer, joint_torque) is that of a robot standing still.
  State settled = m.integ_->getAdvancedState();
  for (int j = 0; j < kNumJoints; ++j) r.joints[j].setRate(settled, 0.0);
  r.base.setU(settled, SimTK::Vec6(0));
  m.ball_contact_->ResetImpulse(settled);
  JointVector jq, zero = JointVector::Zero();
  for (int j = 0; j < kNumJoints; ++j) jq[j] = r.joints[j].getAngle(settled);
  const JointVector hold = n > 0 ? StanceHoldTorque(m.config_.stance, jq, zero) : zero;
  for (int j = 0; j < kNumJoints; ++j) {
    m.actuators_.setOneMobilityForce(settled, r.joints[j], SimTK::MobilizerUIndex(0), hold[j]);
  }
  settled.setTime(0.0);
  m.integ_->initialize(settled);

  m.tick_ = 0;
  m.tau_ = hold;
  m.tau_last_ = hold;
  m.command_this_tick_ = false;
  m.has_accepted_ = false;
  m.last_accepted_tick_ = 0;
  m.rejected_ = m.clipped_ = m.fallback_ticks_ = 0;
  m.rng_.seed(m.config_.sensors.seed);
  m.normal_.reset();
  m.survival_.Reset();
  m.current_.reset();
  m.finished_.reset();
  m.disturbance_active_ = false;
  m.UpdateOutputs();
}

const SensorSample& Simulator::Sense() const { return impl_->sensor_; }
const GroundTruthSample& Simulator::Truth() const { return impl_->truth_; }

CommandResult Simulator::ApplyCommand(std::uint64_t tick, const double* torque, std::size_t n) {
  Impl& m = *impl_;
  CommandResult res;
  auto reject = [&](CommandStatus st) {
    ++m.rejected_;
    m.truth_.rejected_commands = m.rejected_;
    res.status = st;
    res.message = ToString(st);
    return res;
  };
  if (n != static_cast<std::size_t>(kNumJoints) || torque == nullptr) {
    return reject(CommandStatus::kRejectedWrongSize);
  }
  for (std::size_t j = 0; j < n; ++j) {
    if (!std::isfinite(torque[j])) return reject(CommandStatus::kRejectedNonFinite);
  }
  if (tick > m.tick_) return reject(CommandStatus::kRejectedFutureTick);
  if (m.tick_ - tick > static_cast<std::uint64_t>(m.config_.command.max_age_ticks) ||
      (m.has_accepted_ && tick < m.last_accepted_tick_)) {
    return reject(CommandStatus::kRejectedOldTick);
  }
  if (m.command_this_tick_) return reject(CommandStatus::kRejectedDuplicate);
  for (int j = 0; j < kNumJoints; ++j) {
    const double lim = m.effort_[j];
    double t = torque[j];
    if (t > lim || t < -lim) {
      t = std::clamp(t, -lim, lim);
      ++res.clipped_joints;
    }
    m.tau_[j] = t;
  }
  if (res.clipped_joints > 0) {
    ++m.clipped_;
    m.truth_.clipped_commands = m.clipped_;
    res.message = "accepted, clipped to the URDF effort limits";
  } else {
    res.message = "accepted";
  }
  m.command_this_tick_ = true;
  m.has_accepted_ = true;
  m.last_accepted_tick_ = tick;
  return res;
}

CommandResult Simulator::ApplyCommand(const TorqueCommand& command) {
  return ApplyCommand(command.stamp.tick, command.torque.data(), kNumJoints);
}

void Simulator::ApplyFallback() {
  Impl& m = *impl_;
  m.tau_ = m.FallbackTorque();
  m.command_this_tick_ = false;  // Step() counts the fallback tick and recomputes it
}

void Simulator::Step() {
  Impl& m = *impl_;
  if (!m.command_this_tick_) {
    m.tau_ = m.FallbackTorque();
    ++m.fallback_ticks_;
  }
  m.SetTorques(m.tau_);
  const double t_end = static_cast<double>(m.tick_ + 1) * m.config_.control_period;
  try {
    if (m.push_running_ && m.push_end_ < t_end) {
      m.StepIntegratorTo(m.push_end_);
      m.push_->Clear();
      m.push_running_ = false;
      m.integ_->updAdvancedState().invalidateAllCacheAtOrAbove(Stage::Dynamics);
      m.integ_->reinitialize(Stage::Dynamics);
    }
    m.StepIntegratorTo(t_end);
  } catch (const std::exception& e) {
    throw std::runtime_error(std::string("Simulator::Step: integration failed at tick ") +
                             std::to_string(m.tick_) + ": " + e.what() + " (call Reset())");
  }
  const SimTK::Vector& y = m.integ_->getAdvancedState().getY();
  for (int i = 0; i < y.size(); ++i) {
    if (!std::isfinite(y[i])) {
      throw std::runtime_error("Simulator::Step: non-finite state at tick " +
                               std::to_string(m.tick_) + " (call Reset())");
    }
  }
  ++m.tick_;
  m.tau_last_ = m.tau_;
  m.command_this_tick_ = false;
  m.UpdateOutputs();
  m.UpdateDisturbance();
}

std::uint64_t Simulator::tick() const { return impl_->tick_; }
double Simulator::time() const { return impl_->integ_->getTime(); }
std::uint64_t Simulator::integrator_steps() const {
  return static_cast<std::uint64_t>(impl_->integ_->getNumStepsTaken());
}
const SimConfig& Simulator::config() const { return impl_->config_; }
const Verdict& Simulator::verdict() const { return impl_->survival_.verdict(); }
const JointVector& Simulator::effort_limits() const { return impl_->effort_; }

const JointVector& Simulator::applied_torque() const { return impl_->tau_; }

Eigen::Vector3d Simulator::BallPosition() const {
  return ToEigen(impl_->ball_.getBodyOriginLocation(impl_->integ_->getAdvancedState()));
}

const std::optional<DisturbanceOutcome>& Simulator::CurrentDisturbance() const {
  return impl_->current_;
}

std::optional<DisturbanceOutcome> Simulator::TakeFinishedDisturbance() {
  std::optional<DisturbanceOutcome> out;
  out.swap(impl_->finished_);
  return out;
}

DisturbanceOutcome Simulator::StartBall(const BallSpec& spec) {
  Impl& m = *impl_;
  DisturbanceOutcome o;
  o.id = spec.id;
  o.kind = DisturbanceKind::kBall;
  o.start_time = time();
  const BallConfig& bc = m.config_.ball;
  if (auto err = CheckBallSpec(spec, bc.rod_length)) {
    o.message = *err;
    return o;
  }
  if (m.disturbance_active_) {
    o.message = "disturbance " + std::to_string(m.current_->id) + " still active";
    return o;
  }
  const double radius = spec.radius > 0.0 ? spec.radius : bc.default_radius;
  const double drop = spec.drop_height > 0.0 ? spec.drop_height : bc.default_drop_height;
  // The struck point: on the face's vertical centre line at impact_height above the ground.
  const State& a = m.integ_->getAdvancedState();
  const SimTK::Transform X_WBx = m.robot_->base.getBodyTransform(a) * m.X_TBox_;
  const bool front = spec.from == BallFrom::kFront;
  const Vec3 face_Bx = front ? Vec3(m.torso_half_[0], 0, 0) : Vec3(0, m.torso_half_[1], 0);
  const SimTK::Rotation& R = X_WBx.R();
  const double z_Bx = (bc.impact_height - X_WBx.p()[2] - (R * face_Bx)[2]) / R[2][2];
  if (std::abs(z_Bx) > m.torso_half_[2]) {
    o.message = "impact height " + std::to_string(bc.impact_height) + " m is not on the torso face";
    return o;
  }
  const Vec3 p_impact = X_WBx * (face_Bx + Vec3(0, 0, z_Bx));
  const Vec3 e = front ? Vec3(1, 0, 0) : Vec3(0, 1, 0);
  const Vec3 p_bottom = p_impact + radius * e;  // ball centre at the bottom of its swing
  const Vec3 p_pivot = p_bottom + Vec3(0, 0, bc.rod_length);
  const double theta = std::acos(1.0 - drop / bc.rod_length);
  State& s = m.integ_->updAdvancedState();
  m.pivot_.lockAt(s, p_pivot);
  m.ball_.unlock(s);
  m.ball_.setOneQ(s, 0, front ? 0.0 : theta);
  m.ball_.setOneQ(s, 1, front ? -theta : 0.0);
  m.ball_.setOneU(s, 0, 0.0);
  m.ball_.setOneU(s, 1, 0.0);
  m.ball_contact_->set_radius(radius);
  m.ball_contact_->set_ball_force_scale(1.0 / spec.mass);
  m.ball_contact_->set_enabled(true);
  m.ball_contact_->ResetImpulse(s);
  s.invalidateAllCacheAtOrAbove(Stage::Instance);
  m.integ_->reinitialize(Stage::Instance);
  m.ball_phase_ = BallPhase::kSwinging;
  m.last_ball_force_time_ = -1.0;
  // Quarter period of a pendulum of amplitude theta (second-order series).
  m.expected_hit_time_ = 0.5 * SimTK::Pi * std::sqrt(bc.rod_length / m.config_.gravity) *
                         (1.0 + theta * theta / 16.0);
  o.state = DisturbanceState::kAccepted;
  o.message = "ball accepted";
  m.current_ = o;
  m.disturbance_active_ = true;
  return o;
}

DisturbanceOutcome Simulator::StartPush(const PushSpec& spec) {
  Impl& m = *impl_;
  DisturbanceOutcome o;
  o.id = spec.id;
  o.kind = DisturbanceKind::kPush;
  o.start_time = time();
  if (auto err = CheckPushSpec(spec)) {
    o.message = *err;
    return o;
  }
  const auto it = m.robot_->link_index.find(spec.body);
  if (it == m.robot_->link_index.end()) {
    o.message = "push body '" + spec.body + "' is not a link of the robot";
    return o;
  }
  if (m.disturbance_active_) {
    o.message = "disturbance " + std::to_string(m.current_->id) + " still active";
    return o;
  }
  m.push_->Set(it->second, ToVec3(spec.point), spec.force * ToVec3(spec.direction.normalized()));
  m.integ_->updAdvancedState().invalidateAllCacheAtOrAbove(Stage::Dynamics);
  m.integ_->reinitialize(Stage::Dynamics);
  m.push_running_ = true;
  m.push_end_ = time() + spec.duration;
  o.state = DisturbanceState::kAccepted;
  o.contact_start_time = time();
  o.message = "push accepted";
  m.current_ = o;
  m.disturbance_active_ = true;
  m.survival_.MarkHit(time(), m.truth_.com_position);
  return o;
}

}  // namespace stork::sim
