#include "wbc_config.h"

#include <array>
#include <stdexcept>

#include "config/config.h"

namespace stork::wbc {
namespace {

using config::Section;

void Get5(const Section& s, const std::string& key, Eigen::Matrix<double, 5, 1>& v) {
  std::array<double, 5> a{};
  for (int i = 0; i < 5; ++i) a[i] = v[i];
  s.Get(key, a);
  for (int i = 0; i < 5; ++i) v[i] = a[i];
}

WbcConfig Parse(const Section& root) {
  WbcConfig cfg;
  root.RejectUnknownKeys({"urdf", "scheme", "control_period", "plan_lookahead",
                          "damping_compensation", "qp_regularisation", "gains", "weights", "contact", "stand", "safe"});
  cfg.urdf = "../../sim/models/stork_biped.urdf";
  root.Get("urdf", cfg.urdf);
  cfg.urdf = root.ResolvePath(cfg.urdf);
  std::string scheme = "tpmpc";
  root.GetChoice("scheme", scheme, {"tpmpc", "wbc-only"});
  cfg.scheme = ParseScheme(scheme);
  root.Get("control_period", cfg.control_period, config::Positive());
  root.Get("plan_lookahead", cfg.plan_lookahead, config::NonNegative());
  root.Get("damping_compensation", cfg.damping_compensation);
  root.Get("qp_regularisation", cfg.qp_regularisation, config::InRange(1e-12, 1e-2));

  const Section g = root.Sub("gains");
  g.RejectUnknownKeys({"com_kp", "com_kd", "torso_kp", "torso_kd", "swing_kp", "swing_kd",
                       "swing_rot_kp", "swing_rot_kd", "posture_kp", "posture_kd", "contact_kd"});
  WbcGains& k = cfg.gains;
  g.Get("com_kp", k.com_kp, config::NonNegative());
  g.Get("com_kd", k.com_kd, config::NonNegative());
  g.Get("torso_kp", k.torso_kp, config::NonNegative());
  g.Get("torso_kd", k.torso_kd, config::NonNegative());
  g.Get("swing_kp", k.swing_kp, config::NonNegative());
  g.Get("swing_kd", k.swing_kd, config::NonNegative());
  g.Get("swing_rot_kp", k.swing_rot_kp, config::NonNegative());
  g.Get("swing_rot_kd", k.swing_rot_kd, config::NonNegative());
  g.Get("posture_kp", k.posture_kp, config::NonNegative());
  g.Get("posture_kd", k.posture_kd, config::NonNegative());
  g.Get("contact_kd", k.contact_kd, config::NonNegative());

  const Section w = root.Sub("weights");
  w.RejectUnknownKeys({"com", "torso", "swing_position", "swing_orientation", "wrench",
                       "posture", "hold_swing_posture"});
  WbcWeights& q = cfg.weights;
  w.Get("com", q.com, config::Positive());
  w.Get("torso", q.torso, config::Positive());
  w.Get("swing_position", q.swing_position, config::Positive());
  w.Get("swing_orientation", q.swing_orientation, config::Positive());
  w.Get("wrench", q.wrench, config::Positive());
  w.Get("posture", q.posture, config::Positive());
  w.Get("hold_swing_posture", q.hold_swing_posture, config::Positive());

  const Section c = root.Sub("contact");
  c.RejectUnknownKeys({"sole_length", "sole_width", "sole_centre_x", "sole_depth", "zmp_margin", "edge_cop_whole_sole",
                       "friction", "min_normal_force", "torque_limit_scale", "joint_limit_margin",
                       "knee_min", "limit_horizon"});
  ContactConfig& ct = cfg.contact;
  c.Get("sole_length", ct.sole_length, config::Positive());
  c.Get("sole_width", ct.sole_width, config::Positive());
  c.Get("sole_centre_x", ct.sole_centre_x);
  c.Get("sole_depth", ct.sole_depth, config::NonNegative());
  c.Get("zmp_margin", ct.zmp_margin, config::NonNegative());
  c.Get("friction", ct.friction, config::Positive());
  c.Get("min_normal_force", ct.min_normal_force, config::NonNegative());
  c.Get("torque_limit_scale", ct.torque_limit_scale, config::InRange(0.1, 1.0));
  c.Get("joint_limit_margin", ct.joint_limit_margin, config::NonNegative());
  c.Get("knee_min", ct.knee_min, config::NonNegative());
  c.Get("limit_horizon", ct.limit_horizon, config::Positive());
  c.Get("edge_cop_whole_sole", ct.edge_cop_whole_sole);
  if (2.0 * ct.zmp_margin >= std::min(ct.sole_length, ct.sole_width)) {
    c.Fail("zmp_margin", "must be below half the sole width");
  }

  const Section s = root.Sub("stand");
  s.RejectUnknownKeys({"stance_foot", "settle_time", "shift_time", "lift_time", "lift_fraction", "shift_min_stance_force", "com_offset",
                       "torso_rpy", "swing_lift", "swing_rpy", "swing_posture",
                       "lift_height_fraction", "lift_horizontal_start", "lift_com_start",
                       "shift_torso_rpy", "shift_com_lateral_weight", "resume_min_clearance",
                       "resume_blend_time"});
  StandConfig& st = cfg.stand;
  std::string stance = "left";
  s.GetChoice("stance_foot", stance, {"left", "right"});
  st.stance = stance == "left" ? Foot::kLeft : Foot::kRight;
  s.Get("settle_time", st.settle_time, config::NonNegative());
  s.Get("shift_time", st.shift_time, config::Positive());
  s.Get("lift_time", st.lift_time, config::Positive());
  s.Get("lift_fraction", st.lift_fraction, config::InRange(0.0, 1.0));
  s.Get("shift_min_stance_force", st.shift_min_stance_force, config::NonNegative());
  s.Get("com_offset", st.com_offset);
  s.Get("torso_rpy", st.torso_rpy, config::InRange(-0.5, 0.5));
  st.shift_torso_rpy = st.torso_rpy;
  s.Get("shift_torso_rpy", st.shift_torso_rpy, config::InRange(-0.5, 0.5));
  s.Get("shift_com_lateral_weight", st.shift_com_lateral_weight, config::NonNegative());
  s.Get("swing_lift", st.swing_lift);
  s.Get("swing_rpy", st.swing_rpy, config::InRange(-1.5, 1.5));
  s.Get("lift_height_fraction", st.lift_height_fraction, config::InRange(0.05, 1.0));
  s.Get("lift_horizontal_start", st.lift_horizontal_start, config::InRange(0.0, 0.95));
  s.Get("lift_com_start", st.lift_com_start, config::InRange(0.0, 0.95));
  Get5(s, "swing_posture", st.swing_posture);
  s.Get("resume_min_clearance", st.resume_min_clearance, config::InRange(0.001, 0.5));
  s.Get("resume_blend_time", st.resume_blend_time, config::InRange(0.01, 10.0));
  if (st.com_offset.z() <= 0.2) s.Fail("com_offset", "z (CoM height) must be > 0.2 m");

  const Section f = root.Sub("safe");
  f.RejectUnknownKeys({"damping"});
  f.Get("damping", cfg.safe.damping, config::NonNegative());
  return cfg;
}

}  // namespace

const char* ToString(Scheme scheme) {
  return scheme == Scheme::kTpmpc ? "tpmpc" : "wbc-only";
}

Scheme ParseScheme(const std::string& name) {
  if (name == "tpmpc") return Scheme::kTpmpc;
  if (name == "wbc-only") return Scheme::kWbcOnly;
  throw std::invalid_argument("unknown scheme '" + name + "' (tpmpc | wbc-only)");
}

WbcConfig DefaultWbcConfig(const std::string& urdf) {
  WbcConfig cfg;
  cfg.urdf = urdf;
  return cfg;
}

WbcConfig LoadWbcConfig(const std::string& path) { return Parse(Section::LoadFile(path)); }

WbcConfig LoadWbcConfigString(const std::string& text, const std::string& name,
                              const std::string& base_dir) {
  return Parse(Section::LoadString(text, name, base_dir));
}

}  // namespace stork::wbc
