#include "planner_config.h"

#include <stdexcept>

#include "config/config.h"

namespace stork::planner {
namespace {

using config::Section;

PlannerConfig Parse(const Section& root) {
  PlannerConfig cfg;
  root.RejectUnknownKeys({"urdf", "stand_config", "stance_foot", "control_period",
                          "model_from_urdf", "use_com_offset", "tpmpc", "reference"});
  cfg.urdf = "../../sim/models/stork_biped.urdf";
  root.Get("urdf", cfg.urdf);
  cfg.urdf = root.ResolvePath(cfg.urdf);
  if (root.Has("stand_config")) {
    root.Get("stand_config", cfg.stand_config);
    if (cfg.stand_config.empty()) root.Fail("stand_config", "must name a file");
    cfg.stand_config = root.ResolvePath(cfg.stand_config);
    // One place for the stance foot and the CoM target: the WBC's file.
    if (root.Has("stance_foot")) {
      root.Fail("stance_foot", "comes from stand_config (" + cfg.stand_config +
                                   ": stand.stance_foot); remove it here");
    }
    const Section r = root.Sub("reference");
    for (const char* key : {"com_height", "sole_centre_in_foot"}) {
      if (r.Has(key)) {
        r.Fail(key, "comes from stand_config (" + cfg.stand_config +
                        ": stand.com_offset, contact.sole_centre_x, contact.sole_depth); remove it "
                        "here");
      }
    }
  }
  std::string stance = "left";
  root.GetChoice("stance_foot", stance, {"left", "right"});
  cfg.tpmpc.stance = stance == "left" ? Foot::kLeft : Foot::kRight;
  double period = 0.001;
  root.Get("control_period", period, config::Positive());
  cfg.tpmpc.control_period = period;
  cfg.reference.control_period = period;
  root.Get("model_from_urdf", cfg.model_from_urdf);
  root.Get("use_com_offset", cfg.use_com_offset);

  const Section t = root.Sub("tpmpc");
  t.RejectUnknownKeys({"horizon", "dt", "torso_mass", "stance_leg_mass", "swing_leg_mass",
                       "hip_offset", "leg_length_max", "max_qp_iterations", "warm_start",
                       "weights"});
  TpmpcParams& p = cfg.tpmpc;
  t.Get("horizon", p.horizon, config::InRange(1, kMaxHorizon));
  t.Get("dt", p.dt, config::Positive());
  t.Get("torso_mass", p.torso_mass, config::Positive());
  t.Get("stance_leg_mass", p.stance_leg_mass, config::Positive());
  t.Get("swing_leg_mass", p.swing_leg_mass, config::Positive());
  t.Get("hip_offset", p.hip_offset);
  t.Get("leg_length_max", p.leg_length_max, config::Positive());
  t.Get("max_qp_iterations", p.max_qp_iterations, config::NonNegative());
  t.Get("warm_start", p.warm_start);
  const Section w = t.Sub("weights");
  w.RejectUnknownKeys({"Q", "T", "S_position", "S_velocity", "W_position", "W_velocity",
                       "R_torso", "R_swing"});
  w.Get("Q", p.weights.Q, config::NonNegative());
  w.Get("T", p.weights.T, config::NonNegative());
  w.Get("S_position", p.weights.S_position, config::NonNegative());
  w.Get("S_velocity", p.weights.S_velocity, config::NonNegative());
  w.Get("W_position", p.weights.W_position, config::NonNegative());
  w.Get("W_velocity", p.weights.W_velocity, config::NonNegative());
  w.Get("R_torso", p.weights.R_torso, config::Positive());
  w.Get("R_swing", p.weights.R_swing, config::Positive());

  const Section r = root.Sub("reference");
  r.RejectUnknownKeys({"com_height", "sole_centre_in_foot", "swing_reference", "swing_offset",
                       "min_lift_height", "settle_speed", "settle_time", "touchdown_time"});
  HoldReferenceParams& h = cfg.reference;
  r.Get("com_height", h.com_height, config::Positive());
  r.Get("sole_centre_in_foot", h.sole_centre_in_foot);
  std::string mode = "capture";
  r.GetChoice("swing_reference", mode, {"capture", "offset"});
  h.swing_reference = mode == "capture" ? SwingReferenceMode::kCapture : SwingReferenceMode::kOffset;
  r.Get("swing_offset", h.swing_offset);
  r.Get("min_lift_height", h.min_lift_height, config::NonNegative());
  r.Get("settle_speed", h.settle_speed, config::Positive());
  r.Get("settle_time", h.settle_time, config::NonNegative());
  r.Get("touchdown_time", h.touchdown_time, config::NonNegative());

  // Cross-field checks the per-field bounds cannot express.
  try {
    cfg.tpmpc.Validate();
    cfg.reference.Validate();
  } catch (const std::invalid_argument& e) {
    root.Fail("tpmpc", e.what());
  }
  return cfg;
}

}  // namespace

PlannerConfig LoadPlannerConfig(const std::string& path) {
  return Parse(Section::LoadFile(path));
}

PlannerConfig LoadPlannerConfigString(const std::string& text, const std::string& name,
                                      const std::string& base_dir) {
  return Parse(Section::LoadString(text, name, base_dir));
}

}  // namespace stork::planner
