#pragma once
// The pure core of stork-disturb: turns command-line values into a validated disturbance request.
// No DDS. Every error names the argument, so the CLI can print it and exit with code 2.

#include <array>
#include <optional>
#include <string>

namespace stork::disturb {

/// A validated request (SI units). Zero radius/drop height mean "the simulator's default".
struct Request {
  enum class Kind { kBall, kPush } kind = Kind::kBall;
  // Ball
  double mass = 0.0;         ///< [kg] > 0
  bool from_side = false;    ///< false: front (along -x into the front face); true: side (along -y)
  double radius = 0.0;       ///< [m] > 0, or 0 = default
  double drop_height = 0.0;  ///< [m] > 0, or 0 = default
  // Push
  double force = 0.0;                   ///< magnitude [N] >= 0
  double duration = 0.0;                ///< [s] > 0
  std::array<double, 3> direction{};    ///< unit vector in W (normalised here)
  std::string body;                     ///< URDF link name, <= 31 characters
  std::array<double, 3> point{};        ///< application point in the body frame [m]
  // Both
  double start_time = 0.0;  ///< simulation time at which the simulator starts it [s]; 0 = at once
};

/// Raw strings from the command line; an empty optional = not given.
struct BallArgs {
  std::optional<std::string> mass, from, radius, drop_height, at;
};
struct PushArgs {
  std::optional<std::string> force, duration, dir, body, point, at;
};

/// Result: a request, or an error message naming the argument (e.g. "--mass: must be > 0 [kg], got -3").
struct Parsed {
  std::optional<Request> request;
  std::string error;
};

Parsed ParseBall(const BallArgs& args);
Parsed ParsePush(const PushArgs& args);

/// A finite number from text (the whole text), or nullopt ("abc", "1x", "", "nan", "inf").
std::optional<double> ParseFinite(const std::string& text);
/// "X,Y,Z" with three finite numbers, or nullopt.
std::optional<std::array<double, 3>> ParseVector3(const std::string& text);

}  // namespace stork::disturb
