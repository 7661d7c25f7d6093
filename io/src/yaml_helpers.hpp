#pragma once
// Helpers for the readers (private to flatnav_io, which alone sees yaml-cpp): reading YAML input
// strictly: every failure becomes an InputError that names the source and the offending key.

#include <yaml-cpp/yaml.h>

#include <initializer_list>
#include <optional>
#include <string>
#include <string_view>

#include "flatnav/io/input_error.hpp"
#include "flatnav/io/output_files.hpp"
#include "flatnav/maps/detail/zeroed_array.hpp"

namespace flatnav::io {

/// The largest input file flatnav reads (a 2000 x 2000 map is 4 MB): bounds time and memory.
inline constexpr unsigned long long kMaxInputBytes = 128ull << 20;

/// The whole file as text; InputError when missing, unreadable, not a regular file (a directory, a
/// device, a FIFO), larger than kMaxInputBytes, or empty.
std::string read_text_file(const std::string& path);

/// A file's bytes, read whole into fresh huge pages (a map's image is megabytes: a page fault per
/// 2 MiB, not per 4 KiB, and no zeroing before the read).
struct FileBytes {
  detail::ZeroedArray<char> buffer;
  std::size_t size = 0;  ///< of the file as read (it may have shrunk since it was measured)
  [[nodiscard]] std::string_view view() const { return {buffer.data(), size}; }
};

/// The whole file, with read_text_file's checks.
FileBytes read_binary_file(const std::string& path);

/// Parses YAML text into a map node; InputError on a syntax error or a non-map document.
YAML::Node parse_yaml_map(const std::string& text, const std::string& source);

/// InputError if the map has a key outside `allowed`.
void reject_unknown_keys(const YAML::Node& map, std::initializer_list<const char*> allowed, const std::string& source,
                         const std::string& where);

/// A finite number at node; InputError naming `what` otherwise.
double to_finite_number(const YAML::Node& node, const std::string& source, const std::string& what);

/// An optional finite number: absent (or ~) is nullopt.
std::optional<double> optional_number(const YAML::Node& map, const char* key, const std::string& source,
                                      const std::string& where);

/// Runs a reader body, turning any yaml-cpp exception that escapes it (e.g. InvalidNode from a
/// missing key) into an InputError naming `source`: readers throw nothing else.
template <typename Body>
auto guard_yaml(const std::string& source, Body&& body) -> decltype(body()) {
  try {
    return body();
  } catch (const YAML::Exception& e) {
    throw InputError(source, "malformed YAML (" + e.msg + ")");
  }
}

}  // namespace flatnav::io
