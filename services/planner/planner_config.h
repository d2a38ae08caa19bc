#pragma once
// Configuration of stork-planner (deploy/config/planner.yaml documents every field). Loaded and
// validated at start-up; an unknown, missing-typed or out-of-range field is a ConfigError naming
// the file, the line and the key.

#include <string>

#include "hold_reference.h"
#include "tpmpc.h"

namespace stork::planner {

struct PlannerConfig {
  /// Robot description (resolved relative to the config file). Default: the shipped robot.
  std::string urdf;
  /// Take the masses (m_b, m_st, m_sw) and the hip offsets (l_x, l_y, l_z) from the URDF instead
  /// of tpmpc.* (ModelParamsFromUrdf).
  bool model_from_urdf = true;
  /// Add the measured CoM minus the model's CoM to D (9) (TpmpcReference::com_offset).
  bool use_com_offset = true;
  /// The TP-MPC; `stance` and `control_period` are set from the top-level fields.
  TpmpcParams tpmpc;
  /// Hold references and phases; `control_period` is set from the top-level field.
  HoldReferenceParams reference;
  /// The WBC config whose stand target the TP-MPC aims at (resolved path; empty: none). When
  /// set, the stance foot and the CoM target (`tpmpc.stance`, `reference.sole_centre_in_foot`,
  /// `reference.com_height`) come from it (stand_reference.h: LoadPlannerConfigWithStand,
  /// ApplyStandReference), and the file must not set them itself.
  std::string stand_config;
};

/// Reads `path`; fields left out keep their defaults. Throws config::ConfigError. Does not read
/// stand_config (stand_reference.h does, in the stork_planner library).
PlannerConfig LoadPlannerConfig(const std::string& path);
/// The same from YAML text (`name` stands for the file in messages; paths resolve from base_dir).
PlannerConfig LoadPlannerConfigString(const std::string& text, const std::string& name,
                                      const std::string& base_dir);

}  // namespace stork::planner
