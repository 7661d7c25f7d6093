#pragma once
// Map readers, at the edge: every failure is an InputError naming the file and
// the problem.
//  - ROS map_server YAML + PGM (P5 or P2, maxval 1..255): `image` relative to
//    the YAML, `resolution`, `origin` [x, y, yaw] of the lower-left pixel (yaw
//    must be 0), `negate`, `occupied_thresh`, `free_thresh`, `mode`
//    trinary/scale/raw, interpreted as map_server does: p = (255 - v)/255
//    (v/255 with negate); p > occupied_thresh occupied, p < free_thresh free,
//    else unknown in trinary mode; in scale mode the in-between cells count as
//    occupied when p >= 0.5; raw mode takes v as the occupancy (0 free,
//    255 unknown, >= 50 occupied).
//  - Moving AI .map ("type octile", height, width, map): '.', 'G', 'S' free,
//    anything else occupied; file row 0 is the top.
//  - OctoMap .bt / .ot, projected onto the x-y plane over a height band:
//    a cell is occupied if any occupied leaf in the band covers it, free if only
//    free leaves do, unknown otherwise.

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "flatnav/maps/occupancy_grid.hpp"
#include "flatnav/primitives/robot_model.hpp"

namespace flatnav {

[[nodiscard]] OccupancyGrid read_map_server(const std::string& yaml_path);

/// The map_server YAML alone, validated (the image is not read).
struct MapServerSpec {
  std::string image;  ///< As written: relative to the YAML's folder.
  double resolution_m = 0.0;
  double origin_x_m = 0.0;
  double origin_y_m = 0.0;
  bool negate = false;
  double occupied_thresh = 0.65;
  double free_thresh = 0.196;
  std::string mode = "trinary";
};
[[nodiscard]] MapServerSpec parse_map_server_yaml(const std::string& text, const std::string& source);
[[nodiscard]] OccupancyGrid read_moving_ai(const std::string& path, double resolution_m = 1.0);
[[nodiscard]] OccupancyGrid read_octomap(const std::string& path, double z_min_m, double z_max_m);
/// The readers above on bytes already in memory (`source` names them in errors).
[[nodiscard]] OccupancyGrid parse_moving_ai(const std::string& text, const std::string& source,
                                            double resolution_m = 1.0);
[[nodiscard]] OccupancyGrid parse_octomap(const std::string& bytes, const std::string& source, double z_min_m,
                                          double z_max_m);

/// Parses PGM text (P5 or P2). `source` names it in errors. Rows top-down as stored.
struct PgmImage {
  int width = 0;
  int height = 0;
  int maxval = 255;
  std::vector<std::uint8_t> pixels;  ///< Row by row from the top; each at most maxval.
};
[[nodiscard]] PgmImage parse_pgm(std::string_view bytes, const std::string& source);

struct MapLoadOptions {
  double moving_ai_resolution_m = 1.0;
  std::optional<double> z_min_m;  ///< OctoMap height band; default from just above the floor ...
  std::optional<double> z_max_m;  ///< ... to the top of the robot.
};

/// The files a map consists of: the map file, and for a map_server YAML its image too (so that an
/// output is never written over either).
[[nodiscard]] std::vector<std::string> map_files(const std::string& path);

/// Reads any supported map by its extension (.yaml, .map, .bt, .ot).
[[nodiscard]] OccupancyGrid load_map(const std::string& path, const RobotModel& robot, const MapLoadOptions& options);

/// Height above z = 0 below which OctoMap voxels count as floor, m.
inline constexpr double kFloorClearance_m = 0.1;

}  // namespace flatnav
