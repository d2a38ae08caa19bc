#pragma once
// References of the TP-MPC for the one-foot hold (docs/planner.md, "References"), and the phase
// logic that decides when the TP-MPC runs.
//
// Phases: double support (the swing foot is in contact) -> lifting (no contact, not yet settled)
// -> hold (the swing foot is at least min_lift_height above the stance foot and slower than
// settle_speed for settle_time). Before the hold the planner publishes the current swing position
// as a hold plan; from the hold on, the TP-MPC runs with
//   - the CoM target above the stance sole centre at com_height (velocity 0, (10)),
//   - the swing foot reference at its position when the hold started (capture) or at a configured
//     offset from the stance foot (offset), velocity 0,
//   - the torso reference where the model's CoM (9) is on target with the swing foot on its
//     reference: p_b,ref = (p_CoM,ref - D - com_offset - m_2/m p_sw,ref) * m/m_1, velocity 0,
//     so that every term of (10) can vanish at once.
// A swing-foot contact lasting touchdown_time ends the hold (back to double support). Pure logic,
// no allocation.

#include <Eigen/Core>

#include "tpmpc.h"

namespace stork::planner {

enum class StancePhase { kDoubleSupport, kLifting, kHold };
const char* ToString(StancePhase phase);

enum class SwingReferenceMode { kCapture, kOffset };

struct HoldReferenceParams {
  /// CoM target height above the stance sole [m].
  double com_height = 0.60;
  /// Stance sole centre relative to the stance foot frame origin, foot flat (W-aligned) [m].
  Eigen::Vector3d sole_centre_in_foot{0.02, 0.0, -0.05};
  SwingReferenceMode swing_reference = SwingReferenceMode::kCapture;
  /// Offset mode: swing foot frame relative to the stance foot frame: x forward, y towards the
  /// swing side (mirrored for a right stance), z up [m].
  Eigen::Vector3d swing_offset{0.0, 0.20, 0.10};
  /// Swing foot frame height above the stance foot frame before the hold can start [m].
  double min_lift_height = 0.03;
  /// The swing foot counts as settled below this speed [m/s] ...
  double settle_speed = 0.05;
  /// ... held for this long [s].
  double settle_time = 0.1;
  /// A swing-foot contact this long ends the hold [s].
  double touchdown_time = 0.02;
  /// Time between two updates [s].
  double control_period = 0.001;

  /// Throws std::invalid_argument naming the field.
  void Validate() const;
};

class HoldReference {
 public:
  /// `planner` supplies the model (C, D, stance side); it must outlive this object.
  HoldReference(const HoldReferenceParams& params, const TpmpcPlanner& planner);

  /// Advances the phase with this tick's state and swing-foot contact flag and updates the
  /// references. `com_offset` is the measured CoM minus the model's CoM (or zero). No allocation.
  StancePhase Update(const ParticleState& x, bool swing_contact,
                     const Eigen::Vector3d& com_offset);

  StancePhase phase() const { return phase_; }
  /// The references (meaningful in the hold; elsewhere only com_offset is set).
  const TpmpcReference& reference() const { return reference_; }
  /// Back to double support.
  void Reset();

 private:
  void StartHold(const ParticleState& x);

  HoldReferenceParams params_;
  const TpmpcPlanner& planner_;
  int settle_ticks_;
  int touchdown_ticks_;
  StancePhase phase_ = StancePhase::kDoubleSupport;
  int settle_count_ = 0;
  int touchdown_count_ = 0;
  TpmpcReference reference_;
};

}  // namespace stork::planner
