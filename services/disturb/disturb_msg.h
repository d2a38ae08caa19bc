#pragma once
// stork-disturb's one file of IDL conversions: a validated Request -> msg::Disturbance, and a
// DisturbanceReport -> the lines stork-disturb prints.

#include <cstdint>
#include <string>

#include <disturbance.h>
#include <disturbance_report.h>

#include "disturb_args.h"

namespace stork::disturb {

/// Fills every request field of `out` (header.tick/stamp_ns 0; sent_ns is stamped by the Writer).
void ToMsg(const Request& in, std::uint32_t id, stork::msg::Disturbance& out);

/// "ball 3 kg from front" / "push 50 N for 0.1 s along (1, 0, 0) on torso".
std::string Describe(const Request& r);
/// "impulse 4.213 N s (|J| of (-4.2, 0.01, 0.0)), peak force 812.0 N, contact 0.012 s".
std::string DescribeImpulse(const stork::msg::DisturbanceReport& r);
/// "survived" or "failed: torso_tilt"; plus the simulator's message.
std::string DescribeVerdict(const stork::msg::DisturbanceReport& r);

}  // namespace stork::disturb
