// The flatnav command-line tool. Exit codes: 0 ok, 1 no solution, 2 bad input.
// This is the only file that includes CLI11: it defines every command's
// options and hands a plain options struct to the command's own file.

#include <CLI/CLI.hpp>
#include <exception>
#include <iostream>

#include "flatnav/primitives/io/input_error.hpp"
#include "map_command.hpp"
#include "trajectory_command.hpp"

namespace {

constexpr int kExitBadInput = 2;

void add_trajectory(CLI::App& app, flatnav::apps::TrajectoryOptions& options) {
  CLI::App* cmd = app.add_subcommand(
      "trajectory",
      "Solve a keyframe request (YAML) into a minimum-crackle flat-output trajectory, stretched to the lean limit; "
      "write it as CSV and print a JSON summary line.");
  cmd->add_option("--request", options.request_path, "Trajectory request YAML (keyframes, optional lean_limit_deg)")
      ->required();
  cmd->add_option("--out", options.out_path, "Output trajectory CSV")->required();
  cmd->add_option("--robot", options.robot_path, "Robot parameter YAML (default: the built-in CMU ballbot)");
  cmd->add_option("--dt", options.dt_s, "Sample step of the CSV in seconds (default: one control period, 0.002)");
  cmd->add_option("--svg", options.svg_path, "Also draw the trajectory (path, position, velocity, lean) as SVG");
}

void add_map(CLI::App& app, flatnav::apps::MapOptions& options) {
  CLI::App* cmd = app.add_subcommand(
      "map",
      "Load a map (ROS map_server .yaml, Moving AI .map, OctoMap .bt/.ot), print a JSON line with its size, cell "
      "counts and largest clearance, and optionally draw it.");
  cmd->add_option("--map", options.map_path, "Map file")->required();
  cmd->add_option("--robot", options.robot_path, "Robot parameter YAML (default: the built-in CMU ballbot)");
  cmd->add_option("--svg", options.svg_path, "Draw the map (occupied, unknown, free shaded by clearance) as SVG");
  cmd->add_option("--height-band", options.height_band,
                  "OctoMap only: ZMIN,ZMAX in metres of the slice projected to 2-D (default: 0.1 to the robot's "
                  "height)");
  cmd->add_option("--resolution", options.resolution_m, "Moving AI only: metres per cell (default 1)");
  cmd->add_flag("--unknown-free", options.unknown_is_free, "Treat unknown cells as free (default: obstacles)");
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"flatnav: flat-output trajectories and navigation for the ballbot (Shomin & Hollis, ICRA 2013)"};
  app.set_version_flag("--version", "flatnav 0.1.0");
  app.require_subcommand(1);
  flatnav::apps::TrajectoryOptions trajectory;
  add_trajectory(app, trajectory);
  flatnav::apps::MapOptions map;
  add_map(app, map);

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::cerr << "flatnav: " << e.what() << " (see --help)\n";
    return kExitBadInput;
  }

  try {
    if (app.got_subcommand("trajectory")) return flatnav::apps::run_trajectory(trajectory, std::cout, std::cerr);
    if (app.got_subcommand("map")) return flatnav::apps::run_map(map, std::cout, std::cerr);
  } catch (const flatnav::InputError& e) {
    std::cerr << "flatnav: " << e.what() << "\n";
    return kExitBadInput;
  } catch (const std::exception& e) {
    std::cerr << "flatnav: unexpected error: " << e.what() << "\n";
    return kExitBadInput;
  }
  return kExitBadInput;
}
