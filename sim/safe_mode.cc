#include "safe_mode.h"

#include <algorithm>
#include <stdexcept>

namespace stork::sim {

const char* ToString(SafeMode mode) {
  switch (mode) {
    case SafeMode::kFeedforwardHold: return "feedforward_hold";
    case SafeMode::kHold: return "hold";
    case SafeMode::kDamping: return "damping";
  }
  return "unknown";
}

SafeMode ParseSafeMode(const std::string& name, const std::string& where) {
  for (SafeMode m : {SafeMode::kFeedforwardHold, SafeMode::kHold, SafeMode::kDamping}) {
    if (name == ToString(m)) return m;
  }
  throw std::invalid_argument(where + ": safe_mode must be feedforward_hold, hold or damping, got '" +
                              name + "'");
}

SafeModeGains SafeModeGainsOf(const SimConfig& config) {
  return {config.stance.kp, config.stance.kd, config.command.fallback_damping};
}

JointVector SafeModeTorque(SafeMode mode, const SafeModeGains& gains, const JointVector& q_hold,
                           const JointVector& q, const JointVector& qd, const JointVector* feedforward,
                           std::uint64_t episode_tick) {
  if (mode == SafeMode::kDamping) return -gains.damping * qd;
  const bool ff = mode == SafeMode::kFeedforwardHold && feedforward != nullptr;
  double scale = 1.0;
  if (ff && gains.ramp_ticks > 0) {
    scale = std::min(1.0, static_cast<double>(episode_tick + 1) / static_cast<double>(gains.ramp_ticks));
  }
  JointVector tau = scale * (gains.kp * (q_hold - q) - gains.kd * qd);
  if (ff) tau += *feedforward;
  return tau;
}

}  // namespace stork::sim
