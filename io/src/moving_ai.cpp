#include <algorithm>
#include <cmath>
#include <sstream>

#include "flatnav/io/map_readers.hpp"
#include "yaml_helpers.hpp"

namespace flatnav {

OccupancyGrid read_moving_ai(const std::string& path, double resolution_m) {
  return parse_moving_ai(io::read_text_file(path), path, resolution_m);
}

OccupancyGrid parse_moving_ai(const std::string& text, const std::string& path, double resolution_m) {
  if (!(resolution_m > 0.0) || !std::isfinite(resolution_m)) throw InputError(path, "resolution must be positive");
  std::istringstream in(text);
  std::string key, type;
  int height = -1, width = -1;
  if (!(in >> key >> type) || key != "type") throw InputError(path, "not a Moving AI map (expected 'type octile')");
  if (type != "octile")
    throw InputError(path, "Moving AI map type '" + type + "' is not supported (only 'type octile')");
  for (int i = 0; i < 2; ++i) {
    int value = 0;
    if (!(in >> key >> value) || (key != "height" && key != "width") || value <= 0 || value > 100000) {
      throw InputError(path, "expected positive 'height' and 'width' lines");
    }
    (key == "height" ? height : width) = value;
  }
  if (height < 0 || width < 0) throw InputError(path, "expected both 'height' and 'width'");
  if (!(in >> key) || key != "map") throw InputError(path, "expected the 'map' line");
  if (const std::string why = grid_size_problem(width, height); !why.empty())
    throw InputError(path, "the map is too large: " + why);
  // Checked before allocating: a header may claim more cells than the file holds.
  const auto rest =
      static_cast<std::size_t>(text.size() - std::min<std::size_t>(text.size(), static_cast<std::size_t>(in.tellg())));
  if (rest < std::size_t(width) * std::size_t(height)) {
    throw InputError(path, "the map claims " + std::to_string(width) + " x " + std::to_string(height) +
                               " cells but the file is shorter");
  }
  OccupancyGrid grid;
  grid.width = width;
  grid.height = height;
  grid.resolution_m = resolution_m;
  grid.cells.resize(std::size_t(width) * height);
  std::string row;
  for (int r = 0; r < height; ++r) {
    if (!(in >> row) || static_cast<int>(row.size()) != width) {
      throw InputError(path, "map row " + std::to_string(r + 1) + " is missing or not " + std::to_string(width) +
                                 " characters wide");
    }
    for (int ix = 0; ix < width; ++ix) {
      const char c = row[ix];
      grid.at(ix, height - 1 - r) = (c == '.' || c == 'G' || c == 'S') ? Cell::kFree : Cell::kOccupied;
    }
  }
  return grid;
}

}  // namespace flatnav
