#include "disturb_args.h"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <sstream>

namespace stork::disturb {
namespace {

Parsed Error(const std::string& what) {
  Parsed p;
  p.error = what;
  return p;
}

/// Reads a required/optional number with a lower bound; returns an error message or "".
std::string ReadNumber(const std::optional<std::string>& text, const char* flag, const char* unit,
                       bool required, bool allow_zero, double& out) {
  if (!text) {
    return required ? std::string(flag) + ": required" : std::string();
  }
  const auto v = ParseFinite(*text);
  if (!v) return std::string(flag) + ": expected a finite number [" + unit + "], got '" + *text + "'";
  if (*v < 0.0 || (!allow_zero && *v == 0.0)) {
    return std::string(flag) + ": must be " + (allow_zero ? ">= 0" : "> 0") + " [" + unit +
           "], got " + *text;
  }
  out = *v;
  return {};
}

}  // namespace

std::optional<double> ParseFinite(const std::string& text) {
  if (text.empty()) return std::nullopt;
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(text.c_str(), &end);
  if (errno != 0 || end != text.c_str() + text.size() || !std::isfinite(v)) return std::nullopt;
  return v;
}

std::optional<std::array<double, 3>> ParseVector3(const std::string& text) {
  std::array<double, 3> v{};
  std::stringstream ss(text);
  std::string item;
  int n = 0;
  while (std::getline(ss, item, ',')) {
    if (n == 3) return std::nullopt;
    const auto x = ParseFinite(item);
    if (!x) return std::nullopt;
    v[static_cast<std::size_t>(n++)] = *x;
  }
  if (n != 3 || (!text.empty() && text.back() == ',')) return std::nullopt;
  return v;
}

Parsed ParseBall(const BallArgs& args) {
  Request r;
  r.kind = Request::Kind::kBall;
  if (auto e = ReadNumber(args.mass, "--mass", "kg", true, false, r.mass); !e.empty()) return Error(e);
  if (!args.from) return Error("--from: required (front or side)");
  if (*args.from == "front") {
    r.from_side = false;
  } else if (*args.from == "side") {
    r.from_side = true;
  } else {
    return Error("--from: must be front or side, got '" + *args.from + "'");
  }
  if (auto e = ReadNumber(args.radius, "--radius", "m", false, false, r.radius); !e.empty()) return Error(e);
  if (auto e = ReadNumber(args.drop_height, "--drop-height", "m", false, false, r.drop_height); !e.empty()) {
    return Error(e);
  }
  if (auto e = ReadNumber(args.at, "--at", "s", false, true, r.start_time); !e.empty()) return Error(e);
  Parsed p;
  p.request = r;
  return p;
}

Parsed ParsePush(const PushArgs& args) {
  Request r;
  r.kind = Request::Kind::kPush;
  if (auto e = ReadNumber(args.force, "--force", "N", true, true, r.force); !e.empty()) return Error(e);
  if (auto e = ReadNumber(args.duration, "--duration", "s", true, false, r.duration); !e.empty()) {
    return Error(e);
  }
  if (!args.dir) return Error("--dir: required (X,Y,Z)");
  const auto d = ParseVector3(*args.dir);
  if (!d) return Error("--dir: expected X,Y,Z with three finite numbers, got '" + *args.dir + "'");
  const double norm = std::sqrt((*d)[0] * (*d)[0] + (*d)[1] * (*d)[1] + (*d)[2] * (*d)[2]);
  if (!(norm > 1e-9)) return Error("--dir: must not be the zero vector, got '" + *args.dir + "'");
  for (int i = 0; i < 3; ++i) r.direction[static_cast<std::size_t>(i)] = (*d)[static_cast<std::size_t>(i)] / norm;
  if (!args.body || args.body->empty()) return Error("--body: required (a URDF link name, e.g. torso)");
  if (args.body->size() > 31) return Error("--body: at most 31 characters, got '" + *args.body + "'");
  r.body = *args.body;
  if (args.point) {
    const auto p = ParseVector3(*args.point);
    if (!p) return Error("--point: expected X,Y,Z with three finite numbers, got '" + *args.point + "'");
    r.point = *p;
  }
  if (auto e = ReadNumber(args.at, "--at", "s", false, true, r.start_time); !e.empty()) return Error(e);
  Parsed out;
  out.request = r;
  return out;
}

}  // namespace stork::disturb
