#include "sim/integrator.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace stork::sim {
namespace {

using SimTK::Stage;
using SimTK::State;

// Fixed-step semi-implicit Euler on a Simbody state (see integrator.h).
class SymplecticEulerStepper final : public TimeStepper {
 public:
  SymplecticEulerStepper(const SimTK::MultibodySystem& system, double h)
      : system_(system), matter_(system.getMatterSubsystem()), h_(h) {}

  void initialize(const State& state) override {
    state_ = state;
    system_.realize(state_, Stage::Time);
    system_.prescribeQ(state_);
    matter_.normalizeQuaternions(state_);
    system_.realize(state_, Stage::Position);
    system_.prescribeU(state_);
    system_.realize(state_, Stage::Velocity);
    udot_.resize(state_.getNU());
    zdot_.resize(state_.getNZ());
    qdot_.resize(state_.getNQ());
    steps_ = 0;
  }

  void stepTo(double t_end) override {
    State& s = state_;
    const double t0 = s.getTime();
    if (!(t_end > t0)) return;
    // Land exactly on t_end when it is less than a step (plus rounding) away.
    const double t1 = t_end - t0 <= h_ * (1.0 + 1e-9) ? t_end : t0 + h_;
    const double h_full = t1 - t0;
    system_.realize(s, Stage::Acceleration);  // udot, zdot at (t0, q0, u0)
    udot_ = s.getUDot();
    zdot_ = s.getZDot();
    // Guard against the explicit step's instability in violent events (a fall onto joint stops,
    // a deep sole penetration): a step whose velocity change h |udot|_inf exceeds
    // kMaxVelocityStep is split into up to kMaxSubsteps equal substeps, each with its own udot.
    // Ordinary motion (standing, ball hits) never triggers it, so those runs are unchanged.
    double amax = 0.0;
    for (int i = 0; i < udot_.size(); ++i) amax = std::max(amax, std::abs(udot_[i]));
    int substeps = 1;
    if (!(amax * h_full <= kMaxVelocityStep)) {
      substeps = std::isfinite(amax) ? static_cast<int>(std::ceil(amax * h_full / kMaxVelocityStep)) : kMaxSubsteps;
      substeps = std::clamp(substeps, 1, kMaxSubsteps);
      ++guarded_steps_;
    }
    for (int k = 0; k < substeps; ++k) {
      const double ta = t0 + h_full * k / substeps;
      const double tb = (k + 1 == substeps) ? t1 : t0 + h_full * (k + 1) / substeps;
      if (k > 0) {
        system_.realize(s, Stage::Acceleration);
        udot_ = s.getUDot();
        zdot_ = s.getZDot();
      }
      Advance(s, ta, tb);
    }
    if (hook_) hook_(s);
    ++steps_;
  }

  /// Guarded steps so far (split into substeps by the velocity-change guard).
  long long guarded_steps() const { return guarded_steps_; }

 private:
  static constexpr double kMaxVelocityStep = 2.0;  ///< [m/s or rad/s] per (sub)step
  static constexpr int kMaxSubsteps = 64;

  /// One semi-implicit Euler step from ta to tb with udot_, zdot_ evaluated at ta.
  void Advance(State& s, double ta, double tb) {
    const double h = tb - ta;
    {
      SimTK::Vector& u = s.updU();  // invalidates Velocity; Position (N(q0)) stays valid
      for (int i = 0; i < u.size(); ++i) u[i] += h * udot_[i];
    }
    system_.multiplyByN(s, s.getU(), qdot_);
    {
      SimTK::Vector& q = s.updQ();
      for (int i = 0; i < q.size(); ++i) q[i] += h * qdot_[i];
    }
    if (zdot_.size() > 0) {
      SimTK::Vector& z = s.updZ();
      for (int i = 0; i < z.size(); ++i) z[i] += h * zdot_[i];
    }
    s.setTime(tb);
    system_.realize(s, Stage::Time);
    system_.prescribeQ(s);
    matter_.normalizeQuaternions(s);
    system_.realize(s, Stage::Position);
    system_.prescribeU(s);
    system_.realize(s, Stage::Velocity);
  }

 public:

  void reinitialize(Stage stage) override { state_.invalidateAllCacheAtOrAbove(stage); }
  double getTime() const override { return state_.getTime(); }
  const State& getState() const override { return state_; }
  State& updAdvancedState() override { return state_; }
  long long getNumStepsTaken() const override { return steps_; }

 private:
  const SimTK::MultibodySystem& system_;
  const SimTK::SimbodyMatterSubsystem& matter_;
  double h_;
  State state_;
  SimTK::Vector udot_, zdot_, qdot_;
  long long steps_ = 0;
  long long guarded_steps_ = 0;
};

// Simbody's own integrators behind the same interface.
class SimbodyStepper final : public TimeStepper {
 public:
  explicit SimbodyStepper(std::unique_ptr<SimTK::Integrator> integ) : integ_(std::move(integ)) {}
  void initialize(const State& state) override { integ_->initialize(state); }
  void stepTo(double t_end) override {
    integ_->stepTo(t_end);
    if (hook_) {
      hook_(integ_->updAdvancedState());
      integ_->reinitialize(Stage::Dynamics, false);
    }
  }
  void reinitialize(Stage stage) override {
    integ_->updAdvancedState().invalidateAllCacheAtOrAbove(stage);
    integ_->reinitialize(stage, false);
  }
  double getTime() const override { return integ_->getTime(); }
  const State& getState() const override { return integ_->getState(); }
  State& updAdvancedState() override { return integ_->updAdvancedState(); }
  long long getNumStepsTaken() const override { return integ_->getNumStepsTaken(); }

 private:
  std::unique_ptr<SimTK::Integrator> integ_;
};

}  // namespace

std::unique_ptr<TimeStepper> MakeIntegrator(const SimTK::MultibodySystem& system,
                                            const IntegratorConfig& config) {
  if (config.method == "symplectic_euler") {
    return std::make_unique<SymplecticEulerStepper>(system, config.max_step);
  }
  std::unique_ptr<SimTK::Integrator> integ;
  if (config.method == "semi_explicit_euler2") {
    integ = std::make_unique<SimTK::SemiExplicitEuler2Integrator>(system);
  } else if (config.method == "runge_kutta_merson") {
    integ = std::make_unique<SimTK::RungeKuttaMersonIntegrator>(system);
  } else if (config.method == "runge_kutta_3") {
    integ = std::make_unique<SimTK::RungeKutta3Integrator>(system);
  } else if (config.method == "runge_kutta_feldberg") {
    integ = std::make_unique<SimTK::RungeKuttaFeldbergIntegrator>(system);
  } else if (config.method == "verlet") {
    integ = std::make_unique<SimTK::VerletIntegrator>(system);
  } else {
    throw std::invalid_argument("MakeIntegrator: unknown method '" + config.method + "'");
  }
  if (config.fixed_step) {
    integ->setFixedStepSize(config.max_step);
  } else {
    integ->setAccuracy(config.accuracy);
    integ->setMaximumStepSize(config.max_step);
  }
  integ->setAllowInterpolation(false);
  integ->setReturnEveryInternalStep(true);
  integ->setProjectEveryStep(false);
  return std::make_unique<SimbodyStepper>(std::move(integ));
}

}  // namespace stork::sim
