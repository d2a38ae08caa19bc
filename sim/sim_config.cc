#include "sim/sim_config.h"

#include "config/config.h"

namespace stork::sim {
namespace {

using config::InRange;
using config::NonNegative;
using config::Positive;
using config::Section;

void ReadNoise(const Section& s, NoiseConfig& n) {
  s.RejectUnknownKeys({"std", "bias"});
  s.Get("std", n.std, NonNegative());
  s.Get("bias", n.bias);
}

SimConfig Read(const Section& root) {
  SimConfig c;
  root.RejectUnknownKeys({"urdf", "gravity", "control_period", "integrator", "ground_contact",
                          "joints", "command", "stance", "ball", "sensors", "survival"});
  if (!root.Has("urdf")) root.Fail("urdf", "required: path of the robot URDF");
  root.Get("urdf", c.urdf_path);
  if (c.urdf_path.empty()) root.Fail("urdf", "must not be empty");
  c.urdf_path = root.ResolvePath(c.urdf_path);
  root.Get("gravity", c.gravity, InRange(0.0, 100.0));
  root.Get("control_period", c.control_period, InRange(1e-5, 0.1));

  const Section in = root.Sub("integrator");
  in.RejectUnknownKeys({"method", "accuracy", "max_step", "fixed_step"});
  in.GetChoice("method", c.integrator.method,
               {"symplectic_euler", "semi_explicit_euler2", "runge_kutta_merson", "runge_kutta_3",
                "runge_kutta_feldberg", "verlet"});
  in.Get("accuracy", c.integrator.accuracy, InRange(1e-9, 0.1));
  in.Get("max_step", c.integrator.max_step, InRange(1e-7, 0.1));
  in.Get("fixed_step", c.integrator.fixed_step);
  if (c.integrator.max_step > c.control_period * (1 + 1e-12)) {
    in.Fail("max_step", "must be <= control_period (" + std::to_string(c.control_period) + " s)");
  }

  const Section gc = root.Sub("ground_contact");
  gc.RejectUnknownKeys({"stiffness", "dissipation", "static_friction", "dynamic_friction",
                        "viscous_friction", "transition_velocity", "sphere_radius", "points_x",
                        "points_y", "friction", "tangential_stiffness_ratio",
                        "tangential_dissipation"});
  GroundContactConfig& g = c.ground_contact;
  gc.Get("stiffness", g.stiffness, Positive());
  gc.Get("dissipation", g.dissipation, NonNegative());
  gc.Get("static_friction", g.static_friction, NonNegative());
  gc.Get("dynamic_friction", g.dynamic_friction, NonNegative());
  gc.Get("viscous_friction", g.viscous_friction, NonNegative());
  gc.Get("transition_velocity", g.transition_velocity, Positive());
  gc.GetChoice("friction", g.friction, {"bristle", "regularised"});
  gc.Get("tangential_stiffness_ratio", g.tangential_stiffness_ratio, InRange(1e-3, 10.0));
  gc.Get("tangential_dissipation", g.tangential_dissipation, NonNegative());
  gc.Get("sphere_radius", g.sphere_radius, InRange(1e-4, 0.05));
  gc.Get("points_x", g.points_x, InRange(2, 10));
  gc.Get("points_y", g.points_y, InRange(2, 10));
  if (g.dynamic_friction > g.static_friction) {
    gc.Fail("dynamic_friction", "must be <= static_friction (" + std::to_string(g.static_friction) + ")");
  }

  const Section jn = root.Sub("joints");
  jn.RejectUnknownKeys({"urdf_damping", "limit_stiffness", "limit_dissipation"});
  jn.Get("urdf_damping", c.joints.urdf_damping);
  jn.Get("limit_stiffness", c.joints.limit_stiffness, NonNegative());
  jn.Get("limit_dissipation", c.joints.limit_dissipation, NonNegative());

  const Section cm = root.Sub("command");
  cm.RejectUnknownKeys({"fallback_damping", "max_age_ticks"});
  cm.Get("fallback_damping", c.command.fallback_damping, InRange(0.0, 100.0));
  cm.Get("max_age_ticks", c.command.max_age_ticks, InRange(0, 1000000));

  const Section st = root.Sub("stance");
  st.RejectUnknownKeys({"knee", "settle_time", "kp", "kd"});
  st.Get("knee", c.stance.knee, InRange(0.0, 1.5));
  st.Get("settle_time", c.stance.settle_time, InRange(0.0, 10.0));
  st.Get("kp", c.stance.kp, NonNegative());
  st.Get("kd", c.stance.kd, NonNegative());

  const Section bl = root.Sub("ball");
  bl.RejectUnknownKeys({"rod_length", "impact_height", "default_radius", "default_drop_height",
                        "stiffness", "dissipation"});
  bl.Get("rod_length", c.ball.rod_length, InRange(0.1, 10.0));
  bl.Get("impact_height", c.ball.impact_height, Positive());
  bl.Get("default_radius", c.ball.default_radius, InRange(0.01, 0.5));
  bl.Get("default_drop_height", c.ball.default_drop_height, Positive());
  bl.Get("stiffness", c.ball.stiffness, Positive());
  bl.Get("dissipation", c.ball.dissipation, NonNegative());
  if (c.ball.default_drop_height > c.ball.rod_length) {
    bl.Fail("default_drop_height", "must be <= rod_length (" + std::to_string(c.ball.rod_length) + " m)");
  }

  const Section se = root.Sub("sensors");
  se.RejectUnknownKeys({"seed", "encoder", "joint_velocity", "imu_orientation", "gyro",
                        "accelerometer", "foot_force", "foot_torque"});
  int seed = static_cast<int>(c.sensors.seed);
  se.Get("seed", seed, NonNegative());
  c.sensors.seed = static_cast<std::uint32_t>(seed);
  ReadNoise(se.Sub("encoder"), c.sensors.encoder);
  ReadNoise(se.Sub("joint_velocity"), c.sensors.joint_velocity);
  ReadNoise(se.Sub("imu_orientation"), c.sensors.imu_orientation);
  ReadNoise(se.Sub("gyro"), c.sensors.gyro);
  ReadNoise(se.Sub("accelerometer"), c.sensors.accelerometer);
  ReadNoise(se.Sub("foot_force"), c.sensors.foot_force);
  ReadNoise(se.Sub("foot_torque"), c.sensors.foot_torque);

  const Section sv = root.Sub("survival");
  sv.RejectUnknownKeys({"liftoff_force", "liftoff_time", "touchdown_force", "stance_tilt_limit",
                        "stance_slip_limit", "torso_tilt_limit", "body_contact_margin",
                        "com_recovery_time", "com_recovery_tolerance"});
  SurvivalConfig& s = c.survival;
  sv.Get("liftoff_force", s.liftoff_force, NonNegative());
  sv.Get("liftoff_time", s.liftoff_time, NonNegative());
  sv.Get("touchdown_force", s.touchdown_force, Positive());
  sv.Get("stance_tilt_limit", s.stance_tilt_limit, InRange(0.0, 3.2));
  sv.Get("stance_slip_limit", s.stance_slip_limit, Positive());
  sv.Get("torso_tilt_limit", s.torso_tilt_limit, InRange(0.0, 3.2));
  sv.Get("body_contact_margin", s.body_contact_margin, InRange(-0.1, 0.1));
  sv.Get("com_recovery_time", s.com_recovery_time, Positive());
  sv.Get("com_recovery_tolerance", s.com_recovery_tolerance, Positive());
  if (s.touchdown_force < s.liftoff_force) {
    sv.Fail("touchdown_force", "must be >= liftoff_force (" + std::to_string(s.liftoff_force) + " N)");
  }
  c.source = root.file();
  return c;
}

}  // namespace

SimConfig DefaultSimConfig(const std::string& urdf) {
  SimConfig c;
  c.urdf_path = urdf;
  return c;
}

SimConfig LoadSimConfig(const std::string& yaml_path) {
  return Read(Section::LoadFile(yaml_path));
}

SimConfig LoadSimConfigString(const std::string& yaml, const std::string& name,
                              const std::string& base_dir) {
  return Read(Section::LoadString(yaml, name, base_dir));
}

JointVector StanceJointTargets(const StanceConfig& stance) {
  JointVector q = JointVector::Zero();
  for (int leg = 0; leg < 2; ++leg) {
    const int o = 5 * leg;
    q[o + 2] = -0.5 * stance.knee;  // hip pitch: thigh forward
    q[o + 3] = stance.knee;         // knee
    q[o + 4] = -0.5 * stance.knee;  // ankle pitch: sole parallel to the ground
  }
  return q;
}

JointVector StanceHoldTorque(const StanceConfig& stance, const JointVector& q, const JointVector& qd) {
  return stance.kp * (StanceJointTargets(stance) - q) - stance.kd * qd;
}

}  // namespace stork::sim
