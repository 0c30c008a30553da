// The one YAML reader of the project: arena files, view-graph files (slow path), robot descriptions,
// experiment and node option files all read their YAML through YamlReader (a mapping) and YamlList (a
// sequence). Every refusal is one line in one wording:
//   "SOURCE: KEY: expected WHAT, got VALUE (line N)"
// where N is the line of the offending node, or of the mapping that should hold a missing key. Nodes
// built in memory (ROS parameters converted to YAML by ros/param_loader) have no line: the message then
// ends after VALUE, and SOURCE names the parameter namespace.
//
// Duplicate keys are refused when a mapping is opened. The reader records which keys of each mapping
// were read (a key counts as read when it is asked for, present or not; a reader, its copies and the
// readers of its child mappings and list elements share the record), and finish() refuses the first
// key in a mapping (or any mapping below it that was opened) that was never read: the typo check needs
// no hand-kept list of known keys. A missing required key names an unread key of its map that is
// within two edits of it ("got nothing (missing key; misspelt as 'raduis_m' (line 8)?)").
//
// Node options are parsed here, in the ROS-free core, from a YAML::Node: the ROS layer converts a
// node's private parameters to YAML and calls the same parsers, so the shipped config files can be
// checked by plain unit tests.
#pragma once

#include <cstddef>
#include <cstdint>
#include <limits>
#include <memory>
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

// Throws ConfigError "SOURCE: KEY: expected EXPECTED, got GOT (line LINE)"; without ", got GOT" when
// `got` is empty and without the line when line <= 0. Control bytes are escaped, the length is bounded.
[[noreturn]] void throwConfigError(const std::string& source, const std::string& key, const std::string& expected,
                                   const std::string& got, int line);

// The 1-based line of a parsed node; -1 when the node is missing or was built in memory.
int yamlLine(const YAML::Node& node);
// What a node is, for "got ...": "'text'" (a plain scalar), "the string \"text\"" (a quoted one),
// "a list of N items", "an empty list", "a map", "nothing (null)", "nothing (missing key)".
std::string describeYaml(const YAML::Node& node);

// The ranges of a number.
enum class YamlRange { kFinite, kPositive, kNonNegative, kUnit };
// "a finite number", "a positive number", "a non-negative number", "a number in [0, 1]".
const char* describeRange(YamlRange range);

class YamlList;

class YamlReader {
 public:
  // `source` names the file or parameter namespace in messages; `prefix` is prepended to keys ("wall.").
  // Throws ConfigError when `node` is not a map or has a duplicate or non-scalar key.
  YamlReader(const YAML::Node& node, std::string source, std::string prefix = "");

  // Whether the key is present and not null (marks the key read).
  bool has(const std::string& key) const;
  // Marks keys read that this parser knows but leaves to others (use_sim_time of every node).
  void markRead(const std::string& key) const;
  // Marks every key of this map read: the keys this parser does not read belong to another one (a
  // motion_model section holds the odometry node's whole parameter set).
  void markAllRead() const;

  // Numbers. A required number must be present; an optional one returns `fallback` when absent or null.
  // Quoted strings are not numbers. Every value must be finite and in `range`.
  double number(const std::string& key, YamlRange range) const;
  double number(const std::string& key, YamlRange range, double fallback) const;
  double requiredDouble(const std::string& key) const { return number(key, YamlRange::kFinite); }
  double optionalDouble(const std::string& key, double fallback) const {
    return number(key, YamlRange::kFinite, fallback);
  }
  double positiveDouble(const std::string& key, double fallback) const {
    return number(key, YamlRange::kPositive, fallback);
  }
  double nonNegativeDouble(const std::string& key, double fallback) const {
    return number(key, YamlRange::kNonNegative, fallback);
  }
  double unitDouble(const std::string& key, double fallback) const { return number(key, YamlRange::kUnit, fallback); }
  // A required decimal integer in [min, max].
  long integer(const std::string& key, long min = std::numeric_limits<long>::min(),
               long max = std::numeric_limits<long>::max()) const;
  int optionalInt(const std::string& key, int fallback) const;
  int positiveInt(const std::string& key, int fallback) const;
  // A random seed: an integer >= 0.
  std::uint64_t seed(const std::string& key, std::uint64_t fallback) const;
  bool optionalBool(const std::string& key, bool fallback) const;
  std::string requiredString(const std::string& key) const;
  std::string optionalString(const std::string& key, const std::string& fallback) const;
  // A required list of exactly `expected_size` finite numbers.
  std::vector<double> doubleList(const std::string& key, std::size_t expected_size) const;

  // A required list; `what` describes it in messages ("a list of obstacles"). Its size must lie in
  // [min_size, max_size] (else "expected WHAT, got a list of N items").
  YamlList list(const std::string& key, const std::string& what, std::size_t min_size = 0,
                std::size_t max_size = std::numeric_limits<std::size_t>::max()) const;
  // A required map; `what` describes it in messages ("a map {x_m, y_m, theta_rad}").
  YamlReader child(const std::string& key, const std::string& what = "a map") const;
  bool hasChild(const std::string& key) const;
  // The node of a key (marks the key read); a missing key gives an undefined node.
  YAML::Node get(const std::string& key) const;

  // Refuses the first key of this map, or of a map opened below it, that was never read:
  // "KEY: expected a known key (a, b, c), got an unknown key (line N)". The known keys are those read.
  void finish() const;

  // Throws "SOURCE: PREFIX+KEY: expected EXPECTED, got GOT (line N)", N the line of the key's value,
  // else of this map. An empty key names the map itself.
  [[noreturn]] void fail(const std::string& key, const std::string& expected, const std::string& got = "") const;

  const YAML::Node& node() const { return node_; }
  const std::string& source() const { return source_; }
  std::string keyName(const std::string& key) const;
  int line() const { return yamlLine(node_); }

  struct Record;  // the keys read in one map and the records of the maps opened below it

 private:
  friend class YamlList;
  YamlReader(const YAML::Node& node, std::string source, std::string prefix, std::shared_ptr<Record> record);
  YAML::Node required(const std::string& key, const std::string& what) const;
  [[noreturn]] void failValue(const std::string& key, const std::string& what, const YAML::Node& value) const;
  std::string misspeltHint(const std::string& key) const;

  YAML::Node node_;
  std::string source_;
  std::string prefix_;
  std::shared_ptr<Record> record_;
};

// A sequence read through a YamlReader (YamlReader::list) or nested in another list. Elements are named
// "KEY[i]" in messages.
class YamlList {
 public:
  std::size_t size() const { return node_.size(); }
  double number(std::size_t i, YamlRange range) const;
  // All elements as finite numbers in `range`.
  std::vector<double> numbers(YamlRange range) const;
  long integer(std::size_t i, long min, long max) const;
  std::string string(std::size_t i, const std::string& what = "a string") const;
  // An element that is a map (opened like YamlReader::child; finish() of the owner reaches it).
  YamlReader map(std::size_t i, const std::string& what = "a map") const;
  // An element that is a list, with the size limits of YamlReader::list.
  YamlList list(std::size_t i, const std::string& what, std::size_t min_size = 0,
                std::size_t max_size = std::numeric_limits<std::size_t>::max()) const;

  // "SOURCE: NAME: expected EXPECTED, got GOT (line of the list)".
  [[noreturn]] void fail(const std::string& expected, const std::string& got) const;
  // The same for element i ("NAME[i]"), with the element's line.
  [[noreturn]] void failElement(std::size_t i, const std::string& expected, const std::string& got) const;
  const std::string& name() const { return name_; }
  const YAML::Node& node() const { return node_; }
  int line() const { return line_; }

 private:
  friend class YamlReader;
  YamlList(const YAML::Node& node, std::string source, std::string name, std::string record_key,
           std::shared_ptr<YamlReader::Record> record, int line);
  std::string elementName(std::size_t i) const { return name_ + "[" + std::to_string(i) + "]"; }

  YAML::Node node_;
  std::string source_;
  std::string name_;        // in messages: the owner's prefix, the key and any indices
  std::string record_key_;  // in the owner's record: the key and any indices
  std::shared_ptr<YamlReader::Record> record_;
  int line_;
};

// Parses YAML text; a syntax error throws
// "SOURCE: (document): expected valid YAML, got a syntax error: WHAT (line N, column M)".
YAML::Node parseYaml(const std::string& text, const std::string& source);
// The text of a file; throws ConfigError "PATH: (file): expected a readable file, got WHY".
std::string readYamlText(const std::string& path);
// Loads a YAML file; throws as readYamlText and parseYaml.
YAML::Node loadYamlFile(const std::string& path);

}  // namespace vgn
