// The flatnav command-line tool. Exit codes: 0 ok, 1 no solution, 2 bad input.
// This is the only file that includes CLI11: it defines every command's
// options and hands a plain options struct to the command's own file.

#include <CLI/CLI.hpp>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <exception>
#include <iostream>
#include <new>
#include <string>

#include "campaign_command.hpp"
#include "flatnav/io/input_error.hpp"
#include "flatnav/io/output_files.hpp"
#include "map_command.hpp"
#include "plan_command.hpp"

#include <ompl/util/Console.h>
#include "primitives_command.hpp"
#include "run_command.hpp"
#include "simulate_command.hpp"
#include "trajectory_command.hpp"

namespace {

constexpr const char* kRobotHelp = "Robot parameter YAML (default: the built-in CMU ballbot)";
constexpr const char* kPrimitivesHelp = "Primitive library YAML (default: built in memory)";

constexpr int kExitBadInput = 2;

/// The command's exit code, or kExitBadInput when its report could not be written to standard output
/// (a full disk, a closed pipe): a report that is lost is not a success.
int report_written(int code) {
  std::cout.flush();
  errno = 0;
  if (std::fflush(stdout) != 0 || std::ferror(stdout) || std::cout.fail()) {
    const int error = errno;
    std::cerr << "flatnav: cannot write the report to standard output"
              << (error ? std::string(": ") + std::strerror(error) : std::string()) << "\n";
    return kExitBadInput;
  }
  return code;
}

void add_trajectory(CLI::App& app, flatnav::apps::TrajectoryOptions& options) {
  CLI::App* cmd = app.add_subcommand(
      "trajectory",
      "Solve a keyframe request (YAML) into a minimum-crackle flat-output trajectory, stretched to the lean limit; "
      "write it as CSV and print a JSON summary line.");
  cmd->add_option("--request", options.request_path, "Trajectory request YAML (keyframes, optional lean_limit_deg)")
      ->required();
  cmd->add_option("--out", options.out_path, "Output trajectory CSV")->required();
  cmd->add_option("--robot", options.robot_path, kRobotHelp);
  cmd->add_option("--dt", options.dt_s, "Sample step of the CSV in seconds (default: one control period, 0.002)");
  cmd->add_option("--svg", options.svg_path, "Also draw the trajectory (path, position, velocity, lean) as SVG");
}

void add_map(CLI::App& app, flatnav::apps::MapOptions& options) {
  CLI::App* cmd = app.add_subcommand(
      "map",
      "Load a map (ROS map_server .yaml, Moving AI .map, OctoMap .bt/.ot) or generate a room, print a JSON line with "
      "its size, cell counts and largest clearance, and optionally draw it and write it as a map_server map.");
  CLI::Option* map = cmd->add_option("--map", options.map_path, "Map file");
  CLI::Option* room = cmd->add_option("--generated-room", options.generated_room,
                                      "Instead of --map: the generated room with doors of this seed (the campaign's "
                                      "'generated_room(SEED)'; write it with --out to replay a campaign trip)");
  map->excludes(room);
  cmd->add_option(
      "--out", options.out_path,
      "Also write the map as a ROS map_server map: this .yaml and a trinary .pgm of the same name beside it");
  cmd->add_option("--robot", options.robot_path, kRobotHelp);
  cmd->add_option("--svg", options.svg_path, "Draw the map (occupied, unknown, free shaded by clearance) as SVG");
  cmd->add_option("--height-band", options.height_band,
                  "OctoMap only: ZMIN,ZMAX in metres of the slice projected to 2-D (default: 0.1 to the robot's "
                  "height)");
  cmd->add_option("--resolution", options.resolution_m, "Moving AI only: metres per cell (default 1)");
  cmd->add_flag("--unknown-free", options.unknown_is_free, "Treat unknown cells as free (default: obstacles)");
  cmd->add_flag("--cache", options.cache,
                "Write the prepared map (clearance field, footprint grids) beside the map file as "
                "MAP.flatnav-cache: a later flatnav plan on it loads that in milliseconds (refused once the map "
                "changes)");
  cmd->add_option("--margin", options.margin_m,
                  "With --cache: the plan margin, m, to prepare for (flatnav plan's --margin; default 0.05)");
}

void add_simulate(CLI::App& app, flatnav::apps::SimulateOptions& o) {
  CLI::App* cmd = app.add_subcommand(
      "simulate",
      "Execute a trajectory CSV in the nonlinear ballbot simulation; write the log CSV and print a JSON summary.");
  cmd->add_option("--trajectory", o.trajectory_path, "Trajectory CSV (from flatnav trajectory, recover or plan)")
      ->required();
  cmd->add_option("--out", o.out_path, "Simulation log CSV")->required();
  cmd->add_option("--robot", o.robot_path, kRobotHelp);
  cmd->add_option("--controller", o.controller, "cascaded (default), inverse-dynamics, lqr or feedforward");
  cmd->add_option("--initial-lean-deg", o.initial_lean_deg, "X,Y lean at the first instant, degrees");
  cmd->add_option("--initial-velocity", o.initial_velocity, "VX,VY velocity at the first instant, m/s");
  cmd->add_option("--push", o.pushes, "T,VX,VY: add (VX, VY) m/s to ball and body at time T (repeatable)");
  cmd->add_flag("--recover", o.recover, "On a disturbance, replace the reference by a stopping trajectory");
  cmd->add_option("--map", o.map_path, "Also check the executed path against this map (collided, min_clearance_m)");
  cmd->add_option("--svg", o.svg_path, "Draw the run (over the map when --map is given)");
  cmd->add_option("--seed", o.seed, "Seed of the IMU noise (default 1)");
  cmd->add_option("--imu-noise-deg", o.imu_noise_deg, "Std dev of the measured lean, degrees (default 0: off)");
  cmd->add_option("--control-delay-steps", o.control_delay_steps, "Torque applied this many control periods late");
}

void add_recover(CLI::App& app, flatnav::apps::RecoverOptions& o) {
  CLI::App* cmd = app.add_subcommand(
      "recover", "The stopping trajectory from a leaning, moving state (final position free) as a trajectory CSV.");
  cmd->add_option("--lean-deg", o.lean_deg, "X,Y lean now, degrees")->required();
  cmd->add_option("--velocity", o.velocity, "VX,VY velocity now, m/s")->required();
  cmd->add_option("--lean-rate-deg", o.lean_rate_deg, "X,Y lean rate now, degrees/s (default 0,0)");
  cmd->add_option("--out", o.out_path, "Output trajectory CSV")->required();
  cmd->add_option("--duration", o.duration_s, "Fixed duration, s (default: the shortest within the lean limit)");
  cmd->add_option("--robot", o.robot_path, kRobotHelp);
  cmd->add_option("--dt", o.dt_s, "Sample step of the CSV in seconds (default: one control period)");
  cmd->add_option("--svg", o.svg_path, "Also draw it as SVG");
}

void add_primitives(CLI::App& app, flatnav::apps::PrimitivesOptions& o) {
  CLI::App* cmd = app.add_subcommand(
      "primitives", "Generate a motion-primitive library on a lattice (YAML) and print a JSON summary line.");
  cmd->add_option("--out", o.out_path, "Output library YAML (format flatnav-primitives/1)")->required();
  cmd->add_option("--lattice", o.lattice_path,
                  "Lattice YAML: resolution_m, speeds_mps, directions, durations_s, rest_steps_m, lean_limit_deg, "
                  "speed_limit_mps (default: 0.1 m, 0/0.3/0.6/0.9 of the speed limit, 16 directions)");
  cmd->add_option("--robot", o.robot_path, kRobotHelp);
  cmd->add_option("--svg", o.svg_path, "Draw the primitives from each start speed");
}

void add_plan(CLI::App& app, flatnav::apps::PlanOptions& o) {
  CLI::App* cmd = app.add_subcommand(
      "plan", "Plan a collision-free trajectory on a map from a start at rest to a goal (trajectory CSV).");
  cmd->add_option("--map", o.map_path, "Map file (.yaml, .map, .bt, .ot)")->required();
  cmd->add_option("--start", o.start, "X,Y start position, m (at rest)")->required();
  cmd->add_option("--goal", o.goal, "X,Y goal position, m")->required();
  cmd->add_option("--goal-velocity", o.goal_velocity, "VX,VY velocity at the goal, m/s (default: at rest)");
  cmd->add_option("--out", o.out_path, "Output trajectory CSV")->required();
  cmd->add_option("--robot", o.robot_path, kRobotHelp);
  cmd->add_option("--primitives", o.primitives_path, kPrimitivesHelp);
  cmd->add_option("--planner", o.planner,
                  "lattice (default: primitive lattice search), or OMPL keyframes smoothed the same way: "
                  "ompl-rrtconnect, ompl-bitstar, ompl-prmstar");
  cmd->add_flag("--anytime", o.anytime,
                "lattice: ARA*, keep improving the plan (weight down to 1) until the time budget is spent");
  cmd->add_option("--time-budget-ms", o.time_budget_ms,
                  "Give up after this long; anytime and BIT*/PRM* use all of it (default 2000)");
  cmd->add_option(
      "--weight", o.heuristic_weight,
      "Weighted-A* heuristic weight >= 1, kept throughout (default 2, and 3 once a search floods past 300 expansions)");
  cmd->add_option("--keyframe-spacing", o.keyframe_spacing_m,
                  "Divide open keyframe intervals longer than this, m, for a faster chain (default 1.6); "
                  "0: no division, the search's waypoints kept (slower plans)");
  cmd->add_option("--margin", o.margin_m,
                  "Keep the footprint this far off every obstacle, m, wherever a path with room for it exists; "
                  "closer only where none does (the report's margin_kept: false, and the tightest point) "
                  "(default 0.05; 0: the footprint alone)");
  cmd->add_option(
      "--svg", o.svg_path,
      "Draw the map, the search's reach, the keyframes and the plan coloured by speed; lean and speed below");
}

void add_run(CLI::App& app, flatnav::apps::RunOptions& o) {
  CLI::App* cmd = app.add_subcommand(
      "run",
      "Plan on a map, execute in the simulated ballbot, re-plan when pushed or off track, stop at the goal; write "
      "plan.csv, simulation.csv and run.svg. With no --map: the demo on the bundled depot map (2.5,2 to 25,7.3, "
      "pushed at 8 s).");
  cmd->add_option("--map", o.map_path, "Map file (.yaml, .map, .bt, .ot); default: the bundled depot map");
  cmd->add_option("--start", o.start, "X,Y start position, m (at rest); required with --map");
  cmd->add_option("--goal", o.goal, "X,Y goal position, m (at rest); required with --map");
  cmd->add_option("--robot", o.robot_path, kRobotHelp);
  cmd->add_option("--primitives", o.primitives_path, kPrimitivesHelp);
  cmd->add_option("--controller", o.controller, "cascaded (default), inverse-dynamics or lqr");
  cmd->add_option("--push", o.pushes, "T,VX,VY: at T s add (VX, VY) m/s to the robot (repeatable)");
  cmd->add_option("--seed", o.seed, "Seed of the IMU noise (default 1)");
  cmd->add_option("--imu-noise-deg", o.imu_noise_deg, "Std dev of the measured lean, degrees (default 0)");
  cmd->add_option("--time-budget-ms", o.time_budget_ms, "Planning budget per search (default 2000)");
  cmd->add_option("--out-dir", o.out_dir, "Where the CSVs and run.svg go (default out/run)");
  cmd->add_option("--svg", o.svg_path,
                  "Where the picture goes (default OUT_DIR/run.svg): the trip on the map; executed and planned lean, "
                  "and speed, over time");
  cmd->add_option(
      "--bag", o.bag_path,
      "Also write the trip as a ROS 1 bag (format 2.0; /map, /flatnav/plan, /odom, /flatnav/lean, /flatnav/push, "
      "/flatnav/status), for rosbag info, rqt_bag and rosbag play");
}

void add_campaign(CLI::App& app, flatnav::apps::CampaignCommandOptions& options) {
  CLI::App* cmd = app.add_subcommand(
      "campaign",
      "The closed-loop campaign: seeded random trips on several maps, planned, simulated with re-planning and "
      "pushes, checked against the map, once per controller; writes campaign.json and campaign.svg. Exit 0 when "
      "every trip arrives without a fall or a contact, 1 otherwise.");
  cmd->add_option("--trips", options.trips, "Trips per controller, spread over the maps (default 1000)");
  cmd->add_option("--seed", options.seed, "Seed of the trips and the pushes (default 7)");
  cmd->add_option("--controllers", options.controllers,
                  "Controllers, comma-separated (default cascaded,lqr,inverse-dynamics)")
      ->delimiter(',');
  cmd->add_option("--map", options.maps,
                  "A map_server YAML map (repeatable; default the bundled depot, warehouse and 100by100_15)");
  cmd->add_option("--rooms", options.rooms, "Generated rooms with doors added to the maps (default 1)");
  cmd->add_option("--jobs", options.jobs, "Worker threads (default: every core)");
  cmd->add_option("--out-dir", options.out_dir, "Where campaign.json and campaign.svg go (default out/campaign)");
  cmd->add_option("--robot", options.robot_path, kRobotHelp);
  cmd->add_option("--shard", options.shard,
                  "K/N: run only the K-th of N disjoint parts of the campaign (the same trips and seeds however it "
                  "is split) and write its trips to OUT_DIR/shard-K-of-N.json");
  cmd->add_option("--merge", options.merge,
                  "Shard files (every shard of one campaign): merge them into campaign.json and campaign.svg, as the "
                  "whole campaign run at once writes them")
      ->expected(1, -1);
}

}  // namespace

int main(int argc, char** argv) {
  ompl::msg::setLogLevel(ompl::msg::LOG_NONE);  // errors are reported by flatnav, one line each
  CLI::App app{"flatnav: flat-output trajectories and navigation for the ballbot (Shomin & Hollis, ICRA 2013)"};
  app.set_version_flag("--version", "flatnav 0.1.0");
  app.require_subcommand(1);
  flatnav::apps::TrajectoryOptions trajectory;
  add_trajectory(app, trajectory);
  flatnav::apps::MapOptions map;
  add_map(app, map);
  flatnav::apps::SimulateOptions simulate;
  add_simulate(app, simulate);
  flatnav::apps::RecoverOptions recover;
  add_recover(app, recover);
  flatnav::apps::PrimitivesOptions primitives;
  add_primitives(app, primitives);
  flatnav::apps::PlanOptions plan;
  add_plan(app, plan);
  flatnav::apps::RunOptions run;
  add_run(app, run);
  flatnav::apps::CampaignCommandOptions campaign;
  add_campaign(app, campaign);

  // A misspelt command is named as such, not answered with "a subcommand is required".
  if (argc > 1 && argv[1][0] != '-') {
    bool known = false;
    std::string names;
    for (const CLI::App* sub : app.get_subcommands({})) {
      known = known || sub->get_name() == argv[1];
      names += (names.empty() ? "" : ", ") + sub->get_name();
    }
    if (!known) {
      std::cerr << "flatnav: unknown command '" << argv[1] << "' (the commands: " << names << "; see --help)\n";
      return kExitBadInput;
    }
  }
  flatnav::io::remove_temporaries_on_signals();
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

  int code = kExitBadInput;
  try {
    if (app.got_subcommand("trajectory")) code = flatnav::apps::run_trajectory(trajectory, std::cout, std::cerr);
    if (app.got_subcommand("map")) code = flatnav::apps::run_map(map, std::cout, std::cerr);
    if (app.got_subcommand("simulate")) code = flatnav::apps::run_simulate(simulate, std::cout, std::cerr);
    if (app.got_subcommand("recover")) code = flatnav::apps::run_recover(recover, std::cout, std::cerr);
    if (app.got_subcommand("primitives")) code = flatnav::apps::run_primitives(primitives, std::cout, std::cerr);
    if (app.got_subcommand("plan")) code = flatnav::apps::run_plan(plan, std::cout, std::cerr);
    if (app.got_subcommand("run")) code = flatnav::apps::run_run(run, std::cout, std::cerr);
    if (app.got_subcommand("campaign")) code = flatnav::apps::run_campaign(campaign);
  } catch (const flatnav::InputError& e) {
    std::cerr << "flatnav: " << e.what() << "\n";
    return kExitBadInput;
  } catch (const std::bad_alloc&) {
    // Every count that follows from the input is bounded before it is allocated; this is the last
    // line, for a machine with less memory than those bounds allow.
    std::cerr << "flatnav: out of memory: the input needs more memory than this machine has\n";
    return kExitBadInput;
  } catch (const std::exception& e) {
    std::cerr << "flatnav: unexpected error: " << e.what() << "\n";
    return kExitBadInput;
  }
  return report_written(code);
}
