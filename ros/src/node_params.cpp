#include "node_params.hpp"

#include <xmlrpcpp/XmlRpcValue.h>

#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "tablegrasp/core/errors.hpp"
#include "tablegrasp/io/params_file.hpp"

namespace tablegrasp::ros_bridge {
namespace {

const char* const kWhere = "ROS parameters (~)";

// The parameter server's values as JSON, for the library's parameter reader; a mapping's `skip`
// keys are left out. A NaN or an infinity becomes null, which the reader refuses by name.
nlohmann::json to_json(XmlRpc::XmlRpcValue& value, const std::set<std::string>& skip = {}) {
  switch (value.getType()) {
    case XmlRpc::XmlRpcValue::TypeBoolean: return bool(value);
    case XmlRpc::XmlRpcValue::TypeInt: return int(value);
    case XmlRpc::XmlRpcValue::TypeDouble: return double(value);
    case XmlRpc::XmlRpcValue::TypeString: return std::string(value);
    case XmlRpc::XmlRpcValue::TypeArray: {
      nlohmann::json array = nlohmann::json::array();
      for (int i = 0; i < value.size(); ++i) array.push_back(to_json(value[i]));
      return array;
    }
    case XmlRpc::XmlRpcValue::TypeStruct: {
      nlohmann::json object = nlohmann::json::object();
      for (auto& [key, item] : value)
        if (!skip.count(key)) object[key] = to_json(item);
      return object;
    }
    default: return nullptr;
  }
}

// Reads `all[name]` into `value` when present, and adds the name to `taken` (the rest goes to the
// library's reader).
template <class T>
void take(XmlRpc::XmlRpcValue& all, const char* name, T& value, std::set<std::string>& taken) {
  taken.insert(name);
  if (!all.hasMember(name)) return;
  XmlRpc::XmlRpcValue& item = all[name];
  using Type = XmlRpc::XmlRpcValue::Type;
  const Type type = item.getType();
  if constexpr (std::is_same_v<T, std::string>) {
    if (type != Type::TypeString) throw InvalidArgument(std::string(kWhere) + ": ~" + name + " must be a string");
    value = std::string(item);
  } else if constexpr (std::is_same_v<T, bool>) {
    if (type != Type::TypeBoolean) throw InvalidArgument(std::string(kWhere) + ": ~" + name + " must be true or false");
    value = bool(item);
  } else if constexpr (std::is_same_v<T, int>) {
    if (type != Type::TypeInt) throw InvalidArgument(std::string(kWhere) + ": ~" + name + " must be a whole number");
    value = int(item);
  } else {
    if (type == Type::TypeInt) {
      value = int(item);
    } else if (type == Type::TypeDouble) {
      value = double(item);
    } else {
      throw InvalidArgument(std::string(kWhere) + ": ~" + name + " must be a number");
    }
  }
}

void read_library_params(XmlRpc::XmlRpcValue& all, std::set<std::string>& taken, LibraryParams& params) {
  // ~robot: a preset name, or a mapping with an optional preset and overrides of the robot section.
  std::string preset = "cosero";
  XmlRpc::XmlRpcValue* robot_overrides = nullptr;
  std::set<std::string> robot_taken;
  taken.insert("robot");
  if (all.hasMember("robot")) {
    XmlRpc::XmlRpcValue& robot = all["robot"];
    if (robot.getType() == XmlRpc::XmlRpcValue::TypeString) {
      preset = std::string(robot);
    } else if (robot.getType() == XmlRpc::XmlRpcValue::TypeStruct) {
      take(robot, "preset", preset, robot_taken);
      robot_overrides = &robot;
    } else {
      throw InvalidArgument(std::string(kWhere) + ": ~robot must be a preset name or a mapping {preset: NAME, ...}");
    }
  }
  params.robot = grasping::RobotParams::preset(preset);
  io::load_params_text(
      to_json(all, taken).dump(), false, [&params](ParamVisitor& v) { params.visit(v); }, kWhere);
  if (robot_overrides)
    io::load_params_text(
        to_json(*robot_overrides, robot_taken).dump(), false, [&params](ParamVisitor& v) { params.robot.visit(v); },
        std::string(kWhere) + " ~robot");
  params.validate();
}

}  // namespace

void LibraryParams::visit(ParamVisitor& v) {
  pipeline.visit(v);
  v.section("tracker", "multi-object tracker", [this](ParamVisitor& s) { tracker.visit(s); });
  v.section("grasping", "grasp planner", [this](ParamVisitor& s) { grasping.visit(s); });
}

void LibraryParams::validate() const {
  pipeline.validate();
  tracker.validate();
  robot.validate();
  grasping.validate();
}

void read_node_params(const ros::NodeHandle& private_node, NodeOptions& options, LibraryParams& params) {
  XmlRpc::XmlRpcValue all;
  if (!private_node.getParam("", all) || all.getType() != XmlRpc::XmlRpcValue::TypeStruct) {
    all = XmlRpc::XmlRpcValue();
    all["robot"] = "cosero";  // nothing set: every default (and `all` a mapping)
  }
  std::set<std::string> taken;
  take(all, "input", options.input, taken);
  take(all, "base_frame", options.base_frame, taken);
  take(all, "odom_frame", options.odom_frame, taken);
  take(all, "plan_every_frame", options.plan_every_frame, taken);
  take(all, "tf_timeout_s", options.tf_timeout_s, taken);
  take(all, "queue_size", options.queue_size, taken);
  if (options.input != "depth" && options.input != "cloud")
    throw InvalidArgument(std::string(kWhere) + ": ~input = '" + options.input + "' must be depth or cloud");
  if (options.base_frame.empty()) throw InvalidArgument(std::string(kWhere) + ": ~base_frame must not be empty");
  check::in_range("~tf_timeout_s", options.tf_timeout_s, 0.0, 10.0);
  check::in_range("~queue_size", options.queue_size, 1, 1000);
  read_library_params(all, taken, params);
}

std::string default_params_yaml() {
  LibraryParams params;
  std::ostringstream out;
  out << "# tablegrasp_node parameters with the library's defaults (generated: tablegrasp_node --print-params).\n"
         "# Load into the node's namespace: rosparam load tablegrasp.yaml /tablegrasp\n"
         "# robot: a preset (cosero, single_arm), or a preset with overrides of its fields, e.g.\n"
         "#   robot: {preset: single_arm, arm: {max_reach_m: 0.8}}  (tablegrasp params lists the robot's fields)\n"
         "robot: cosero\n";
  out << io::params_to_yaml([&params](ParamVisitor& v) { params.visit(v); });
  return out.str();
}

}  // namespace tablegrasp::ros_bridge
