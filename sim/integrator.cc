#include "sim/integrator.h"

#include <stdexcept>

namespace stork::sim {

std::unique_ptr<SimTK::Integrator> MakeIntegrator(const SimTK::System& system,
                                                  const IntegratorConfig& config) {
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
  return integ;
}

}  // namespace stork::sim
