// Reads a node's private parameters as one YAML mapping, so that the core's option parsers
// (ros/*_options.h) can check them with the same messages as for a config file.
#pragma once

#include <string>

#include <ros/node_handle.h>
#include <yaml-cpp/yaml.h>

namespace vgn {

// The whole private namespace of `private_nh` as a YAML mapping (empty mapping when unset).
YAML::Node privateParametersAsYaml(const ros::NodeHandle& private_nh);

// "<node name> parameters" for error messages.
std::string parameterSource(const ros::NodeHandle& private_nh);

}  // namespace vgn
