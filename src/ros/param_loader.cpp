#include "view_graph_nav/ros/param_loader.h"

#include <ros/param.h>
#include <xmlrpcpp/XmlRpcValue.h>

namespace vgn {

namespace {

YAML::Node toYaml(XmlRpc::XmlRpcValue& value) {
  switch (value.getType()) {
    case XmlRpc::XmlRpcValue::TypeBoolean:
      return YAML::Node(static_cast<bool>(value));
    case XmlRpc::XmlRpcValue::TypeInt:
      return YAML::Node(static_cast<int>(value));
    case XmlRpc::XmlRpcValue::TypeDouble: {
      // Keep full precision: YAML::Node(double) would format with the stream default.
      char buffer[64];
      std::snprintf(buffer, sizeof(buffer), "%.17g", static_cast<double>(value));
      return YAML::Node(std::string(buffer));
    }
    case XmlRpc::XmlRpcValue::TypeString:
      return YAML::Node(static_cast<std::string>(value));
    case XmlRpc::XmlRpcValue::TypeArray: {
      YAML::Node list(YAML::NodeType::Sequence);
      for (int i = 0; i < value.size(); ++i) list.push_back(toYaml(value[i]));
      return list;
    }
    case XmlRpc::XmlRpcValue::TypeStruct: {
      YAML::Node map(YAML::NodeType::Map);
      for (auto& kv : value) map[kv.first] = toYaml(kv.second);
      return map;
    }
    default:
      return YAML::Node();
  }
}

}  // namespace

YAML::Node privateParametersAsYaml(const ros::NodeHandle& private_nh) {
  XmlRpc::XmlRpcValue value;
  if (!ros::param::get(private_nh.getNamespace(), value) || value.getType() != XmlRpc::XmlRpcValue::TypeStruct) {
    return YAML::Node(YAML::NodeType::Map);
  }
  return toYaml(value);
}

std::string parameterSource(const ros::NodeHandle& private_nh) {
  return "parameters of " + private_nh.getNamespace();
}

}  // namespace vgn
