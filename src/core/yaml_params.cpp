#include "view_graph_nav/core/yaml_params.h"

#include <cmath>
#include <sstream>

#include "view_graph_nav/core/errors.h"
#include "view_graph_nav/core/physical_limits.h"

namespace vgn {

namespace {
std::string describe(const YAML::Node& n) {
  if (!n.IsDefined() || n.IsNull()) return "nothing";
  if (n.IsScalar()) return "'" + n.Scalar() + "'";
  if (n.IsSequence()) return "a list";
  return "a mapping";
}
}  // namespace

YamlReader::YamlReader(const YAML::Node& node, std::string source, std::string prefix)
    : node_(node), source_(std::move(source)), prefix_(std::move(prefix)) {
  if (!node_.IsMap()) {
    std::string where = prefix_.empty() ? "(top level)" : prefix_.substr(0, prefix_.size() - 1);
    throw ConfigError(source_ + ": " + where + ": expected a mapping, got " + describe(node_));
  }
}

void YamlReader::fail(const std::string& key, const std::string& expected, const std::string& got) const {
  std::string message = source_ + ": " + keyName(key) + ": expected " + expected;
  if (!got.empty()) message += ", got " + got;
  throw ConfigError(escapedForMessage(message, 400));
}

YAML::Node YamlReader::get(const std::string& key) const { return node_[key]; }

bool YamlReader::has(const std::string& key) const {
  const YAML::Node n = node_[key];
  return n.IsDefined() && !n.IsNull();
}

double YamlReader::requiredDouble(const std::string& key) const {
  const YAML::Node n = get(key);
  if (!n.IsDefined() || n.IsNull()) fail(key, "a number", "nothing (the key is required)");
  if (!n.IsScalar()) fail(key, "a number", describe(n));
  double value = 0.0;
  try {
    value = n.as<double>();
  } catch (const YAML::Exception&) {
    fail(key, "a number", describe(n));
  }
  if (!std::isfinite(value)) fail(key, "a finite number", describe(n));
  return value;
}

double YamlReader::optionalDouble(const std::string& key, double fallback) const {
  return has(key) ? requiredDouble(key) : fallback;
}

double YamlReader::positiveDouble(const std::string& key, double fallback) const {
  const double v = optionalDouble(key, fallback);
  if (!(v > 0.0)) fail(key, "a positive number", describe(get(key)));
  return v;
}

double YamlReader::nonNegativeDouble(const std::string& key, double fallback) const {
  const double v = optionalDouble(key, fallback);
  if (!(v >= 0.0)) fail(key, "a number >= 0", describe(get(key)));
  return v;
}

double YamlReader::unitDouble(const std::string& key, double fallback) const {
  const double v = optionalDouble(key, fallback);
  if (!(v >= 0.0 && v <= 1.0)) fail(key, "a number in [0, 1]", describe(get(key)));
  return v;
}

std::uint64_t YamlReader::seed(const std::string& key, std::uint64_t fallback) const {
  const int value = optionalInt(key, static_cast<int>(fallback));
  if (value < 0) fail(key, "an integer >= 0", std::to_string(value));
  return static_cast<std::uint64_t>(value);
}

int YamlReader::optionalInt(const std::string& key, int fallback) const {
  if (!has(key)) return fallback;
  const YAML::Node n = get(key);
  if (!n.IsScalar()) fail(key, "an integer", describe(n));
  try {
    return n.as<int>();
  } catch (const YAML::Exception&) {
    fail(key, "an integer", describe(n));
  }
}

int YamlReader::positiveInt(const std::string& key, int fallback) const {
  const int v = optionalInt(key, fallback);
  if (v <= 0) fail(key, "a positive integer", describe(get(key)));
  return v;
}

bool YamlReader::optionalBool(const std::string& key, bool fallback) const {
  if (!has(key)) return fallback;
  const YAML::Node n = get(key);
  if (!n.IsScalar()) fail(key, "true or false", describe(n));
  try {
    return n.as<bool>();
  } catch (const YAML::Exception&) {
    fail(key, "true or false", describe(n));
  }
}

std::string YamlReader::requiredString(const std::string& key) const {
  const YAML::Node n = get(key);
  if (!n.IsDefined() || n.IsNull()) fail(key, "a string", "nothing (the key is required)");
  if (!n.IsScalar()) fail(key, "a string", describe(n));
  return n.Scalar();
}

std::string YamlReader::optionalString(const std::string& key, const std::string& fallback) const {
  return has(key) ? requiredString(key) : fallback;
}

std::vector<double> YamlReader::doubleList(const std::string& key, std::size_t expected_size) const {
  const YAML::Node n = get(key);
  std::ostringstream what;
  what << "a list of " << expected_size << " numbers";
  if (!n.IsDefined() || n.IsNull()) fail(key, what.str(), "nothing (the key is required)");
  if (!n.IsSequence()) fail(key, what.str(), describe(n));
  if (n.size() != expected_size) fail(key, what.str(), "a list of " + std::to_string(n.size()));
  std::vector<double> out;
  for (std::size_t i = 0; i < n.size(); ++i) {
    double v = 0.0;
    bool ok = n[i].IsScalar();
    if (ok) {
      try {
        v = n[i].as<double>();
      } catch (const YAML::Exception&) {
        ok = false;
      }
    }
    if (!ok || !std::isfinite(v)) fail(key, what.str(), "element " + std::to_string(i) + " " + describe(n[i]));
    out.push_back(v);
  }
  return out;
}

bool YamlReader::hasChild(const std::string& key) const { return has(key) && get(key).IsMap(); }

YamlReader YamlReader::child(const std::string& key) const {
  const YAML::Node n = get(key);
  if (!n.IsDefined() || n.IsNull()) fail(key, "a mapping", "nothing (the key is required)");
  if (!n.IsMap()) fail(key, "a mapping", describe(n));
  return YamlReader(n, source_, prefix_ + key + ".");
}

void YamlReader::rejectUnknownKeys(const std::set<std::string>& known) const {
  for (const auto& kv : node_) {
    const std::string key = kv.first.as<std::string>();
    if (known.count(key) == 0) {
      std::string list;
      for (const auto& k : known) list += (list.empty() ? "" : ", ") + k;
      throw ConfigError(escapedForMessage(source_ + ": " + keyName(key) + ": unknown key (known keys: " + list + ")",
                                          1000));
    }
  }
}

YAML::Node loadYamlFile(const std::string& path) {
  try {
    return YAML::LoadFile(path);
  } catch (const YAML::BadFile&) {
    throw ConfigError(path + ": cannot open the file");
  } catch (const YAML::ParserException& e) {
    throw ConfigError(escapedForMessage(path + ": line " + std::to_string(e.mark.line + 1) + ": invalid YAML: " + e.msg,
                                        400));
  }
}

}  // namespace vgn
