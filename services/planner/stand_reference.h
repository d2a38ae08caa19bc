#pragma once
// The TP-MPC's stance foot and CoM target are the WBC stand planner's: the WBC holds the CoM at
// stand.com_offset from the stance sole centre (deploy/config/wbc.yaml `stand`, `contact`), and
// the planner must aim at the same point, else the two controllers fight in the hold. wbc.yaml is
// the one place these are configured: planner.yaml names it (`stand_config`), and everything that
// builds a planner (stork-planner, the in-process loop, tests, benchmarks) derives the planner's
// values from it with ApplyStandReference.

#include <string>

#include "planner_config.h"
#include "wbc_config.h"

namespace stork::planner {

/// Sets config.tpmpc.stance, config.reference.sole_centre_in_foot and com_height from the WBC's
/// stand target: stance = stand.stance, CoM target = stance foot frame origin +
/// (sole_centre_x + com_offset.x, -+com_offset.y towards the swing side, -sole_depth) +
/// com_offset.z up (StandPlanner's hold target for a flat, unrotated stance foot).
void ApplyStandReference(const wbc::WbcConfig& wbc, PlannerConfig& config);

/// LoadPlannerConfig(path), then, if it names a stand_config, ApplyStandReference with that WBC
/// config. Throws config::ConfigError (either file).
PlannerConfig LoadPlannerConfigWithStand(const std::string& path);

}  // namespace stork::planner
