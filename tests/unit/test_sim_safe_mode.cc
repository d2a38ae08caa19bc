// The realtime safe mode's torque law (sim/safe_mode.h), against its definition with seeded
// random states, and its names.
#include <random>
#include <stdexcept>

#include <catch2/catch.hpp>

#include "sim/safe_mode.h"

using stork::JointVector;
using stork::sim::SafeMode;

namespace {
JointVector Random(std::mt19937& rng, double scale) {
  std::uniform_real_distribution<double> u(-scale, scale);
  JointVector v;
  for (int j = 0; j < stork::kNumJoints; ++j) v[j] = u(rng);
  return v;
}
}  // namespace

TEST_CASE("safe mode torque: PD hold, PD hold plus feedforward, damping", "[sim][safe_mode]") {
  std::mt19937 rng(7);
  const stork::sim::SafeModeGains g{600.0, 6.0, 3.0};
  for (int trial = 0; trial < 50; ++trial) {
    const JointVector q0 = Random(rng, 1.0), q = Random(rng, 1.0), qd = Random(rng, 5.0),
                      ff = Random(rng, 80.0);
    const JointVector pd = stork::sim::SafeModeTorque(SafeMode::kHold, g, q0, q, qd, &ff);
    const JointVector pd_ff = stork::sim::SafeModeTorque(SafeMode::kFeedforwardHold, g, q0, q, qd, &ff);
    const JointVector pd_none = stork::sim::SafeModeTorque(SafeMode::kFeedforwardHold, g, q0, q, qd, nullptr);
    const JointVector damp = stork::sim::SafeModeTorque(SafeMode::kDamping, g, q0, q, qd, &ff);
    for (int j = 0; j < stork::kNumJoints; ++j) {
      const double expected_pd = 600.0 * (q0[j] - q[j]) - 6.0 * qd[j];
      CHECK(pd[j] == Approx(expected_pd).margin(1e-12));                 // the PD hold ignores ff
      CHECK(pd_ff[j] == Approx(expected_pd + ff[j]).margin(1e-12));
      CHECK(pd_none[j] == Approx(expected_pd).margin(1e-12));            // no command yet: PD alone
      CHECK(damp[j] == Approx(-3.0 * qd[j]).margin(1e-12));
    }
  }
  // At the held angles and at rest the feedforward hold gives exactly the last command.
  const JointVector q0 = Random(rng, 1.0), ff = Random(rng, 80.0);
  const JointVector at_rest =
      stork::sim::SafeModeTorque(SafeMode::kFeedforwardHold, g, q0, q0, JointVector::Zero(), &ff);
  CHECK((at_rest.array() == ff.array()).all());
}

TEST_CASE("safe mode names round-trip; a bad name is refused with the place and the value", "[sim][safe_mode]") {
  for (const SafeMode m : {SafeMode::kFeedforwardHold, SafeMode::kHold, SafeMode::kDamping}) {
    CHECK(stork::sim::ParseSafeMode(stork::sim::ToString(m), "x") == m);
  }
  try {
    stork::sim::ParseSafeMode("brake", "rt.yaml");
    FAIL("no exception");
  } catch (const std::invalid_argument& e) {
    const std::string what = e.what();
    CHECK(what.find("rt.yaml") != std::string::npos);
    CHECK(what.find("'brake'") != std::string::npos);
    CHECK(what.find("feedforward_hold") != std::string::npos);
  }
}
