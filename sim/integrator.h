#pragma once
// The time integrator of the simulator, shared with the physics tests so that they check the
// integrator the simulator actually uses.

#include <memory>

#include <Simbody.h>

#include "sim/sim_config.h"

namespace stork::sim {

/// Creates the integrator of `config` for `system` (realised to Topology): accuracy, largest step
/// (or fixed step), no interpolation (it stops exactly at report times, so the advanced state is
/// the state at each tick) and a return after every internal step (for sampled peaks).
/// Throws std::invalid_argument on an unknown method.
std::unique_ptr<SimTK::Integrator> MakeIntegrator(const SimTK::System& system,
                                                  const IntegratorConfig& config);

}  // namespace stork::sim
