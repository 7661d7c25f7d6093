#include "flatnav/primitives/io/yaml_helpers.hpp"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace flatnav::io {

std::string read_text_file(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) throw InputError(path, "no such file");
  if (std::filesystem::is_directory(path, ec)) throw InputError(path, "is a directory, not a file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, "cannot be read");
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) throw InputError(path, "read error");
  if (text.str().find_first_not_of(" \t\r\n") == std::string::npos) throw InputError(path, "file is empty");
  return text.str();
}

YAML::Node parse_yaml_map(const std::string& text, const std::string& source) {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw InputError(source, "malformed YAML at line " + std::to_string(e.mark.line + 1) + ": " + e.msg);
  }
  if (!root.IsMap()) throw InputError(source, "expected a YAML map of keys at the top level");
  return root;
}

void reject_unknown_keys(const YAML::Node& map, std::initializer_list<const char*> allowed, const std::string& source,
                         const std::string& where) {
  for (const auto& entry : map) {
    std::string key;
    try {
      key = entry.first.as<std::string>();
    } catch (const YAML::Exception&) {
      throw InputError(source, where + "has a key that is not a string");
    }
    bool known = false;
    for (const char* name : allowed) known = known || key == name;
    if (!known) throw InputError(source, where + "unknown key '" + key + "'");
  }
}

double to_finite_number(const YAML::Node& node, const std::string& source, const std::string& what) {
  if (!node.IsScalar()) throw InputError(source, what + " must be a number");
  double value = 0.0;
  try {
    value = node.as<double>();
  } catch (const YAML::Exception&) {
    throw InputError(source, what + " must be a number, not '" + node.Scalar() + "'");
  }
  if (!std::isfinite(value)) throw InputError(source, what + " must be finite, not '" + node.Scalar() + "'");
  return value;
}

std::optional<double> optional_number(const YAML::Node& map, const char* key, const std::string& source,
                                      const std::string& where) {
  const YAML::Node node = map[key];
  if (!node.IsDefined() || node.IsNull()) return std::nullopt;
  return to_finite_number(node, source, where + key);
}

std::string format_number(double value) {
  std::ostringstream out;
  out.precision(17);
  out << value;
  return out.str();
}

}  // namespace flatnav::io
