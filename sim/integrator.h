#pragma once
// The time integrator of the simulator, shared with the physics tests so that they check the
// integrator the simulator actually uses.
//
// Two kinds behind one interface (the subset of SimTK::Integrator the simulator needs):
//  - "symplectic_euler" (default): our own fixed-step semi-implicit (symplectic) Euler,
//    u1 = u0 + h udot(t0, q0, u0), q1 = q0 + h N(q0) u1, z1 = z0 + h zdot(t0, q0, u0), with one
//    realisation Position -> Velocity -> Dynamics -> Acceleration per step. Simbody's
//    SemiExplicitEuler2 computes this same update as two half steps plus a full step for its
//    error estimate (about 6 Position, 2 Velocity and 2 Acceleration realisations per step).
//  - Simbody's integrators ("semi_explicit_euler2", "runge_kutta_merson", ...), error-controlled
//    or fixed-step, without interpolation (they stop exactly at each tick).
// Either returns after every internal step (so that the caller can sample forces per step) and
// calls the post-step hook with the new state realised to Velocity, before its forces are
// evaluated (the ground contact moves its friction anchors there).

#include <functional>
#include <memory>

#include <Simbody.h>

#include "sim/sim_config.h"

namespace stork::sim {

class TimeStepper {
 public:
  virtual ~TimeStepper() = default;
  /// Starts from `state` (copied); the state must belong to the stepper's system.
  virtual void initialize(const SimTK::State& state) = 0;
  /// Advances by one internal step towards `t_end` (never past it; lands exactly on it).
  virtual void stepTo(double t_end) = 0;
  /// After changing discrete variables, z or forces of the advanced state: discards what the
  /// stepper derived from it at `stage` and above.
  virtual void reinitialize(SimTK::Stage stage) = 0;
  virtual double getTime() const = 0;
  /// The state at getTime() (realised at least to Velocity after a step).
  virtual const SimTK::State& getState() const = 0;
  virtual SimTK::State& updAdvancedState() = 0;
  const SimTK::State& getAdvancedState() const { return getState(); }
  virtual long long getNumStepsTaken() const = 0;
  /// Called after every internal step with the new state realised to Velocity; it may change
  /// discrete variables and z (e.g. friction anchors). Set before initialize().
  void setPostStepHook(std::function<void(SimTK::State&)> hook) { hook_ = std::move(hook); }

 protected:
  std::function<void(SimTK::State&)> hook_;
};

/// Creates the integrator of `config` for `system` (realised to Topology).
/// Throws std::invalid_argument on an unknown method.
std::unique_ptr<TimeStepper> MakeIntegrator(const SimTK::MultibodySystem& system,
                                            const IntegratorConfig& config);

}  // namespace stork::sim
