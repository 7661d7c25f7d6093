#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <cstring>
#include <filesystem>

#include "flatnav/io/map_readers.hpp"
#include "yaml_helpers.hpp"

namespace flatnav {
namespace {

/// Next whitespace-separated token of a PGM header, skipping # comments.
std::string header_token(const std::string& bytes, std::size_t& pos, const std::string& source) {
  while (pos < bytes.size()) {
    if (std::isspace(static_cast<unsigned char>(bytes[pos]))) {
      ++pos;
    } else if (bytes[pos] == '#') {
      while (pos < bytes.size() && bytes[pos] != '\n') ++pos;
    } else {
      break;
    }
  }
  const std::size_t start = pos;
  while (pos < bytes.size() && !std::isspace(static_cast<unsigned char>(bytes[pos]))) ++pos;
  if (start == pos) throw InputError(source, "truncated PGM header");
  return bytes.substr(start, pos - start);
}

int header_number(const std::string& bytes, std::size_t& pos, const std::string& source, const char* what) {
  const std::string token = header_token(bytes, pos, source);
  if (token.size() > 9 || token.find_first_not_of("0123456789") != std::string::npos) {
    throw InputError(source, std::string("PGM ") + what + " is not a positive whole number: '" + token + "'");
  }
  return std::stoi(token);
}

enum class Mode { kTrinary, kScale, kRaw };

Cell classify(int value, int maxval, bool negate, double occupied, double free, Mode mode) {
  const int v = maxval == 255 ? value : static_cast<int>(std::lround(255.0 * value / maxval));
  const int shade = negate ? 255 - v : v;
  // As map_server: negate applies before every mode, raw included (the raw value is the negated shade).
  if (mode == Mode::kRaw) return shade == 255 ? Cell::kUnknown : shade >= 50 ? Cell::kOccupied : Cell::kFree;
  const double p = (255.0 - shade) / 255.0;
  if (p > occupied) return Cell::kOccupied;
  if (p < free) return Cell::kFree;
  if (mode == Mode::kTrinary) return Cell::kUnknown;
  return p >= 0.5 ? Cell::kOccupied : Cell::kFree;
}

double threshold(const YAML::Node& root, const char* key, double fallback, const std::string& source) {
  const auto value = io::optional_number(root, key, source, "");
  if (!value) return fallback;
  if (*value < 0.0 || *value > 1.0) throw InputError(source, std::string(key) + " must be within [0, 1]");
  return *value;
}

}  // namespace

PgmImage parse_pgm(const std::string& bytes, const std::string& source) {
  if (bytes.size() < 2 || bytes[0] != 'P' || (bytes[1] != '5' && bytes[1] != '2')) {
    throw InputError(source, "not a PGM image (expected P5 or P2)");
  }
  const bool binary = bytes[1] == '5';
  std::size_t pos = 2;
  PgmImage image;
  image.width = header_number(bytes, pos, source, "width");
  image.height = header_number(bytes, pos, source, "height");
  image.maxval = header_number(bytes, pos, source, "maxval");
  if (image.width <= 0 || image.height <= 0) throw InputError(source, "PGM width and height must be positive");
  if (image.maxval < 1 || image.maxval > 255) throw InputError(source, "PGM maxval must be 1..255 (8-bit images only)");
  const std::size_t count = std::size_t(image.width) * image.height;
  if (const std::string why = grid_size_problem(image.width, image.height); !why.empty())
    throw InputError(source, "the PGM image is too large: " + why);
  // Every pixel takes at least one byte: a header promising more than the file holds is truncated
  // (checked before allocating, so a tiny file cannot ask for gigabytes).
  if (bytes.size() < pos + 1 + count) throw InputError(source, "truncated PGM: fewer pixels than width x height");
  image.pixels.resize(count);
  if (binary) {
    ++pos;  // exactly one whitespace byte ends the header
    std::memcpy(image.pixels.data(), bytes.data() + pos, count);
    if (*std::max_element(image.pixels.begin(), image.pixels.end()) > image.maxval)
      throw InputError(source, "PGM pixel above maxval");
  } else {
    for (std::size_t i = 0; i < count; ++i) {
      const int value = header_number(bytes, pos, source, "pixel");
      if (value > image.maxval) throw InputError(source, "PGM pixel above maxval");
      image.pixels[i] = static_cast<std::uint8_t>(value);
    }
  }
  return image;
}

MapServerSpec parse_map_server_yaml(const std::string& text, const std::string& yaml_path) {
  return io::guard_yaml(yaml_path, [&] {
    const YAML::Node root = io::parse_yaml_map(text, yaml_path);
    io::reject_unknown_keys(root, {"image", "resolution", "origin", "negate", "occupied_thresh", "free_thresh", "mode"},
                            yaml_path, "");
    const YAML::Node image_node = root["image"];
    if (!image_node.IsDefined() || !image_node.IsScalar()) throw InputError(yaml_path, "image is missing");
    const auto resolution = io::optional_number(root, "resolution", yaml_path, "");
    if (!resolution) throw InputError(yaml_path, "resolution is missing");
    if (*resolution <= 0.0) throw InputError(yaml_path, "resolution must be positive");
    const YAML::Node origin = root["origin"];
    double origin_xy[2] = {0.0, 0.0};
    if (origin.IsDefined()) {
      if (!origin.IsSequence() || origin.size() != 3)
        throw InputError(yaml_path, "origin must be [x, y, yaw] (three numbers)");
      for (int i = 0; i < 2; ++i) origin_xy[i] = io::to_finite_number(origin[i], yaml_path, "origin");
      if (io::to_finite_number(origin[2], yaml_path, "origin yaw") != 0.0) {
        throw InputError(yaml_path, "rotated maps (origin yaw != 0) are not supported");
      }
    }
    const double occupied = threshold(root, "occupied_thresh", 0.65, yaml_path);
    const double free = threshold(root, "free_thresh", 0.196, yaml_path);
    if (free > occupied) throw InputError(yaml_path, "free_thresh must not exceed occupied_thresh");
    const auto negate_number = io::optional_number(root, "negate", yaml_path, "");
    if (negate_number && *negate_number != 0.0 && *negate_number != 1.0)
      throw InputError(yaml_path, "negate must be 0 or 1");
    const bool negate = negate_number.value_or(0.0) != 0.0;
    MapServerSpec spec{image_node.Scalar(), *resolution, origin_xy[0], origin_xy[1], negate, occupied, free, "trinary"};
    if (const YAML::Node m = root["mode"]; m.IsDefined()) {
      spec.mode = m.IsScalar() ? m.Scalar() : "";
      if (spec.mode != "trinary" && spec.mode != "scale" && spec.mode != "raw") {
        throw InputError(yaml_path, "mode must be trinary, scale or raw");
      }
    }
    return spec;
  });
}

std::vector<std::string> map_files(const std::string& path) {
  std::vector<std::string> files{path};
  const std::string extension = std::filesystem::path(path).extension().string();
  if (extension != ".yaml" && extension != ".yml") return files;
  try {  // a YAML that does not parse is reported when the map is read; its image is then unknown
    const MapServerSpec spec = parse_map_server_yaml(io::read_text_file(path), path);
    files.push_back((std::filesystem::path(path).parent_path() / spec.image).string());
  } catch (const InputError&) {
  }
  return files;
}

OccupancyGrid read_map_server(const std::string& yaml_path) {
  const MapServerSpec spec = parse_map_server_yaml(io::read_text_file(yaml_path), yaml_path);
  const Mode mode = spec.mode == "scale" ? Mode::kScale : spec.mode == "raw" ? Mode::kRaw : Mode::kTrinary;

  const std::filesystem::path image_path =
      std::filesystem::path(yaml_path).parent_path() / std::filesystem::path(spec.image);
  const PgmImage image = parse_pgm(io::read_text_file(image_path.string()), image_path.string());
  OccupancyGrid grid;
  grid.width = image.width;
  grid.height = image.height;
  grid.resolution_m = spec.resolution_m;
  grid.origin_x_m = spec.origin_x_m;
  grid.origin_y_m = spec.origin_y_m;
  std::array<Cell, 256> cell_of{};  // every pixel value's cell, classified once
  for (int value = 0; value <= image.maxval; ++value)
    cell_of[value] = classify(value, image.maxval, spec.negate, spec.occupied_thresh, spec.free_thresh, mode);
  grid.cells.resize(image.pixels.size());
  for (int row = 0; row < image.height; ++row) {  // image rows are top-down, grid rows bottom-up
    const unsigned char* pixel = image.pixels.data() + std::size_t(row) * image.width;
    Cell* cell = &grid.at(0, image.height - 1 - row);
    for (int ix = 0; ix < image.width; ++ix) cell[ix] = cell_of[pixel[ix]];
  }
  return grid;
}

}  // namespace flatnav
