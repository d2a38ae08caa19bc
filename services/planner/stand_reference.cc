#include "stand_reference.h"

namespace stork::planner {

void ApplyStandReference(const wbc::WbcConfig& wbc, PlannerConfig& config) {
  const double side = wbc.stand.stance == Foot::kLeft ? 1.0 : -1.0;  // the swing side is -side y
  const Eigen::Vector3d& o = wbc.stand.com_offset;
  config.tpmpc.stance = wbc.stand.stance;
  config.reference.sole_centre_in_foot =
      Eigen::Vector3d(wbc.contact.sole_centre_x + o.x(), -side * o.y(), -wbc.contact.sole_depth);
  config.reference.com_height = o.z();
}

PlannerConfig LoadPlannerConfigWithStand(const std::string& path) {
  PlannerConfig config = LoadPlannerConfig(path);
  if (!config.stand_config.empty()) {
    ApplyStandReference(wbc::LoadWbcConfig(config.stand_config), config);
  }
  return config;
}

}  // namespace stork::planner
