#include "flatnav/io/trajectory_request.hpp"

#include <cmath>

#include "yaml_helpers.hpp"

namespace flatnav {
namespace {

constexpr double kDegToRad = M_PI / 180.0;

/// One [x, y] pair whose components may be ~ (free on that axis).
void read_pair(const YAML::Node& keyframe, const char* key, std::optional<double> KeyframeAxis::*member, Keyframe& out,
               const std::string& source, const std::string& where) {
  const YAML::Node node = keyframe[key];
  if (!node.IsDefined() || node.IsNull()) return;
  const std::string what = where + key;
  if (!node.IsSequence() || node.size() != 2) throw InputError(source, what + " must be a list [x, y]");
  for (int axis = 0; axis < 2; ++axis) {
    const YAML::Node component = node[axis];
    if (component.IsNull()) continue;
    out.axes[axis].*member = io::to_finite_number(component, source, what + (axis == 0 ? "[x]" : "[y]"));
  }
}

Keyframe read_keyframe(const YAML::Node& node, std::size_t index, bool needs_time, const std::string& source) {
  const std::string where = "keyframes[" + std::to_string(index) + "].";
  if (!node.IsMap()) throw InputError(source, where.substr(0, where.size() - 1) + " must be a map of keys");
  io::reject_unknown_keys(node, {"t", "x", "v", "lean", "lean_rate", "lean_accel"}, source, where);
  Keyframe keyframe;
  const auto t = io::optional_number(node, "t", source, where);
  if (!t && needs_time) throw InputError(source, where + "t is missing");
  keyframe.t_s = t.value_or(0.0);
  read_pair(node, "x", &KeyframeAxis::x_m, keyframe, source, where);
  read_pair(node, "v", &KeyframeAxis::v_mps, keyframe, source, where);
  read_pair(node, "lean", &KeyframeAxis::lean_rad, keyframe, source, where);
  read_pair(node, "lean_rate", &KeyframeAxis::lean_rate_radps, keyframe, source, where);
  read_pair(node, "lean_accel", &KeyframeAxis::lean_accel_radps2, keyframe, source, where);
  return keyframe;
}

}  // namespace

TrajectoryRequest parse_trajectory_request(const std::string& text, const std::string& source) {
  return io::guard_yaml(source, [&] {
    const YAML::Node root = io::parse_yaml_map(text, source);
    io::reject_unknown_keys(root, {"lean_limit_deg", "lean_limit_rad", "keyframes", "auto_time", "smoothness_weight"},
                            source, "");
    TrajectoryRequest request;
    const auto deg = io::optional_number(root, "lean_limit_deg", source, "");
    const auto rad = io::optional_number(root, "lean_limit_rad", source, "");
    if (deg && rad) throw InputError(source, "give lean_limit_deg or lean_limit_rad, not both");
    if (deg) request.lean_limit_rad = *deg * kDegToRad;
    if (rad) request.lean_limit_rad = *rad;
    if (request.lean_limit_rad && !(*request.lean_limit_rad > 0.0 && *request.lean_limit_rad < M_PI / 4)) {
      throw InputError(source, "the lean limit must be positive and below 45 degrees");
    }
    if (const YAML::Node auto_time = root["auto_time"]; auto_time.IsDefined()) {
      if (!auto_time.IsScalar() || (auto_time.Scalar() != "true" && auto_time.Scalar() != "false")) {
        throw InputError(source, "auto_time must be true or false");
      }
      request.auto_time = auto_time.Scalar() == "true";
    }
    request.smoothness_weight = io::optional_number(root, "smoothness_weight", source, "");
    if (request.smoothness_weight && *request.smoothness_weight < 0.0) {
      throw InputError(source, "smoothness_weight must not be negative");
    }
    const YAML::Node keyframes = root["keyframes"];
    if (!keyframes.IsDefined() || keyframes.IsNull()) throw InputError(source, "keyframes is missing");
    if (!keyframes.IsSequence()) throw InputError(source, "keyframes must be a list");
    for (std::size_t i = 0; i < keyframes.size(); ++i) {
      if (request.auto_time && i > 0 && keyframes[i].IsMap() && keyframes[i]["t"].IsDefined()) {
        throw InputError(source,
                         "keyframes[" + std::to_string(i) + "].t: with auto_time only the first keyframe has a time");
      }
      request.keyframes.push_back(read_keyframe(keyframes[i], i, i == 0 || !request.auto_time, source));
    }
    if (request.keyframes.size() < 2) throw InputError(source, "at least two keyframes are needed");
    if (request.auto_time) {
      for (std::size_t i = 0; i < request.keyframes.size(); ++i) {
        const auto& axes = request.keyframes[i].axes;
        if (!axes[0].x_m || !axes[1].x_m) {
          throw InputError(source,
                           "auto_time needs x: [x, y] at every keyframe (keyframes[" + std::to_string(i) + "])");
        }
      }
      return request;
    }
    for (std::size_t i = 1; i < request.keyframes.size(); ++i) {
      if (!(request.keyframes[i].t_s > request.keyframes[i - 1].t_s)) {
        throw InputError(source, "keyframe times must increase strictly (keyframes[" + std::to_string(i) + "].t)");
      }
    }
    return request;
  });
}

TrajectoryRequest read_trajectory_request(const std::string& path) {
  return parse_trajectory_request(io::read_text_file(path), path);
}

}  // namespace flatnav
