// Typed reads from a YAML mapping with one-line error messages "SOURCE: KEY: expected WHAT, got VALUE".
// Node options are parsed here, in the ROS-free core, from a YAML::Node: the ROS layer converts a
// node's private parameters to YAML and calls the same parsers, so the shipped config files can be
// checked by plain unit tests.
#pragma once

#include <cstdint>
#include <set>
#include <string>
#include <vector>

#include <yaml-cpp/yaml.h>

#include "view_graph_nav/core/errors.h"

namespace vgn {

// Runs `check` (typically an options struct's validate() after parsing) and turns its InvalidArgument
// into a ConfigError "CONTEXT: <message>", so a config file's error names the file (and section).
template <typename Check>
void rethrowAsConfigError(const std::string& context, Check&& check) {
  try {
    check();
  } catch (const InvalidArgument& e) {
    throw ConfigError(context + ": " + e.what());
  }
}

class YamlReader {
 public:
  // `source` names the file or node in messages; `prefix` is prepended to keys ("wall." …).
  YamlReader(const YAML::Node& node, std::string source, std::string prefix = "");

  bool has(const std::string& key) const;
  // A required key. Throws ConfigError when it is missing or of the wrong type.
  double requiredDouble(const std::string& key) const;
  // An optional key with a default.
  double optionalDouble(const std::string& key, double fallback) const;
  double positiveDouble(const std::string& key, double fallback) const;      // > 0
  double nonNegativeDouble(const std::string& key, double fallback) const;   // >= 0
  double unitDouble(const std::string& key, double fallback) const;          // in [0, 1]
  int optionalInt(const std::string& key, int fallback) const;
  int positiveInt(const std::string& key, int fallback) const;
  bool optionalBool(const std::string& key, bool fallback) const;
  // A random seed: an integer >= 0.
  std::uint64_t seed(const std::string& key, std::uint64_t fallback) const;
  std::string requiredString(const std::string& key) const;
  std::string optionalString(const std::string& key, const std::string& fallback) const;
  std::vector<double> doubleList(const std::string& key, std::size_t expected_size) const;  // required
  YamlReader child(const std::string& key) const;  // a required mapping
  bool hasChild(const std::string& key) const;
  // Refuses keys not in `known` (catches typos): throws ConfigError naming the first unknown key.
  void rejectUnknownKeys(const std::set<std::string>& known) const;
  [[noreturn]] void fail(const std::string& key, const std::string& expected, const std::string& got = "") const;

  const YAML::Node& node() const { return node_; }
  const std::string& source() const { return source_; }
  std::string keyName(const std::string& key) const { return prefix_ + key; }

 private:
  YAML::Node get(const std::string& key) const;
  YAML::Node node_;
  std::string source_;
  std::string prefix_;
};

// Loads a YAML file; throws ConfigError naming the file and the line of a syntax error.
YAML::Node loadYamlFile(const std::string& path);

}  // namespace vgn
