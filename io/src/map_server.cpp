#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <string_view>

#include "flatnav/io/map_readers.hpp"
#include "yaml_helpers.hpp"

namespace flatnav {
namespace {

/// Next whitespace-separated token of a PGM header, skipping # comments.
std::string_view header_token(std::string_view bytes, std::size_t& pos, const std::string& source) {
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

int header_number(std::string_view bytes, std::size_t& pos, const std::string& source, const char* what) {
  const std::string_view token = header_token(bytes, pos, source);
  int value = 0;
  const auto [end, error] = std::from_chars(token.data(), token.data() + token.size(), value);
  if (token.size() > 9 || error != std::errc() || end != token.data() + token.size() || token[0] == '-') {
    throw InputError(source,
                     std::string("PGM ") + what + " is not a positive whole number: '" + std::string(token) + "'");
  }
  return value;
}

/// A PGM's header, checked: the size and maxval, and where the pixels begin.
struct PgmHeader {
  int width = 0, height = 0, maxval = 255;
  bool binary = true;
  std::size_t pixels_at = 0;  ///< the first pixel byte (P5) or the text after the header (P2)
};

PgmHeader parse_pgm_header(std::string_view bytes, const std::string& source) {
  if (bytes.size() < 2 || bytes[0] != 'P' || (bytes[1] != '5' && bytes[1] != '2')) {
    throw InputError(source, "not a PGM image (expected P5 or P2)");
  }
  PgmHeader h;
  h.binary = bytes[1] == '5';
  std::size_t pos = 2;
  h.width = header_number(bytes, pos, source, "width");
  h.height = header_number(bytes, pos, source, "height");
  h.maxval = header_number(bytes, pos, source, "maxval");
  if (h.width <= 0 || h.height <= 0) throw InputError(source, "PGM width and height must be positive");
  if (h.maxval < 1 || h.maxval > 255) throw InputError(source, "PGM maxval must be 1..255 (8-bit images only)");
  const std::size_t count = std::size_t(h.width) * h.height;
  if (const std::string why = grid_size_problem(h.width, h.height); !why.empty())
    throw InputError(source, "the PGM image is too large: " + why);
  // Every pixel takes at least one byte: a header promising more than the file holds is truncated
  // (checked before allocating, so a tiny file cannot ask for gigabytes).
  if (bytes.size() < pos + 1 + count) throw InputError(source, "truncated PGM: fewer pixels than width x height");
  h.pixels_at = h.binary ? pos + 1 : pos;  // exactly one whitespace byte ends a binary header
  return h;
}

/// A binary PGM's pixels where they lie in the file, checked against maxval.
const std::uint8_t* binary_pixels(std::string_view bytes, const PgmHeader& h, const std::string& source) {
  const auto* pixels = reinterpret_cast<const std::uint8_t*>(bytes.data() + h.pixels_at);
  if (*std::max_element(pixels, pixels + std::size_t(h.width) * h.height) > h.maxval)
    throw InputError(source, "PGM pixel above maxval");
  return pixels;
}

std::vector<std::uint8_t> text_pixels(std::string_view bytes, const PgmHeader& h, const std::string& source) {
  std::vector<std::uint8_t> pixels(std::size_t(h.width) * h.height);
  std::size_t pos = h.pixels_at;
  for (std::uint8_t& pixel : pixels) {
    const int value = header_number(bytes, pos, source, "pixel");
    if (value > h.maxval) throw InputError(source, "PGM pixel above maxval");
    pixel = static_cast<std::uint8_t>(value);
  }
  return pixels;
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

PgmImage parse_pgm(std::string_view bytes, const std::string& source) {
  const PgmHeader h = parse_pgm_header(bytes, source);
  PgmImage image{h.width, h.height, h.maxval, {}};
  if (h.binary) {
    const std::uint8_t* pixels = binary_pixels(bytes, h, source);
    image.pixels.assign(pixels, pixels + std::size_t(h.width) * h.height);
  } else {
    image.pixels = text_pixels(bytes, h, source);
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
  const std::string image_source = image_path.string();
  const io::FileBytes file = io::read_binary_file(image_source);
  const PgmHeader h = parse_pgm_header(file.view(), image_source);
  std::vector<std::uint8_t> text;  // a P2 image's pixels; a P5 image's are classified where they lie
  const std::uint8_t* pixels = h.binary ? binary_pixels(file.view(), h, image_source)
                                        : (text = text_pixels(file.view(), h, image_source)).data();
  OccupancyGrid grid;
  grid.width = h.width;
  grid.height = h.height;
  grid.resolution_m = spec.resolution_m;
  grid.origin_x_m = spec.origin_x_m;
  grid.origin_y_m = spec.origin_y_m;
  std::array<Cell, 256> cell_of{};  // every pixel value's cell, classified once
  for (int value = 0; value <= h.maxval; ++value)
    cell_of[value] = classify(value, h.maxval, spec.negate, spec.occupied_thresh, spec.free_thresh, mode);
  grid.cells.resize(std::size_t(h.width) * h.height);
  for (int row = 0; row < h.height; ++row) {  // image rows are top-down, grid rows bottom-up
    const std::uint8_t* pixel = pixels + std::size_t(row) * h.width;
    Cell* cell = &grid.at(0, h.height - 1 - row);
    for (int ix = 0; ix < h.width; ++ix) cell[ix] = cell_of[pixel[ix]];
  }
  return grid;
}

}  // namespace flatnav
