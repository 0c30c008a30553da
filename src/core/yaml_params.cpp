#include "view_graph_nav/core/yaml_params.h"

#include <algorithm>
#include <cerrno>
#include <climits>
#include <cmath>
#include <cstdlib>
#include <map>
#include <set>

#include "view_graph_nav/core/atomic_file.h"
#include "view_graph_nav/core/errors.h"
#include "view_graph_nav/core/physical_limits.h"

namespace vgn {

struct YamlReader::Record {
  std::set<std::string> read;                               // keys of this map asked for
  std::map<std::string, std::shared_ptr<Record>> children;  // maps opened below: "key", "key[i]", "key[i][j]"

  std::shared_ptr<Record> child(const std::string& key) {
    std::shared_ptr<Record>& slot = children[key];
    if (!slot) slot = std::make_shared<Record>();
    return slot;
  }
};

namespace {

constexpr std::size_t kMessageBytes = 600;  // a message quotes at most this much of a damaged file

bool isNumberText(const YAML::Node& n, double* value) {
  if (!n.IsDefined() || !n.IsScalar() || n.Tag() == "!") return false;
  const std::string& text = n.Scalar();
  if (text.empty()) return false;
  char* end = nullptr;
  *value = std::strtod(text.c_str(), &end);
  return end == text.c_str() + text.size();
}

bool inRange(double v, YamlRange range) {
  if (!std::isfinite(v)) return false;
  switch (range) {
    case YamlRange::kPositive:
      return v > 0.0;
    case YamlRange::kNonNegative:
      return v >= 0.0;
    case YamlRange::kUnit:
      return v >= 0.0 && v <= 1.0;
    case YamlRange::kFinite:
      break;
  }
  return true;
}

// An integer in [min, max] from a plain scalar, or false.
bool isIntegerText(const YAML::Node& n, long min, long max, long* value) {
  if (!n.IsDefined() || !n.IsScalar() || n.Tag() == "!") return false;
  const std::string& text = n.Scalar();
  if (text.empty()) return false;
  errno = 0;
  char* end = nullptr;
  *value = std::strtol(text.c_str(), &end, 10);
  return end == text.c_str() + text.size() && errno != ERANGE && *value >= min && *value <= max;
}

std::string integerWhat(long min, long max) {
  if (min == LONG_MIN && max == LONG_MAX) return "an integer";
  if (min == 0 && max >= INT_MAX) return "an integer >= 0";
  return "an integer in [" + std::to_string(min) + ", " + std::to_string(max) + "]";
}

// Levenshtein distance: the fewest insertions, deletions and substitutions turning a into b.
std::size_t editDistance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diagonal = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t above = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diagonal = above;
    }
  }
  return row[b.size()];
}

// The lines of `value` or, when it has none, of its parent.
int lineOr(const YAML::Node& value, int parent_line) {
  const int line = yamlLine(value);
  return line > 0 ? line : parent_line;
}

void finishValue(const YAML::Node& value, const YamlReader::Record& record, const std::string& record_key,
                 const std::string& name, const std::string& source);

void finishMap(const YAML::Node& map, const YamlReader::Record& record, const std::string& prefix,
               const std::string& source) {
  for (const auto& entry : map) {
    const std::string key = entry.first.Scalar();
    if (record.read.count(key) == 0) {
      std::string known;
      for (const std::string& k : record.read) known += (known.empty() ? "" : ", ") + k;
      throwConfigError(source, prefix + key, "a known key (" + known + ")", "an unknown key", yamlLine(entry.first));
    }
    finishValue(entry.second, record, key, prefix + key, source);
  }
}

void finishValue(const YAML::Node& value, const YamlReader::Record& record, const std::string& record_key,
                 const std::string& name, const std::string& source) {
  if (value.IsMap()) {
    const auto child = record.children.find(record_key);
    if (child != record.children.end()) finishMap(value, *child->second, name + ".", source);
  } else if (value.IsSequence()) {
    // Only lists with opened maps below them are walked (not the long lists of numbers).
    const std::string open = record_key + "[";
    const auto below = record.children.lower_bound(open);
    if (below == record.children.end() || below->first.compare(0, open.size(), open) != 0) return;
    for (std::size_t i = 0; i < value.size(); ++i) {
      const std::string index = "[" + std::to_string(i) + "]";
      finishValue(value[i], record, record_key + index, name + index, source);
    }
  }
}

}  // namespace

void throwConfigError(const std::string& source, const std::string& key, const std::string& expected,
                      const std::string& got, int line) {
  std::string message = source + ": " + (key.empty() ? "(top level)" : key) + ": expected " + expected;
  if (!got.empty()) message += ", got " + got;
  if (line > 0) message += " (line " + std::to_string(line) + ")";
  throw ConfigError(escapedForMessage(message, kMessageBytes));
}

int yamlLine(const YAML::Node& node) {
  if (!node.IsDefined()) return -1;
  const YAML::Mark mark = node.Mark();
  return mark.is_null() ? -1 : mark.line + 1;
}

std::string describeYaml(const YAML::Node& node) {
  if (!node.IsDefined()) return "nothing (missing key)";
  switch (node.Type()) {
    case YAML::NodeType::Null:
      return "nothing (null)";
    case YAML::NodeType::Sequence:
      if (node.size() == 0) return "an empty list";
      return "a list of " + std::to_string(node.size()) + (node.size() == 1 ? " item" : " items");
    case YAML::NodeType::Map:
      return "a map";
    case YAML::NodeType::Scalar: {
      std::string text;
      for (char c : node.Scalar()) text += (static_cast<unsigned char>(c) < 0x20) ? ' ' : c;
      if (text.size() > 40) text = text.substr(0, 37) + "...";
      return node.Tag() == "!" ? "the string \"" + text + "\"" : "'" + text + "'";
    }
    default:
      return "an undefined node";
  }
}

const char* describeRange(YamlRange range) {
  switch (range) {
    case YamlRange::kPositive:
      return "a positive number";
    case YamlRange::kNonNegative:
      return "a non-negative number";
    case YamlRange::kUnit:
      return "a number in [0, 1]";
    case YamlRange::kFinite:
      break;
  }
  return "a finite number";
}

// ---------------------------------------------------------------------------------------------------
// YamlReader

YamlReader::YamlReader(const YAML::Node& node, std::string source, std::string prefix)
    : YamlReader(node, std::move(source), std::move(prefix), std::make_shared<Record>()) {}

YamlReader::YamlReader(const YAML::Node& node, std::string source, std::string prefix,
                       std::shared_ptr<Record> record)
    : node_(node), source_(std::move(source)), prefix_(std::move(prefix)), record_(std::move(record)) {
  const std::string where = prefix_.empty() ? "" : prefix_.substr(0, prefix_.size() - 1);
  if (!node_.IsMap()) throwConfigError(source_, where, "a map", describeYaml(node_), yamlLine(node_));
  std::set<std::string> seen;
  for (const auto& entry : node_) {
    if (!entry.first.IsScalar()) {
      throwConfigError(source_, where, "text keys", describeYaml(entry.first), lineOr(entry.first, line()));
    }
    if (!seen.insert(entry.first.Scalar()).second) {
      throwConfigError(source_, keyName(entry.first.Scalar()), "each key once", "a duplicate key",
                       lineOr(entry.first, line()));
    }
  }
}

std::string YamlReader::keyName(const std::string& key) const { return prefix_ + key; }

YAML::Node YamlReader::get(const std::string& key) const {
  record_->read.insert(key);
  return node_[key];  // node_ is const here: a missing key is not inserted
}

void YamlReader::markRead(const std::string& key) const { record_->read.insert(key); }

void YamlReader::markAllRead() const {
  for (const auto& entry : node_) record_->read.insert(entry.first.Scalar());
}

bool YamlReader::has(const std::string& key) const {
  const YAML::Node n = get(key);
  return n.IsDefined() && !n.IsNull();
}

void YamlReader::fail(const std::string& key, const std::string& expected, const std::string& got) const {
  const YAML::Node n = key.empty() ? node_ : node_[key];
  throwConfigError(source_, key.empty() ? prefix_.substr(0, prefix_.empty() ? 0 : prefix_.size() - 1) : keyName(key),
                   expected, got, lineOr(n, line()));
}

void YamlReader::failValue(const std::string& key, const std::string& what, const YAML::Node& value) const {
  std::string got = describeYaml(value);
  if (!value.IsDefined()) got = "nothing (missing key" + misspeltHint(key) + ")";
  throwConfigError(source_, keyName(key), what, got, lineOr(value, line()));
}

// "; misspelt as 'raduis_m' (line 8)?" for an unread key of this map within two edits of the missing
// `key` (a missing key is often a misspelt one); "" when there is none.
std::string YamlReader::misspeltHint(const std::string& key) const {
  for (const auto& entry : node_) {
    const std::string& other = entry.first.Scalar();
    if (record_->read.count(other) == 0 && editDistance(key, other) <= std::min<std::size_t>(2, key.size() / 2)) {
      const int line = yamlLine(entry.first);
      const std::string where = line > 0 ? " (line " + std::to_string(line) + ")" : "";
      return "; misspelt as '" + other + "'" + where + "?";
    }
  }
  return "";
}

YAML::Node YamlReader::required(const std::string& key, const std::string& what) const {
  const YAML::Node n = get(key);
  if (!n.IsDefined() || n.IsNull()) failValue(key, what, n);
  return n;
}

double YamlReader::number(const std::string& key, YamlRange range) const {
  const YAML::Node n = get(key);
  double value = 0.0;
  if (!isNumberText(n, &value) || !inRange(value, range)) failValue(key, describeRange(range), n);
  return value;
}

double YamlReader::number(const std::string& key, YamlRange range, double fallback) const {
  return has(key) ? number(key, range) : fallback;
}

long YamlReader::integer(const std::string& key, long min, long max) const {
  const YAML::Node n = get(key);
  long value = 0;
  if (!isIntegerText(n, min, max, &value)) failValue(key, integerWhat(min, max), n);
  return value;
}

int YamlReader::optionalInt(const std::string& key, int fallback) const {
  if (!has(key)) return fallback;
  long value = 0;
  if (!isIntegerText(get(key), INT_MIN, INT_MAX, &value)) failValue(key, "an integer", get(key));
  return static_cast<int>(value);
}

int YamlReader::positiveInt(const std::string& key, int fallback) const {
  if (!has(key)) return fallback;
  long value = 0;
  if (!isIntegerText(get(key), 1, INT_MAX, &value)) failValue(key, "a positive integer", get(key));
  return static_cast<int>(value);
}

std::uint64_t YamlReader::seed(const std::string& key, std::uint64_t fallback) const {
  if (!has(key)) return fallback;
  long value = 0;
  if (!isIntegerText(get(key), 0, INT_MAX, &value)) failValue(key, "an integer >= 0", get(key));
  return static_cast<std::uint64_t>(value);
}

bool YamlReader::optionalBool(const std::string& key, bool fallback) const {
  if (!has(key)) return fallback;
  const YAML::Node n = get(key);
  bool value = false;
  if (!n.IsScalar() || n.Tag() == "!" || !YAML::convert<bool>::decode(n, value)) failValue(key, "true or false", n);
  return value;
}

std::string YamlReader::requiredString(const std::string& key) const {
  const YAML::Node n = required(key, "a string");
  if (!n.IsScalar()) failValue(key, "a string", n);
  return n.Scalar();
}

std::string YamlReader::optionalString(const std::string& key, const std::string& fallback) const {
  return has(key) ? requiredString(key) : fallback;
}

std::vector<double> YamlReader::doubleList(const std::string& key, std::size_t expected_size) const {
  const std::string what = "a list of " + std::to_string(expected_size) + " numbers";
  return list(key, what, expected_size, expected_size).numbers(YamlRange::kFinite);
}

YamlList YamlReader::list(const std::string& key, const std::string& what, std::size_t min_size,
                          std::size_t max_size) const {
  const YAML::Node n = get(key);
  if (!n.IsDefined() || !n.IsSequence() || n.size() < min_size || n.size() > max_size) failValue(key, what, n);
  return YamlList(n, source_, keyName(key), key, record_, lineOr(n, line()));
}

YamlReader YamlReader::child(const std::string& key, const std::string& what) const {
  const YAML::Node n = get(key);
  if (!n.IsDefined() || !n.IsMap()) failValue(key, what, n);
  return YamlReader(n, source_, keyName(key) + ".", record_->child(key));
}

bool YamlReader::hasChild(const std::string& key) const { return has(key) && get(key).IsMap(); }

void YamlReader::finish() const { finishMap(node_, *record_, prefix_, source_); }

// ---------------------------------------------------------------------------------------------------
// YamlList

YamlList::YamlList(const YAML::Node& node, std::string source, std::string name, std::string record_key,
                   std::shared_ptr<YamlReader::Record> record, int line)
    : node_(node),
      source_(std::move(source)),
      name_(std::move(name)),
      record_key_(std::move(record_key)),
      record_(std::move(record)),
      line_(line) {}

void YamlList::fail(const std::string& expected, const std::string& got) const {
  throwConfigError(source_, name_, expected, got, line_);
}

void YamlList::failElement(std::size_t i, const std::string& expected, const std::string& got) const {
  throwConfigError(source_, elementName(i), expected, got, i < size() ? lineOr(node_[i], line_) : line_);
}

double YamlList::number(std::size_t i, YamlRange range) const {
  const YAML::Node n = node_[i];
  double value = 0.0;
  if (!isNumberText(n, &value) || !inRange(value, range)) failElement(i, describeRange(range), describeYaml(n));
  return value;
}

std::vector<double> YamlList::numbers(YamlRange range) const {
  std::vector<double> values;
  values.reserve(size());
  // Iterating is much cheaper than indexing each element (a node lookup each): the snapshots of a
  // 10 000-node view graph are 720 000 numbers.
  for (const YAML::Node& element : node_) {
    double value = 0.0;
    if (!isNumberText(element, &value) || !inRange(value, range)) {
      failElement(values.size(), describeRange(range), describeYaml(element));
    }
    values.push_back(value);
  }
  return values;
}

long YamlList::integer(std::size_t i, long min, long max) const {
  const YAML::Node n = node_[i];
  long value = 0;
  if (!isIntegerText(n, min, max, &value)) failElement(i, integerWhat(min, max), describeYaml(n));
  return value;
}

std::string YamlList::string(std::size_t i, const std::string& what) const {
  const YAML::Node n = node_[i];
  if (!n.IsScalar()) failElement(i, what, describeYaml(n));
  return n.Scalar();
}

YamlReader YamlList::map(std::size_t i, const std::string& what) const {
  const YAML::Node n = node_[i];
  if (!n.IsMap()) failElement(i, what, describeYaml(n));
  const std::string index = "[" + std::to_string(i) + "]";
  return YamlReader(n, source_, name_ + index + ".", record_->child(record_key_ + index));
}

YamlList YamlList::list(std::size_t i, const std::string& what, std::size_t min_size, std::size_t max_size) const {
  const YAML::Node n = node_[i];
  if (!n.IsSequence() || n.size() < min_size || n.size() > max_size) failElement(i, what, describeYaml(n));
  const std::string index = "[" + std::to_string(i) + "]";
  return YamlList(n, source_, name_ + index, record_key_ + index, record_, lineOr(n, line_));
}

// ---------------------------------------------------------------------------------------------------
// Files

YAML::Node parseYaml(const std::string& text, const std::string& source) {
  try {
    return YAML::Load(text);
  } catch (const YAML::Exception& e) {
    std::string got = "a syntax error";
    if (!e.mark.is_null()) got += " at column " + std::to_string(e.mark.column + 1);
    throwConfigError(source, "(document)", "valid YAML", got + ": " + e.msg,
                     e.mark.is_null() ? -1 : e.mark.line + 1);
  }
}

std::string readYamlText(const std::string& path) {
  try {
    return readFile(path);
  } catch (const IoError& e) {
    std::string why = e.what();
    if (why.rfind(path + ": ", 0) == 0) why = why.substr(path.size() + 2);
    throwConfigError(path, "(file)", "a readable file", why, -1);
  }
}

YAML::Node loadYamlFile(const std::string& path) { return parseYaml(readYamlText(path), path); }

}  // namespace vgn
