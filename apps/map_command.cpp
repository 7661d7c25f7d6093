#include "map_command.hpp"

#include <filesystem>
#include "flatnav/io/output_files.hpp"

#include <cmath>
#include <cstdio>
#include <optional>
#include <ostream>
#include <sstream>
#include <vector>

#include "common.hpp"
#include "flatnav/io/input_error.hpp"
#include "flatnav/io/json_line.hpp"
#include "flatnav/io/map_cache.hpp"
#include "flatnav/io/map_readers.hpp"
#include "flatnav/io/map_view.hpp"
#include "flatnav/io/map_writer.hpp"
#include "flatnav/io/robot_yaml.hpp"
#include "flatnav/io/trajectory_csv.hpp"
#include "flatnav/maps/clearance.hpp"
#include "flatnav/maps/generated_map.hpp"
#include "flatnav/planner/planning_map.hpp"

namespace flatnav::apps {
namespace {

/// The prepared map of flatnav plan, for the robot's footprint and for it grown by the margin.
void write_cache(const std::string& path, const MapOptions& options, const Robot& robot, const OccupancyGrid& grid,
                 const ClearanceField& field) {
  const double radius_m = robot.footprint_radius_m();
  const PlanningMap plain(field, radius_m);
  std::optional<PlanningMap> grown;
  std::vector<io::FootprintGrids> footprints{{radius_m, &plain.footprint(), &plain.coarse_footprint()}};
  if (options.margin_m > 0.0) {
    grown.emplace(field, radius_m + options.margin_m);
    footprints.push_back({radius_m + options.margin_m, &grown->footprint(), &grown->coarse_footprint()});
  }
  io::write_map_cache(path, io::map_content_hash(options.map_path, robot.model(), {}), grid, field, footprints);
}

}  // namespace

int run_map(const MapOptions& options, std::ostream& out, std::ostream&) {
  if (options.map_path.empty() == !options.generated_room)
    throw InputError("--map", "give --map FILE or --generated-room SEED");
  std::vector<std::string> inputs = options.generated_room ? std::vector<std::string>{} : map_files(options.map_path);
  inputs.push_back(options.robot_path);
  std::vector<io::OutputPath> outputs{{"--svg", options.svg_path}};
  if (!options.out_path.empty()) {
    if (std::filesystem::path(options.out_path).extension() != ".yaml")
      throw InputError("--out", "must name a .yaml file (its image goes beside it, .pgm)");
    outputs.push_back({"--out", options.out_path});
    outputs.push_back({"--out", map_server_image_path(options.out_path)});
  }
  const std::string cache_path = options.cache ? io::map_cache_path(options.map_path) : std::string{};
  if (options.cache) {
    if (options.generated_room) throw InputError("--cache", "applies to a map file (--map), not a generated room");
    // flatnav plan reads maps with the default options: a cache of another reading would never be used.
    if (options.resolution_m || !options.height_band.empty() || options.unknown_is_free)
      throw InputError("--cache",
                       "is for flatnav plan, which reads maps with the default options: drop "
                       "--resolution, --height-band and --unknown-free");
    require_non_negative("--margin", options.margin_m);
    outputs.push_back({"--cache", cache_path});
  }
  io::check_outputs(outputs, inputs);
  // Options of one format given with another are mistakes, not no-ops.
  const std::string extension = std::filesystem::path(options.map_path).extension().string();
  if (options.resolution_m && extension != ".map")
    throw InputError("--resolution", "applies to Moving AI .map files only");
  if (!options.height_band.empty() && extension != ".bt" && extension != ".ot") {
    throw InputError("--height-band", "applies to OctoMap .bt/.ot files only");
  }
  const Robot robot = load_robot(options.robot_path);
  MapLoadOptions load;
  if (options.resolution_m) {
    require_positive("--resolution", *options.resolution_m);
    load.moving_ai_resolution_m = *options.resolution_m;
  }
  if (!options.height_band.empty()) {
    const auto [z_min, z_max] = parse_pair(options.height_band, "--height-band");
    if (!(z_max > z_min)) throw InputError("--height-band", "ZMAX must be above ZMIN");
    load.z_min_m = z_min;
    load.z_max_m = z_max;
  }
  const std::string name =
      options.generated_room ? "generated_room(" + std::to_string(*options.generated_room) + ")" : options.map_path;
  const OccupancyGrid grid = options.generated_room ? generated_room(*options.generated_room)
                                                    : load_map(options.map_path, robot.model(), load);
  const ClearanceField field(grid, !options.unknown_is_free, setup_threads());
  const CellCounts counts = count_cells(grid);
  io::OutputSet files;  // the picture and the map together, or neither
  if (!options.svg_path.empty())
    files.add_text(options.svg_path, io::map_svg(name, grid, field, robot.footprint_radius_m()));
  if (!options.out_path.empty()) add_map_server(files, options.out_path, grid);
  files.commit();
  if (options.cache) write_cache(cache_path, options, robot, grid, field);
  io::JsonLine json;
  if (options.cache) json.add("cache", cache_path);
  out << json.add("width", static_cast<long>(grid.width))
             .add("height", static_cast<long>(grid.height))
             .add("resolution_m", grid.resolution_m)
             .add_array("origin", {grid.origin_x_m, grid.origin_y_m})
             .add("free_cells", counts.free)
             .add("occupied_cells", counts.occupied)
             .add("unknown_cells", counts.unknown)
             .add("max_clearance_m", field.max_clearance_m())
             .str()
      << "\n";
  return 0;
}

}  // namespace flatnav::apps
