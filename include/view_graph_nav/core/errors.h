// Exceptions thrown by the core library. The ROS layer catches them at its boundary; the core never
// exits the process.
#pragma once

#include <stdexcept>
#include <string>

namespace vgn {

// A configuration or input file is invalid. The message is one line naming the file, the key and
// what was expected, e.g. "arena.yaml: obstacles[3].radius_m: expected a positive number, got -0.1".
class ConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// An argument to a core function is outside its domain (NaN, negative size, pose inside an obstacle).
class InvalidArgument : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

// A solver failed: its report is not usable or its final cost is not finite (the message says why).
class SolveFailed : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// A file could not be read or written.
class IoError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace vgn
