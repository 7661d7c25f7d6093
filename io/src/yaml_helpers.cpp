#include "yaml_helpers.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <vector>

namespace flatnav::io {

namespace {

/// The size of a regular file within kMaxInputBytes; InputError otherwise.
std::size_t checked_input_size(const std::string& path) {
  std::error_code ec;
  const std::filesystem::file_status status = std::filesystem::status(path, ec);
  if (!std::filesystem::exists(status)) throw InputError(path, "no such file");
  if (std::filesystem::is_directory(status)) throw InputError(path, "is a directory, not a file");
  // A device or FIFO could stream forever (/dev/zero): inputs are regular files of a bounded size.
  if (!std::filesystem::is_regular_file(status)) throw InputError(path, "is not a regular file (a device or FIFO?)");
  const auto size = std::filesystem::file_size(path, ec);
  if (ec) throw InputError(path, "cannot be read");
  if (size > kMaxInputBytes) {
    throw InputError(path, "is " + std::to_string(size >> 20) + " MiB; inputs are limited to " +
                               std::to_string(kMaxInputBytes >> 20) + " MiB");
  }
  return static_cast<std::size_t>(size);
}

/// Reads up to `size` bytes of the file into `out`; the count read.
std::size_t read_into(const std::string& path, char* out, std::size_t size) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, "cannot be read");
  in.read(out, static_cast<std::streamsize>(size));  // in one piece: a map's image is megabytes
  if (in.bad()) throw InputError(path, "read error");
  return static_cast<std::size_t>(in.gcount());  // less for a file that shrank since it was measured
}

void require_not_empty(std::string_view text, const std::string& path) {
  if (text.find_first_not_of(" \t\r\n") == std::string_view::npos) throw InputError(path, "file is empty");
}

}  // namespace

std::string read_text_file(const std::string& path) {
  std::string text(checked_input_size(path), '\0');
  text.resize(read_into(path, text.data(), text.size()));
  require_not_empty(text, path);
  return text;
}

FileBytes read_binary_file(const std::string& path) {
  const std::size_t size = checked_input_size(path);
  FileBytes bytes{detail::ZeroedArray<char>(size, detail::Pages::kHuge), 0};
  bytes.size = read_into(path, bytes.buffer.data(), size);
  require_not_empty(bytes.view(), path);
  return bytes;
}

namespace {

/// yaml-cpp keeps both entries of a repeated key (and `map[key]` finds the first): a repeated key
/// anywhere in the document is an error, not a silent choice.
void reject_duplicate_keys(const YAML::Node& node, const std::string& source, int depth = 0) {
  if (depth > 64) throw InputError(source, "YAML nested too deeply");
  if (node.IsMap()) {
    std::vector<std::string> keys;
    for (const auto& entry : node) {
      if (entry.first.IsScalar()) {
        const std::string& key = entry.first.Scalar();
        if (std::find(keys.begin(), keys.end(), key) != keys.end()) {
          throw InputError(
              source, "key '" + key + "' appears twice (line " + std::to_string(entry.first.Mark().line + 1) + ")");
        }
        keys.push_back(key);
      }
      reject_duplicate_keys(entry.second, source, depth + 1);
    }
  } else if (node.IsSequence()) {
    for (const auto& item : node) reject_duplicate_keys(item, source, depth + 1);
  }
}

}  // namespace

YAML::Node parse_yaml_map(const std::string& text, const std::string& source) {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw InputError(source, "malformed YAML at line " + std::to_string(e.mark.line + 1) + ": " + e.msg);
  }
  if (!root.IsMap()) throw InputError(source, "expected a YAML map of keys at the top level");
  reject_duplicate_keys(root, source);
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
  char text[32];
  const auto end = std::to_chars(text, text + sizeof text, value).ptr;  // the shortest text that reads back exactly
  return std::string(text, end);
}

}  // namespace flatnav::io
