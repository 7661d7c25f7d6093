#pragma once
// A one-line JSON object writer for command results on stdout.

#include <string>
#include <vector>

namespace flatnav::io {

class JsonLine {
 public:
  JsonLine& add(const std::string& key, double value);
  JsonLine& add(const std::string& key, long value);
  JsonLine& add(const std::string& key, bool value);
  JsonLine& add(const std::string& key, const std::string& value);
  JsonLine& add_array(const std::string& key, const std::vector<double>& values);
  /// A nested object (another JsonLine) under `key`.
  JsonLine& add_object(const std::string& key, const JsonLine& object);
  /// An array of objects under `key`.
  JsonLine& add_objects(const std::string& key, const std::vector<JsonLine>& objects);
  JsonLine& add_strings(const std::string& key, const std::vector<std::string>& values);
  [[nodiscard]] std::string str() const { return "{" + body_ + "}"; }

 private:
  void key(const std::string& name);
  std::string body_;
};

}  // namespace flatnav::io
