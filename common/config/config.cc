#include "config/config.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace stork::config {

namespace {
std::string FormatNumber(double v) {
  std::ostringstream os;
  os << v;
  return os.str();
}
}  // namespace

bool Bounds::Contains(double v) const {
  const bool lo_ok = lo_open ? v > lo : v >= lo;
  const bool hi_ok = hi_open ? v < hi : v <= hi;
  return lo_ok && hi_ok;
}

std::string Bounds::Describe() const {
  const bool has_lo = std::isfinite(lo);
  const bool has_hi = std::isfinite(hi);
  if (has_lo && has_hi) {
    return std::string("in ") + (lo_open ? "(" : "[") + FormatNumber(lo) + ", " + FormatNumber(hi) +
           (hi_open ? ")" : "]");
  }
  if (has_lo) return std::string("must be ") + (lo_open ? "> " : ">= ") + FormatNumber(lo);
  if (has_hi) return std::string("must be ") + (hi_open ? "< " : "<= ") + FormatNumber(hi);
  return "any finite number";
}

Section::Section(YAML::Node node, std::string file, std::string base_dir, std::string path)
    : node_(std::move(node)),
      file_(std::move(file)),
      base_dir_(std::move(base_dir)),
      path_(std::move(path)) {}

Section Section::LoadFile(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw ConfigError(path + ": cannot open config file");
  std::stringstream buffer;
  buffer << in.rdbuf();
  const std::filesystem::path p(path);
  const std::string dir = p.has_parent_path() ? p.parent_path().string() : ".";
  return LoadString(buffer.str(), path, dir);
}

Section Section::LoadString(const std::string& text, const std::string& name,
                            const std::string& base_dir) {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw ConfigError(name + ":" + std::to_string(e.mark.line + 1) + ": YAML syntax error: " +
                      e.msg);
  }
  if (root.IsNull()) root = YAML::Node(YAML::NodeType::Map);
  if (!root.IsMap()) throw ConfigError(name + ": the top level must be a map of settings");
  return Section(root, name, base_dir, "");
}

std::string Section::Where(const std::string& key) const {
  std::string where = file_;
  const YAML::Node n = node_[key];
  if (n.IsDefined() && n.Mark().line >= 0) {
    where += ":" + std::to_string(n.Mark().line + 1);
  } else if (node_.Mark().line >= 0 && !path_.empty()) {
    where += ":" + std::to_string(node_.Mark().line + 1);
  }
  return where + ": " + (path_.empty() ? key : path_ + "." + key);
}

void Section::Fail(const std::string& key, const std::string& what) const {
  throw ConfigError(Where(key) + ": " + what);
}

bool Section::Has(const std::string& key) const {
  return node_.IsMap() && node_[key].IsDefined() && !node_[key].IsNull();
}

Section Section::Sub(const std::string& key) const {
  const std::string path = path_.empty() ? key : path_ + "." + key;
  if (!Has(key)) return Section(YAML::Node(YAML::NodeType::Map), file_, base_dir_, path);
  const YAML::Node n = node_[key];
  if (!n.IsMap()) Fail(key, "expected a map of settings");
  return Section(n, file_, base_dir_, path);
}

double Section::ReadNumber(const YAML::Node& n, const std::string& key, Bounds bounds) const {
  double v = 0.0;
  if (!n.IsScalar()) Fail(key, "expected a number");
  try {
    v = n.as<double>();
  } catch (const YAML::Exception&) {
    Fail(key, "expected a number, got '" + n.Scalar() + "'");
  }
  if (!std::isfinite(v)) Fail(key, "must be finite, got " + n.Scalar());
  if (!bounds.Contains(v)) Fail(key, bounds.Describe() + ", got " + FormatNumber(v));
  return v;
}

void Section::Get(const std::string& key, bool& value) const {
  if (!Has(key)) return;
  try {
    value = node_[key].as<bool>();
  } catch (const YAML::Exception&) {
    Fail(key, "expected true or false, got '" + node_[key].Scalar() + "'");
  }
}

void Section::Get(const std::string& key, int& value, Bounds bounds) const {
  if (!Has(key)) return;
  const double v = ReadNumber(node_[key], key, bounds);
  if (v != std::floor(v) || std::fabs(v) > 2147483647.0) {
    Fail(key, "expected a whole number, got " + node_[key].Scalar());
  }
  value = static_cast<int>(v);
}

void Section::Get(const std::string& key, double& value, Bounds bounds) const {
  if (!Has(key)) return;
  value = ReadNumber(node_[key], key, bounds);
}

void Section::Get(const std::string& key, std::string& value) const {
  if (!Has(key)) return;
  if (!node_[key].IsScalar()) Fail(key, "expected a string");
  value = node_[key].Scalar();
}

void Section::Get(const std::string& key, std::vector<double>& value, Bounds bounds) const {
  if (!Has(key)) return;
  const YAML::Node n = node_[key];
  if (!n.IsSequence()) Fail(key, "expected a list of numbers");
  std::vector<double> out;
  out.reserve(n.size());
  for (std::size_t i = 0; i < n.size(); ++i) {
    out.push_back(ReadNumber(n[i], key + "[" + std::to_string(i) + "]", bounds));
  }
  value = std::move(out);
}

void Section::Get(const std::string& key, Eigen::Vector3d& value, Bounds bounds) const {
  std::array<double, 3> a{value.x(), value.y(), value.z()};
  Get(key, a, bounds);
  value = Eigen::Vector3d(a[0], a[1], a[2]);
}

void Section::GetChoice(const std::string& key, std::string& value,
                        std::initializer_list<const char*> choices) const {
  std::string v = value;
  Get(key, v);
  std::string list;
  for (const char* c : choices) {
    if (v == c) {
      value = v;
      return;
    }
    list += (list.empty() ? "" : ", ") + std::string(c);
  }
  Fail(key, "must be one of " + list + ", got '" + v + "'");
}

void Section::RejectUnknownKeys(std::initializer_list<const char*> known) const {
  if (!node_.IsMap()) return;
  for (const auto& kv : node_) {
    if (!kv.first.IsScalar()) {  // `? [a, b]: 1` or `{x: 1}: 2`: as<std::string>() would throw
      throw ConfigError(file_ + ":" + std::to_string(kv.first.Mark().line + 1) + ": " +
                        (path_.empty() ? "" : path_ + ": ") + "a setting's name must be a plain word");
    }
    const std::string k = kv.first.as<std::string>();
    bool ok = false;
    std::string list;
    for (const char* c : known) {
      ok = ok || k == c;
      list += (list.empty() ? "" : ", ") + std::string(c);
    }
    if (!ok) Fail(k, "unknown setting (known here: " + list + ")");
  }
}

std::string Section::ResolvePath(const std::string& path) const {
  if (path.empty()) return path;
  const std::filesystem::path p(path);
  if (p.is_absolute()) return path;
  return (std::filesystem::path(base_dir_) / p).lexically_normal().string();
}

}  // namespace stork::config
