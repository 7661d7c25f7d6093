#pragma once
// `flatnav map`: load a map (or generate a room), report its cells and clearance, optionally draw it
// and write it as a map_server map.

#include <iosfwd>
#include <optional>
#include <string>

#include "flatnav/maps/occupancy_grid.hpp"

namespace flatnav::apps {

struct MapOptions {
  std::string map_path;
  std::optional<unsigned> generated_room;  ///< Instead of --map: generated_room(seed), as the campaign makes it.
  std::string out_path;                    ///< Empty: none; else the map as map_server YAML + PGM (same name).
  std::string robot_path;
  std::string svg_path;
  std::string height_band;             ///< "ZMIN,ZMAX" for OctoMap files; empty: the robot's height.
  std::optional<double> resolution_m;  ///< For Moving AI maps (default 1 m).
  bool unknown_is_free = false;
  bool cache = false;      ///< Write the prepared map beside the map file (io::map_cache_path).
  double margin_m = 0.05;  ///< With cache: the plan margin the cache is for (flatnav plan's --margin).
};

int run_map(const MapOptions& options, std::ostream& out, std::ostream& err);

}  // namespace flatnav::apps
