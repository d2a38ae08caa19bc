// The realtime safe mode's torque law (sim/safe_mode.h), against its definition with seeded
// random states, and its names.
#include <algorithm>
#include <cstdint>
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
  const stork::sim::SafeModeGains g{600.0, 6.0, 3.0, 50};
  const std::uint64_t full = 49;  // the last tick of the ramp: full gains from here on
  for (int trial = 0; trial < 50; ++trial) {
    const JointVector q0 = Random(rng, 1.0), q = Random(rng, 1.0), qd = Random(rng, 5.0),
                      ff = Random(rng, 80.0);
    const JointVector pd = stork::sim::SafeModeTorque(SafeMode::kHold, g, q0, q, qd, &ff, full);
    const JointVector pd_ff = stork::sim::SafeModeTorque(SafeMode::kFeedforwardHold, g, q0, q, qd, &ff, full);
    const JointVector pd_none = stork::sim::SafeModeTorque(SafeMode::kFeedforwardHold, g, q0, q, qd, nullptr, full);
    const JointVector damp = stork::sim::SafeModeTorque(SafeMode::kDamping, g, q0, q, qd, &ff, full);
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
      stork::sim::SafeModeTorque(SafeMode::kFeedforwardHold, g, q0, q0, JointVector::Zero(), &ff, 0);
  CHECK((at_rest.array() == ff.array()).all());
}

TEST_CASE("safe mode torque: the feedforward hold ramps its PD gains in over ramp_ticks, the PD hold "
          "does not", "[sim][safe_mode]") {
  std::mt19937 rng(11);
  const JointVector q0 = Random(rng, 1.0), q = Random(rng, 1.0), qd = Random(rng, 5.0), ff = Random(rng, 80.0);
  const JointVector pd = 600.0 * (q0 - q) - 6.0 * qd;
  for (const int ramp : {0, 1, 50}) {
    const stork::sim::SafeModeGains g{600.0, 6.0, 3.0, ramp};
    for (const std::uint64_t k : {0, 1, 24, 48, 49, 50, 1000}) {
      const double scale = ramp == 0 ? 1.0 : std::min(1.0, static_cast<double>(k + 1) / ramp);
      const JointVector ffh = stork::sim::SafeModeTorque(SafeMode::kFeedforwardHold, g, q0, q, qd, &ff, k);
      const JointVector hold = stork::sim::SafeModeTorque(SafeMode::kHold, g, q0, q, qd, &ff, k);
      const JointVector none = stork::sim::SafeModeTorque(SafeMode::kFeedforwardHold, g, q0, q, qd, nullptr, k);
      for (int j = 0; j < stork::kNumJoints; ++j) {
        CHECK(ffh[j] == Approx(ff[j] + scale * pd[j]).margin(1e-12));
        CHECK(hold[j] == Approx(pd[j]).margin(1e-12));  // no feedforward to carry the load: full gains
        CHECK(none[j] == Approx(pd[j]).margin(1e-12));
      }
    }
  }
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
