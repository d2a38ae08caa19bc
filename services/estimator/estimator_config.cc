#include "estimator_config.h"

#include <cmath>
#include <stdexcept>

#include "config/config.h"

namespace stork::estimator {
namespace {

using config::InRange;
using config::NonNegative;
using config::Positive;
using config::Section;

EstimatorFileConfig Read(const Section& root) {
  EstimatorFileConfig f;
  f.source = root.file();
  EstimatorConfig& c = f.estimator;
  root.RejectUnknownKeys({"urdf", "qos_file", "contact", "kalman", "geometry", "joints",
                          "init_xy_origin", "nominal_period", "max_period",
                          "quaternion_tolerance"});
  if (!root.Has("urdf")) root.Fail("urdf", "required: path of the robot URDF");
  root.Get("urdf", f.urdf_path);
  if (f.urdf_path.empty()) root.Fail("urdf", "must not be empty");
  f.urdf_path = root.ResolvePath(f.urdf_path);
  root.Get("qos_file", f.qos_file);
  if (!f.qos_file.empty()) f.qos_file = root.ResolvePath(f.qos_file);

  const Section ct = root.Sub("contact");
  ct.RejectUnknownKeys({"on_force", "off_force"});
  ct.Get("on_force", c.contact.on_force, Positive());
  ct.Get("off_force", c.contact.off_force, NonNegative());
  if (c.contact.off_force >= c.contact.on_force) {
    ct.Fail("off_force", "must be < on_force (" + std::to_string(c.contact.on_force) + " N)");
  }

  const Section kf = root.Sub("kalman");
  kf.RejectUnknownKeys({"acceleration_process", "position_process", "stance_foot_process",
                        "swing_foot_process", "foot_position_noise", "foot_velocity_noise",
                        "foot_height_noise", "initial_position_std", "initial_velocity_std",
                        "initial_foot_std"});
  KalmanConfig& k = c.kalman;
  kf.Get("acceleration_process", k.acceleration_process, Positive());
  kf.Get("position_process", k.position_process, NonNegative());
  kf.Get("stance_foot_process", k.stance_foot_process, NonNegative());
  kf.Get("swing_foot_process", k.swing_foot_process, Positive());
  kf.Get("foot_position_noise", k.foot_position_noise, Positive());
  kf.Get("foot_velocity_noise", k.foot_velocity_noise, Positive());
  kf.Get("foot_height_noise", k.foot_height_noise, Positive());
  kf.Get("initial_position_std", k.initial_position_std, Positive());
  kf.Get("initial_velocity_std", k.initial_velocity_std, Positive());
  kf.Get("initial_foot_std", k.initial_foot_std, Positive());

  const Section ge = root.Sub("geometry");
  ge.RejectUnknownKeys({"sole_point", "ground_height", "sole_length", "sole_width",
                        "velocity_at_cop"});
  ge.Get("sole_point", c.geometry.sole_point_F, InRange(-1.0, 1.0));
  ge.Get("ground_height", c.geometry.ground_height, InRange(-1.0, 1.0));
  ge.Get("sole_length", c.geometry.sole_length, InRange(0.0, 1.0));
  ge.Get("sole_width", c.geometry.sole_width, InRange(0.0, 1.0));
  ge.Get("velocity_at_cop", c.geometry.velocity_at_cop);

  const Section jn = root.Sub("joints");
  jn.RejectUnknownKeys({"position_cutoff_hz", "velocity_cutoff_hz"});
  jn.Get("position_cutoff_hz", c.joints.position_cutoff_hz, NonNegative());
  jn.Get("velocity_cutoff_hz", c.joints.velocity_cutoff_hz, NonNegative());

  root.GetChoice("init_xy_origin", c.init_xy_origin, {"feet_midpoint", "base"});
  root.Get("nominal_period", c.nominal_period, InRange(1e-5, 0.1));
  root.Get("max_period", c.max_period, InRange(1e-5, 10.0));
  if (c.max_period < c.nominal_period) {
    root.Fail("max_period", "must be >= nominal_period (" + std::to_string(c.nominal_period) + " s)");
  }
  root.Get("quaternion_tolerance", c.quaternion_tolerance, InRange(0.0, 0.1));
  return f;
}

void Require(bool ok, const char* what) {
  if (!ok) throw std::invalid_argument(std::string("EstimatorConfig: ") + what);
}

}  // namespace

void Validate(const EstimatorConfig& c) {
  Require(c.contact.on_force > 0.0, "contact.on_force must be > 0");
  Require(c.contact.off_force >= 0.0 && c.contact.off_force < c.contact.on_force,
          "contact.off_force must be in [0, on_force)");
  const KalmanConfig& k = c.kalman;
  Require(k.acceleration_process > 0.0 && k.swing_foot_process > 0.0 &&
              k.foot_position_noise > 0.0 && k.foot_velocity_noise > 0.0 &&
              k.foot_height_noise > 0.0 && k.initial_position_std > 0.0 &&
              k.initial_velocity_std > 0.0 && k.initial_foot_std > 0.0,
          "kalman noises must be > 0");
  Require(k.position_process >= 0.0 && k.stance_foot_process >= 0.0,
          "kalman.position_process and stance_foot_process must be >= 0");
  Require(c.geometry.sole_point_F.allFinite() && std::isfinite(c.geometry.ground_height),
          "geometry must be finite");
  Require(c.geometry.sole_length >= 0.0 && c.geometry.sole_width >= 0.0,
          "geometry.sole_length and sole_width must be >= 0");
  Require(c.joints.position_cutoff_hz >= 0.0 && c.joints.velocity_cutoff_hz >= 0.0,
          "joint filter cut-offs must be >= 0");
  Require(c.init_xy_origin == "feet_midpoint" || c.init_xy_origin == "base",
          "init_xy_origin must be feet_midpoint or base");
  Require(c.nominal_period > 0.0 && c.max_period >= c.nominal_period,
          "nominal_period must be > 0 and <= max_period");
  Require(c.quaternion_tolerance >= 0.0, "quaternion_tolerance must be >= 0");
}

EstimatorFileConfig LoadEstimatorConfig(const std::string& yaml_path) {
  return Read(Section::LoadFile(yaml_path));
}

EstimatorFileConfig LoadEstimatorConfigString(const std::string& yaml, const std::string& name,
                                              const std::string& base_dir) {
  return Read(Section::LoadString(yaml, name, base_dir));
}

}  // namespace stork::estimator
