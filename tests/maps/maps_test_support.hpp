#pragma once
// Helpers for the maps tests: temporary files, small grids, the real maps.

#include <filesystem>
#include <fstream>
#include <string>

#include "../test_support.hpp"
#include "flatnav/maps/occupancy_grid.hpp"

namespace flatnav::test {

inline std::filesystem::path maps_tmp() {
  static const std::filesystem::path dir = [] {
    auto d = std::filesystem::temp_directory_path() / ("flatnav_maps_" + std::to_string(::getpid()));
    std::filesystem::create_directories(d);
    return d;
  }();
  return dir;
}

inline std::filesystem::path write_file(const std::string& name, const std::string& bytes) {
  const auto p = maps_tmp() / name;
  std::ofstream(p, std::ios::binary) << bytes;
  return p;
}

/// A free grid with the given cells blocked.
inline OccupancyGrid free_grid(int w, int h, double res) {
  OccupancyGrid g;
  g.width = w;
  g.height = h;
  g.resolution_m = res;
  g.cells.assign(std::size_t(w) * h, Cell::kFree);
  return g;
}

}  // namespace flatnav::test
