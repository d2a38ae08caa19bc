#pragma once
// Typed YAML configuration with defaults, validated at load. Each process keeps its parameters in a
// plain struct with defaults and fills it from a Section; every error names the file, the line
// where known, and the full key path, e.g.
//   deploy/config/sim.yaml:12: contact.stiffness: must be > 0, got -3
//
//   auto root = stork::config::Section::LoadFile(path);
//   root.RejectUnknownKeys({"urdf", "contact"});
//   root.Get("urdf", cfg.urdf_path);
//   cfg.urdf_path = root.ResolvePath(cfg.urdf_path);
//   root.Sub("contact").Get("stiffness", cfg.stiffness, stork::config::Positive());

#include <array>
#include <initializer_list>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <yaml-cpp/yaml.h>

namespace stork::config {

/// Any configuration problem: missing file, YAML syntax, missing/unknown/out-of-range field.
class ConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Closed or open numeric bounds for a scalar or every element of a vector field.
struct Bounds {
  double lo = -std::numeric_limits<double>::infinity();
  double hi = std::numeric_limits<double>::infinity();
  bool lo_open = false;
  bool hi_open = false;
  bool Contains(double v) const;
  std::string Describe() const;
};
inline Bounds Positive() { return {0.0, std::numeric_limits<double>::infinity(), true, false}; }
inline Bounds NonNegative() { return {0.0, std::numeric_limits<double>::infinity(), false, false}; }
inline Bounds InRange(double lo, double hi) { return {lo, hi, false, false}; }
inline Bounds Any() { return {}; }

/// One YAML map of a config file, remembering the file and the key path for error messages.
class Section {
 public:
  /// Parses a YAML file; the top level must be a map (an empty file is an empty map).
  static Section LoadFile(const std::string& path);
  /// Parses YAML text; `name` stands for the file in messages. Relative paths resolve from `base_dir`.
  static Section LoadString(const std::string& text, const std::string& name,
                            const std::string& base_dir = ".");

  /// The sub-map `key`; an absent key gives an empty section (all defaults).
  Section Sub(const std::string& key) const;
  bool Has(const std::string& key) const;

  /// Reads `key` into `value` if present (else `value` keeps its default). Numbers must be finite
  /// and within `bounds`. Supported: bool, int, double, std::string, std::vector<double>,
  /// std::array<double, N>, Eigen::Vector3d.
  void Get(const std::string& key, bool& value) const;
  void Get(const std::string& key, int& value, Bounds bounds = Any()) const;
  void Get(const std::string& key, double& value, Bounds bounds = Any()) const;
  void Get(const std::string& key, std::string& value) const;
  void Get(const std::string& key, std::vector<double>& value, Bounds bounds = Any()) const;
  void Get(const std::string& key, Eigen::Vector3d& value, Bounds bounds = Any()) const;
  template <std::size_t N>
  void Get(const std::string& key, std::array<double, N>& value, Bounds bounds = Any()) const {
    std::vector<double> v(value.begin(), value.end());
    Get(key, v, bounds);
    if (Has(key) && v.size() != N) {
      Fail(key, "expected a list of " + std::to_string(N) + " numbers, got " +
                    std::to_string(v.size()));
    }
    for (std::size_t i = 0; i < N; ++i) value[i] = v[i];
  }
  /// A string field that must be one of `choices`.
  void GetChoice(const std::string& key, std::string& value,
                 std::initializer_list<const char*> choices) const;

  /// Fails if the map holds a key outside `known` (catches typos such as `stifness`).
  void RejectUnknownKeys(std::initializer_list<const char*> known) const;
  /// A path from the file, resolved relative to the file's folder (absolute paths unchanged).
  std::string ResolvePath(const std::string& path) const;
  /// Throws ConfigError "file:line: path.key: what".
  [[noreturn]] void Fail(const std::string& key, const std::string& what) const;

  const std::string& file() const { return file_; }

 private:
  Section(YAML::Node node, std::string file, std::string base_dir, std::string path);
  std::string Where(const std::string& key) const;
  double ReadNumber(const YAML::Node& n, const std::string& key, Bounds bounds) const;

  YAML::Node node_;
  std::string file_;
  std::string base_dir_;
  std::string path_;  // key path of this section, "" at the root
};

}  // namespace stork::config
