#pragma once
// Writing a grid as a ROS map_server map: the YAML and its PGM image beside it, so that any map
// flatnav reads (Moving AI, OctoMap, a generated room) can be given to map_server, RViz or `flatnav
// run`. The image is P5, row 0 at the top, trinary: 254 free, 0 occupied, 205 unknown (map_saver's
// values), read back by read_map_server to the same cells.

#include <string>

#include "flatnav/io/output_files.hpp"
#include "flatnav/maps/occupancy_grid.hpp"

namespace flatnav {

/// The map_server YAML text for an image file name (relative to the YAML) and a grid.
[[nodiscard]] std::string map_server_yaml(const OccupancyGrid& grid, const std::string& image_name);
/// The grid's trinary PGM (P5) bytes.
[[nodiscard]] std::string map_server_pgm(const OccupancyGrid& grid);
/// The PGM's path for a YAML path: the same name with .pgm.
[[nodiscard]] std::string map_server_image_path(const std::string& yaml_path);
/// Writes YAML and PGM together (both or neither; InputError on failure).
void write_map_server(const std::string& yaml_path, const OccupancyGrid& grid);
/// The same two files added to a set that a command writes together.
void add_map_server(io::OutputSet& files, const std::string& yaml_path, const OccupancyGrid& grid);

}  // namespace flatnav
