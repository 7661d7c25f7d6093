#include "flatnav/io/map_writer.hpp"

#include <filesystem>

#include "flatnav/io/map_readers.hpp"
#include "flatnav/io/output_files.hpp"

namespace flatnav {

std::string map_server_yaml(const OccupancyGrid& grid, const std::string& image_name) {
  std::string quoted = "'";  // a YAML single-quoted scalar: any name reads back (' doubled)
  for (char c : image_name) quoted += c == '\'' ? std::string("''") : std::string(1, c);
  quoted += "'";
  const MapServerSpec defaults;  // the thresholds the reader assumes, written out for other readers
  return "image: " + quoted + "\nresolution: " + io::format_number(grid.resolution_m) + "\norigin: [" +
         io::format_number(grid.origin_x_m) + ", " + io::format_number(grid.origin_y_m) +
         ", 0.0]\nnegate: 0\noccupied_thresh: " + io::format_number(defaults.occupied_thresh) +
         "\nfree_thresh: " + io::format_number(defaults.free_thresh) + "\nmode: " + defaults.mode + "\n";
}

std::string map_server_pgm(const OccupancyGrid& grid) {
  std::string bytes = "P5\n" + std::to_string(grid.width) + " " + std::to_string(grid.height) + "\n255\n";
  bytes.reserve(bytes.size() + grid.cells.size());
  for (int row = 0; row < grid.height; ++row) {
    const int iy = grid.height - 1 - row;  // the image's top row is the grid's last
    for (int ix = 0; ix < grid.width; ++ix) {
      const Cell c = grid.at(ix, iy);
      bytes += static_cast<char>(c == Cell::kFree ? 254 : c == Cell::kOccupied ? 0 : 205);
    }
  }
  return bytes;
}

std::string map_server_image_path(const std::string& yaml_path) {
  return std::filesystem::path(yaml_path).replace_extension(".pgm").string();
}

void add_map_server(io::OutputSet& files, const std::string& yaml_path, const OccupancyGrid& grid) {
  const std::string image = map_server_image_path(yaml_path);
  files.add_text(yaml_path, map_server_yaml(grid, std::filesystem::path(image).filename().string()));
  files.add_text(image, map_server_pgm(grid));
}

void write_map_server(const std::string& yaml_path, const OccupancyGrid& grid) {
  io::OutputSet files;
  add_map_server(files, yaml_path, grid);
  files.commit();
}

}  // namespace flatnav
