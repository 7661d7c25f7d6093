#include "flatnav/io/json_line.hpp"

#include <cmath>
#include <cstdio>

namespace flatnav::io {
namespace {

std::string number(double value) {
  if (!std::isfinite(value)) return "null";  // JSON has no NaN or infinity
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.12g", value);
  return buffer;
}

std::string quoted(const std::string& text) {
  std::string out = "\"";
  for (char c : text) {
    if (c == '"' || c == '\\') out += '\\';
    if (static_cast<unsigned char>(c) < 0x20) {
      out += ' ';
      continue;
    }
    out += c;
  }
  return out + "\"";
}

}  // namespace

void JsonLine::key(const std::string& name) {
  if (!body_.empty()) body_ += ", ";
  body_ += quoted(name) + ": ";
}

JsonLine& JsonLine::add(const std::string& name, double value) {
  key(name);
  body_ += number(value);
  return *this;
}

JsonLine& JsonLine::add(const std::string& name, long value) {
  key(name);
  body_ += std::to_string(value);
  return *this;
}

JsonLine& JsonLine::add(const std::string& name, bool value) {
  key(name);
  body_ += value ? "true" : "false";
  return *this;
}

JsonLine& JsonLine::add(const std::string& name, const std::string& value) {
  key(name);
  body_ += quoted(value);
  return *this;
}

JsonLine& JsonLine::add_array(const std::string& name, const std::vector<double>& values) {
  key(name);
  body_ += "[";
  for (std::size_t i = 0; i < values.size(); ++i) body_ += (i ? ", " : "") + number(values[i]);
  body_ += "]";
  return *this;
}

JsonLine& JsonLine::add_object(const std::string& name, const JsonLine& object) {
  key(name);
  body_ += object.str();
  return *this;
}

JsonLine& JsonLine::add_objects(const std::string& name, const std::vector<JsonLine>& objects) {
  key(name);
  body_ += "[";
  for (std::size_t i = 0; i < objects.size(); ++i) body_ += (i ? ", " : "") + objects[i].str();
  body_ += "]";
  return *this;
}

JsonLine& JsonLine::add_strings(const std::string& name, const std::vector<std::string>& values) {
  key(name);
  body_ += "[";
  for (std::size_t i = 0; i < values.size(); ++i) body_ += (i ? ", " : "") + quoted(values[i]);
  body_ += "]";
  return *this;
}

}  // namespace flatnav::io
