#include "hold_reference.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace stork::planner {

const char* ToString(StancePhase phase) {
  switch (phase) {
    case StancePhase::kDoubleSupport: return "double_support";
    case StancePhase::kLifting: return "lifting";
    case StancePhase::kHold: return "hold";
  }
  return "unknown";
}

void HoldReferenceParams::Validate() const {
  auto require = [](bool ok, const std::string& what) {
    if (!ok) throw std::invalid_argument("HoldReferenceParams: " + what);
  };
  require(std::isfinite(com_height) && com_height > 0.0, "com_height must be > 0");
  require(sole_centre_in_foot.allFinite(), "sole_centre_in_foot must be finite");
  require(swing_offset.allFinite(), "swing_offset must be finite");
  require(std::isfinite(min_lift_height) && min_lift_height >= 0.0, "min_lift_height must be >= 0");
  require(std::isfinite(settle_speed) && settle_speed > 0.0, "settle_speed must be > 0");
  require(std::isfinite(settle_time) && settle_time >= 0.0, "settle_time must be >= 0");
  require(std::isfinite(touchdown_time) && touchdown_time >= 0.0, "touchdown_time must be >= 0");
  require(std::isfinite(control_period) && control_period > 0.0, "control_period must be > 0");
}

HoldReference::HoldReference(const HoldReferenceParams& params, const TpmpcPlanner& planner)
    : params_((params.Validate(), params)),
      planner_(planner),
      settle_ticks_(std::max(1, static_cast<int>(std::lround(params.settle_time /
                                                             params.control_period)))),
      touchdown_ticks_(std::max(1, static_cast<int>(std::lround(params.touchdown_time /
                                                                params.control_period)))) {}

void HoldReference::Reset() {
  phase_ = StancePhase::kDoubleSupport;
  settle_count_ = 0;
  touchdown_count_ = 0;
}

void HoldReference::StartHold(const ParticleState& x) {
  phase_ = StancePhase::kHold;
  touchdown_count_ = 0;
  reference_.p_com = x.p_st + params_.sole_centre_in_foot + Eigen::Vector3d(0, 0, params_.com_height);
  if (params_.swing_reference == SwingReferenceMode::kCapture) {
    reference_.p_sw = x.p_sw;
  } else {
    const double side = planner_.params().stance == Foot::kLeft ? 1.0 : -1.0;  // swing at -y
    const Eigen::Vector3d& o = params_.swing_offset;
    reference_.p_sw = x.p_st + Eigen::Vector3d(o.x(), -side * o.y(), o.z());
  }
  reference_.v_sw.setZero();
  reference_.v_b.setZero();
}

StancePhase HoldReference::Update(const ParticleState& x, bool swing_contact,
                                  const Eigen::Vector3d& com_offset) {
  reference_.com_offset = com_offset;
  if (phase_ == StancePhase::kHold) {
    touchdown_count_ = swing_contact ? touchdown_count_ + 1 : 0;
    if (touchdown_count_ >= touchdown_ticks_) Reset();
  } else if (swing_contact) {
    phase_ = StancePhase::kDoubleSupport;
    settle_count_ = 0;
  } else {
    phase_ = StancePhase::kLifting;
    const bool lifted = x.p_sw.z() - x.p_st.z() >= params_.min_lift_height;
    const bool slow = x.v_sw.norm() < params_.settle_speed;
    settle_count_ = (lifted && slow) ? settle_count_ + 1 : 0;
    if (settle_count_ >= settle_ticks_) StartHold(x);
  }
  if (phase_ == StancePhase::kHold) {
    // Torso reference: the model's CoM C x + D + offset on target with p_sw on its reference.
    const double c_1 = planner_.C()(0, 0), c_2 = planner_.C()(0, 3);
    reference_.p_b =
        (reference_.p_com - planner_.D(x) - com_offset - c_2 * reference_.p_sw) / c_1;
  }
  return phase_;
}

}  // namespace stork::planner
