// The bad-input contract, as one table over every command, through the real executable: missing,
// unreadable and empty files, malformed YAML, CSV and PGM, wrong types, NaN and infinite numbers,
// negative durations and resolutions, non-increasing keyframe times, zero lean limits, starts and
// goals off the map or in obstacles, conflicting options. Each must exit 2 (1 for a well-formed
// problem without a solution) with one line on stderr naming the file or option, write no output
// file, and finish within a second; the cases that used to run away in memory stay under 200 MB.
#include <gtest/gtest.h>

#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <string>
#include <vector>

#include "cli_support.hpp"

namespace flatnav {
namespace {

using namespace flatnav::cli_test;

struct BadCase {
  std::string name;
  std::string args;  ///< {dir}: the files below; {out}: the output that must not appear; {map}: the depot map
  int exit_code;
  std::string names;    ///< stderr must contain this (the file or the option)
  bool memory = false;  ///< a case that used to run away in memory: its peak RSS must stay under 200 MB
};

std::string expand(std::string text, const std::string& key, const std::string& value) {
  for (std::size_t at; (at = text.find(key)) != std::string::npos;) text.replace(at, key.size(), value);
  return text;
}

const std::string kKeyframes =
    "keyframes:\n  - t: 0.0\n    x: [0.0, 0.0]\n    v: [0.0, 0.0]\n  - t: 2.0\n    x: [1.0, 0.0]\n    v: [0.0, 0.0]\n";

/// The bad files, written once.
fs::path bad_files() {
  static const fs::path dir = [] {
    const fs::path d = work_dir() / "bad";
    fs::create_directories(d / "a_directory.yaml");
    auto put = [&](const std::string& name, const std::string& text) { std::ofstream(d / name) << text; };
    // 40 x 40 cells of a million metres: a small file, a map no planner can span.
    put("huge_cells.pgm", std::string("P5\n40 40\n255\n") + std::string(1600, '\xfe'));
    put("huge_cells.yaml", "image: huge_cells.pgm\nresolution: 1e6\norigin: [0, 0, 0]\n");
    put("empty.yaml", "");
    put("malformed.yaml", "keyframes: [1, 2\n  - t: {\n");
    put("wrong_type.yaml", "keyframes: 7\n");
    put("nan_request.yaml", expand(kKeyframes, "x: [1.0, 0.0]", "x: [.nan, 0.0]"));
    put("inf_limit.yaml", "lean_limit_deg: .inf\n" + kKeyframes);
    put("zero_limit.yaml", "lean_limit_deg: 0\n" + kKeyframes);
    put("backwards.yaml", expand(kKeyframes, "t: 2.0", "t: -1.0"));
    put("robot_zero_lean.yaml", "lean_limit_rad: 0\n");
    put("robot_negative_mass.yaml", "body_mass_kg: -51.66\n");
    put("robot_nan.yaml", "ball_radius_m: .nan\n");
    put("robot_text.yaml", "speed_limit_mps: fast\n");
    put("map_negative_resolution.yaml",
        "image: depot.pgm\nresolution: -0.05\norigin: [0, 0, 0]\nnegate: 0\n"
        "occupied_thresh: 0.65\nfree_thresh: 0.196\n");
    put("map_missing_image.yaml",
        "image: nowhere.pgm\nresolution: 0.05\norigin: [0, 0, 0]\nnegate: 0\n"
        "occupied_thresh: 0.65\nfree_thresh: 0.196\n");
    put("truncated.pgm", "P5\n100 100\n255\nabc");
    put("map_truncated_pgm.yaml",
        "image: truncated.pgm\nresolution: 0.05\norigin: [0, 0, 0]\nnegate: 0\n"
        "occupied_thresh: 0.65\nfree_thresh: 0.196\n");
    put("huge.map", "type octile\nheight 90000\nwidth 90000\nmap\n..\n");
    // 20,000 x 20,000 pixels claimed by a few bytes: refused by its count before the size check.
    put("huge_pixels.pgm", "P5\n20000 20000\n255\n" + std::string(16, '\xfe'));
    put("huge_pixels.yaml", "image: huge_pixels.pgm\nresolution: 0.05\norigin: [0, 0, 0]\n");
    put("not_an_octree.bt", "# Octomap OcTree binary file\nid OcTree\nsize 12\nres 0.1\ndata\nxx");
    put("empty.csv", "");
    put("malformed.csv", "t,x,y\n0,1\n");
    put("nan.csv",
        "t,x,y,vx,vy,lean_x,lean_y,lean_rate_x,lean_rate_y,lean_accel_x,lean_accel_y,theta_x,theta_y,tau_x,tau_y\n"
        "0,nan,0,0,0,0,0,0,0,0,0,0,0,0,0\n");
    put("backwards.csv",
        "t,x,y,vx,vy,lean_x,lean_y,lean_rate_x,lean_rate_y,lean_accel_x,lean_accel_y,theta_x,theta_y,tau_x,tau_y\n"
        "0,0,0,0,0,0,0,0,0,0,0,0,0,0,0\n0,0,0,0,0,0,0,0,0,0,0,0,0,0,0\n");
    put("lattice_negative_resolution.yaml", "resolution_m: -0.1\n");
    put("lattice_nan_speed.yaml", "speeds_mps: [0.0, .nan]\n");
    put("lattice_zero_lean.yaml", "lean_limit_deg: 0\n");
    put("library_malformed.yaml", "format: flatnav-primitives/1\nprimitives: [\n");
    // The adversarial user's cases (issue: reliability).
    const std::string rest = "v: [0, 0], lean: [0, 0], lean_rate: [0, 0], lean_accel: [0, 0]}\n";
    put("too_short.yaml", "keyframes:\n  - {t: 0, x: [0, 0], " + rest + "  - {t: 0.0001, x: [1, 0], " + rest);
    put("too_short_5.yaml", "keyframes:\n  - {t: 0, x: [0, 0], " + rest + "  - {t: 0.00001, x: [1, 0], " + rest);
    put("tiny_lean_limit.yaml",
        "lean_limit_deg: 1e-9\nkeyframes:\n  - {t: 0, x: [0, 0], " + rest + "  - {t: 2, x: [1, 0], " + rest);
    put("auto_far.yaml",
        "auto_time: true\nkeyframes:\n  - {t: 0, x: [0, 0], " + rest + "  - {x: [1000000, 0], " + rest);
    put("auto_later_t.yaml",
        "auto_time: true\nkeyframes:\n  - {t: 0, x: [0, 0], " + rest + "  - {t: 3, x: [1, 0], " + rest);
    const std::string upright = "lean: [0, 0], lean_rate: [0, 0], lean_accel: [0, 0]}\n";
    put("fast_ends.yaml", "lean_limit_deg: 5\nkeyframes:\n  - {t: 0, x: [0, 0], v: [5, 0], " + upright +
                              "  - {t: 3, x: [15, 0], v: [5, 0], " + upright);
    put("duplicate_key.yaml", "lean_limit_deg: 5\nlean_limit_deg: 6\n" + kKeyframes);
    put("robot_light.yaml", "body_mass_kg: 1e-6\n");
    put("robot_fast_rate.yaml", "control_rate_hz: 1000000\n");
    put("robot_limits_deg.yaml", "lean_limit_deg: 8\nemergency_lean_limit_deg: 6\n");
    put("robot_nine_degrees.yaml", "lean_limit_deg: 9\nemergency_lean_limit_deg: 12\n");
    put("map_image_dev_zero.yaml", "image: /dev/zero\nresolution: 0.05\norigin: [0, 0, 0]\n");
    put("map_two_number_origin.yaml", "image: depot.pgm\nresolution: 0.05\norigin: [0, 0]\n");
    put("map_negate_two.yaml", "image: depot.pgm\nresolution: 0.05\norigin: [0, 0, 0]\nnegate: 2\n");
    put("tile.map", "type tile\nheight 2\nwidth 2\nmap\n..\n..\n");
    fs::copy_file(FLATNAV_SOURCE_DIR "/config/maps/depot.yaml", d / "depot.yaml", fs::copy_options::overwrite_existing);
    fs::copy_file(FLATNAV_SOURCE_DIR "/config/maps/depot.pgm", d / "depot.pgm", fs::copy_options::overwrite_existing);
    fs::copy_file(FLATNAV_SOURCE_DIR "/config/requests/rest_to_rest.yaml", d / "request.yaml",
                  fs::copy_options::overwrite_existing);
    flatnav("primitives --robot " + (d / "robot_nine_degrees.yaml").string() + " --out " +
            (d / "library_nine_degrees.yaml").string());
    return d;
  }();
  return dir;
}

std::vector<BadCase> table() {
  const std::string req = "trajectory --out {out} --request ";
  return {
      // trajectory
      {"trajectory_missing_request", req + "{dir}/nope.yaml", 2, "nope.yaml"},
      {"trajectory_unreadable_request", req + "{dir}/a_directory.yaml", 2, "a_directory.yaml"},
      {"trajectory_empty_request", req + "{dir}/empty.yaml", 2, "empty.yaml"},
      {"trajectory_malformed_yaml", req + "{dir}/malformed.yaml", 2, "malformed.yaml"},
      {"trajectory_wrong_type", req + "{dir}/wrong_type.yaml", 2, "wrong_type.yaml"},
      {"trajectory_nan", req + "{dir}/nan_request.yaml", 2, "nan_request.yaml"},
      {"trajectory_infinite_limit", req + "{dir}/inf_limit.yaml", 2, "inf_limit.yaml"},
      {"trajectory_zero_lean_limit", req + "{dir}/zero_limit.yaml", 2, "zero_limit.yaml"},
      {"trajectory_non_increasing_times", req + "{dir}/backwards.yaml", 2, "backwards.yaml"},
      {"trajectory_negative_dt", req + "{src}/config/requests/rest_to_rest.yaml --dt -0.01", 2, "--dt"},
      {"trajectory_robot_zero_lean", req + "{src}/config/requests/rest_to_rest.yaml --robot {dir}/robot_zero_lean.yaml",
       2, "robot_zero_lean.yaml"},
      {"trajectory_robot_negative_mass",
       req + "{src}/config/requests/rest_to_rest.yaml --robot {dir}/robot_negative_mass.yaml", 2,
       "robot_negative_mass.yaml"},
      {"trajectory_robot_nan", req + "{src}/config/requests/rest_to_rest.yaml --robot {dir}/robot_nan.yaml", 2,
       "robot_nan.yaml"},
      {"trajectory_robot_wrong_type", req + "{src}/config/requests/rest_to_rest.yaml --robot {dir}/robot_text.yaml", 2,
       "robot_text.yaml"},
      // map
      {"map_missing", "map --svg {out} --map {dir}/nope.yaml", 2, "nope.yaml"},
      {"map_empty_yaml", "map --svg {out} --map {dir}/empty.yaml", 2, "empty.yaml"},
      {"map_malformed_yaml", "map --svg {out} --map {dir}/malformed.yaml", 2, "malformed.yaml"},
      {"map_negative_resolution", "map --svg {out} --map {dir}/map_negative_resolution.yaml", 2,
       "map_negative_resolution.yaml"},
      {"map_missing_image", "map --svg {out} --map {dir}/map_missing_image.yaml", 2, "nowhere.pgm"},
      {"map_truncated_pgm", "map --svg {out} --map {dir}/map_truncated_pgm.yaml", 2, "truncated.pgm"},
      {"map_huge_moving_ai", "map --svg {out} --map {dir}/huge.map", 2, "huge.map"},
      {"map_moving_ai_over_the_cell_limit", "map --svg {out} --map {dir}/huge.map", 2, "the limit is 1e+08"},
      {"map_pgm_over_the_cell_limit", "map --svg {out} --map {dir}/huge_pixels.yaml", 2, "the limit is 1e+08"},
      {"campaign_map_of_huge_cells", "campaign --out-dir {out} --map {dir}/huge_cells.yaml --trips 1", 2, "--map"},
      {"map_negative_moving_ai_resolution",
       "map --svg {out} --map {src}/tests/fuzz/seeds/fuzz_moving_ai/small.map --resolution -1", 2, "resolution"},
      {"map_bad_octree", "map --svg {out} --map {dir}/not_an_octree.bt", 2, "not_an_octree.bt"},
      {"map_inverted_height_band",
       "map --svg {out} --map {src}/tests/fuzz/seeds/fuzz_octomap/small.bt --height-band 2,1", 2, "--height-band"},
      {"map_nan_height_band", "map --svg {out} --map {src}/tests/fuzz/seeds/fuzz_octomap/small.bt --height-band nan,1",
       2, "--height-band"},
      // simulate
      {"simulate_missing_trajectory", "simulate --out {out} --trajectory {dir}/nope.csv", 2, "nope.csv"},
      {"simulate_empty_csv", "simulate --out {out} --trajectory {dir}/empty.csv", 2, "empty.csv"},
      {"simulate_malformed_csv", "simulate --out {out} --trajectory {dir}/malformed.csv", 2, "malformed.csv"},
      {"simulate_nan_csv", "simulate --out {out} --trajectory {dir}/nan.csv", 2, "nan.csv"},
      {"simulate_non_increasing_times", "simulate --out {out} --trajectory {dir}/backwards.csv", 2, "backwards.csv"},
      {"simulate_nan_push", "simulate --out {out} --trajectory {good_csv} --push nan,0,0", 2, "--push"},
      {"simulate_unknown_controller", "simulate --out {out} --trajectory {good_csv} --controller magic", 2,
       "--controller"},
      {"simulate_negative_noise", "simulate --out {out} --trajectory {good_csv} --imu-noise-deg -1", 2,
       "--imu-noise-deg"},
      {"simulate_bad_map", "simulate --out {out} --trajectory {good_csv} --map {dir}/empty.yaml", 2, "empty.yaml"},
      // recover
      {"recover_nan_lean", "recover --out {out} --lean-deg nan,0 --velocity 0,0", 2, "--lean-deg"},
      {"recover_infinite_velocity", "recover --out {out} --lean-deg 0,0 --velocity inf,0", 2, "--velocity"},
      {"recover_negative_duration", "recover --out {out} --lean-deg 1,0 --velocity 0.5,0 --duration -1", 2,
       "--duration"},
      {"recover_zero_dt", "recover --out {out} --lean-deg 1,0 --velocity 0.5,0 --dt 0", 2, "--dt"},
      {"recover_past_the_emergency_limit", "recover --out {out} --lean-deg 15,0 --velocity 0,0", 1, "emergency"},
      // primitives
      {"primitives_missing_lattice", "primitives --out {out} --lattice {dir}/nope.yaml", 2, "nope.yaml"},
      {"primitives_negative_resolution", "primitives --out {out} --lattice {dir}/lattice_negative_resolution.yaml", 2,
       "lattice_negative_resolution.yaml"},
      {"primitives_nan_speed", "primitives --out {out} --lattice {dir}/lattice_nan_speed.yaml", 2,
       "lattice_nan_speed.yaml"},
      {"primitives_zero_lean_limit", "primitives --out {out} --lattice {dir}/lattice_zero_lean.yaml", 2,
       "lattice_zero_lean.yaml"},
      {"primitives_bad_robot", "primitives --out {out} --robot {dir}/robot_zero_lean.yaml", 2, "robot_zero_lean.yaml"},
      // plan
      {"plan_missing_map", "plan --out {out} --map {dir}/nope.yaml --start 1,1 --goal 2,2", 2, "nope.yaml"},
      {"plan_start_off_the_map", "plan --out {out} --map {map} --start -5,2 --goal 11,9.5", 2, "--start"},
      {"plan_goal_off_the_map", "plan --out {out} --map {map} --start 2.5,2 --goal 11,99", 2, "--goal"},
      {"plan_goal_in_an_obstacle", "plan --out {out} --map {map} --start 2.5,2 --goal 7.6,4.0", 1,
       "goal is in collision"},
      {"plan_start_in_an_obstacle", "plan --out {out} --map {map} --start 7.6,4.0 --goal 2.5,2", 1,
       "start is in collision"},
      {"plan_nan_start", "plan --out {out} --map {map} --start nan,2 --goal 11,9.5", 2, "--start"},
      {"plan_map_of_huge_cells", "plan --out {out} --map {dir}/huge_cells.yaml --start 2e6,2e6 --goal 3e7,3e7", 2,
       "--map"},
      {"run_map_of_huge_cells", "run --out-dir {out} --map {dir}/huge_cells.yaml --start 2e6,2e6 --goal 3e7,3e7", 2,
       "--map"},
      {"plan_weight_with_ompl",
       "plan --out {out} --map {map} --start 2.5,2 --goal 11,9.5 --planner ompl-rrtconnect --weight 3", 2, "--weight"},
      {"plan_library_with_ompl",
       "plan --out {out} --map {map} --start 2.5,2 --goal 11,9.5 --planner ompl-rrtconnect --primitives "
       "{dir}/library_malformed.yaml",
       2, "--primitives"},
      {"simulate_seed_without_noise", "simulate --out {out} --trajectory {good_csv} --seed 5", 2, "--seed"},
      {"run_seed_without_noise", "run --out-dir {out} --seed 5", 2, "--seed"},
      {"plan_huge_weight", "plan --out {out} --map {map} --start 2.5,2 --goal 11,9.5 --weight 1e307", 2, "--weight"},
      {"map_cache_of_a_generated_room", "map --generated-room 3 --cache", 2, "--cache"},
      {"map_cache_with_a_resolution", "map --map {dir}/arena.map --resolution 0.5 --cache", 2, "--cache"},
      {"plan_negative_margin", "plan --out {out} --map {map} --start 2.5,2 --goal 11,9.5 --margin -0.01", 2,
       "--margin"},
      {"plan_nan_margin", "plan --out {out} --map {map} --start 2.5,2 --goal 11,9.5 --margin nan", 2, "--margin"},
      {"plan_negative_budget", "plan --out {out} --map {map} --start 2.5,2 --goal 11,9.5 --time-budget-ms -5", 2,
       "--time-budget-ms"},
      {"plan_malformed_library",
       "plan --out {out} --map {map} --start 2.5,2 --goal 11,9.5 --primitives {dir}/library_malformed.yaml", 2,
       "library_malformed.yaml"},
      {"plan_conflicting_options",
       "plan --out {out} --map {map} --start 2.5,2 --goal 11,9.5 --planner ompl-rrtconnect --anytime", 2, "--anytime"},
      {"plan_bad_robot", "plan --out {out} --map {map} --start 2.5,2 --goal 11,9.5 --robot {dir}/robot_nan.yaml", 2,
       "robot_nan.yaml"},
      // run
      {"run_map_without_start", "run --out-dir {out} --map {map} --goal 11,9.5", 2, "--start"},
      {"run_start_off_the_map", "run --out-dir {out} --map {map} --start -5,2 --goal 11,9.5", 2, "--start"},
      {"run_goal_in_an_obstacle", "run --out-dir {out} --map {map} --start 2.5,2 --goal 7.6,4.0", 1,
       "goal is in collision"},
      {"run_missing_map", "run --out-dir {out} --map {dir}/nope.yaml --start 1,1 --goal 2,2", 2, "nope.yaml"},
      {"run_bad_push", "run --out-dir {out} --push 1,2", 2, "--push"},
      {"run_push_after_every_trip", "run --out-dir {out} --push 1000,5,5", 2, "--push"},
      {"run_out_dir_below_a_file", "run --out-dir {dir}/empty.yaml/sub", 2, "--out-dir"},
      {"run_feedforward_cannot_replan", "run --out-dir {out} --controller feedforward", 2, "--controller"},
      {"run_bad_robot", "run --out-dir {out} --robot {dir}/robot_negative_mass.yaml", 2, "robot_negative_mass.yaml"},
      // Outputs never destroy data (the node and input tests: tests/apps/test_output_files.cpp).
      {"trajectory_out_is_a_device",
       "trajectory --request {src}/config/requests/rest_to_rest.yaml --out /dev/null --svg {out}", 2, "--out"},
      {"trajectory_out_is_the_request", "trajectory --request {dir}/request.yaml --out {dir}/request.yaml --svg {out}",
       2, "--out"},
      {"plan_out_is_the_map_image",
       "plan --map {dir}/depot.yaml --start 2.5,2 --goal 25,7.3 --out {dir}/depot.pgm --svg {out}", 2, "--out"},
      {"trajectory_svg_is_the_out",
       "trajectory --request {src}/config/requests/rest_to_rest.yaml --out {out} --svg {out}", 2, "--svg"},
      {"trajectory_svg_folder_missing",
       "trajectory --request {src}/config/requests/rest_to_rest.yaml --out {out} --svg /missing-dir/x.svg", 2, "--svg"},
      {"run_out_dir_is_a_file", "run --out-dir {dir}/empty.yaml", 2, "--out-dir"},
      // Silently wrong results
      {"trajectory_duration_too_short", req + "{dir}/too_short.yaml", 2, "too_short.yaml"},
      {"trajectory_duration_far_too_short", req + "{dir}/too_short_5.yaml", 2, "ill-conditioned"},
      {"recover_duration_too_short", "recover --out {out} --lean-deg 0,0 --velocity 0.5,0 --duration 1e-4", 2,
       "--duration"},
      {"plan_library_for_another_robot",
       "plan --out {out} --map {map} --start 2.5,2 --goal 11,9.5 --primitives {dir}/library_nine_degrees.yaml", 2,
       "library_nine_degrees.yaml"},
      // Hangs and runaway memory
      {"map_image_is_dev_zero", "map --svg {out} --map {dir}/map_image_dev_zero.yaml", 2, "/dev/zero", true},
      {"trajectory_request_is_dev_zero", "trajectory --out {out} --request /dev/zero", 2, "/dev/zero", true},
      {"map_is_dev_zero", "map --svg {out} --map /dev/zero", 2, "/dev/zero", true},
      {"trajectory_tiny_lean_limit", req + "{dir}/tiny_lean_limit.yaml", 2, "--dt", true},
      {"recover_long_duration", "recover --out {out} --lean-deg 0,0 --velocity 0.5,0 --duration 1e5", 2, "--duration",
       true},
      {"trajectory_auto_time_far", req + "{dir}/auto_far.yaml", 2, "--dt", true},
      {"trajectory_tiny_dt", req + "{src}/config/requests/rest_to_rest.yaml --dt 1e-7", 2, "--dt", true},
      {"simulate_huge_delay", "simulate --out {out} --trajectory {good_csv} --control-delay-steps 100000000", 2,
       "--control-delay-steps", true},
      {"simulate_huge_control_rate", "simulate --out {out} --trajectory {good_csv} --robot {dir}/robot_fast_rate.yaml",
       2, "robot_fast_rate.yaml", true},
      // Wrong answers: the message names the real cause
      {"trajectory_robot_too_light", req + "{src}/config/requests/rest_to_rest.yaml --robot {dir}/robot_light.yaml", 2,
       "robot_light.yaml"},
      {"recover_absurd_velocity", "recover --out {out} --lean-deg 0,0 --velocity 1e6,0", 2, "--velocity"},
      {"trajectory_speed_limit_binds", req + "{dir}/fast_ends.yaml", 1, "speed limit"},
      {"trajectory_limits_in_degrees",
       req + "{src}/config/requests/rest_to_rest.yaml --robot {dir}/robot_limits_deg.yaml", 2,
       "emergency_lean_limit_deg"},
      // Accepted without a word before
      {"trajectory_duplicate_key", req + "{dir}/duplicate_key.yaml", 2, "appears twice"},
      {"trajectory_auto_time_later_t", req + "{dir}/auto_later_t.yaml", 2, "keyframes[1].t"},
      {"simulate_push_before_start", "simulate --out {out} --trajectory {good_csv} --push -1,0.1,0", 2, "--push"},
      {"simulate_push_after_end", "simulate --out {out} --trajectory {good_csv} --push 100,0.1,0", 2, "--push"},
      {"run_push_before_start", "run --out-dir {out} --push -1,0.1,0", 2, "--push"},
      {"map_resolution_with_yaml", "map --svg {out} --map {map} --resolution 0.1", 2, "--resolution"},
      {"map_height_band_with_yaml", "map --svg {out} --map {map} --height-band 0,1", 2, "--height-band"},
      {"map_origin_two_numbers", "map --svg {out} --map {dir}/map_two_number_origin.yaml", 2, "origin"},
      {"map_negate_two", "map --svg {out} --map {dir}/map_negate_two.yaml", 2, "negate"},
      {"map_moving_ai_not_octile", "map --svg {out} --map {dir}/tile.map", 2, "tile.map"},
      {"misspelt_command", "plna --out {out}", 2, "plna"},
  };
}

void PrintTo(const BadCase& c, std::ostream* os) { *os << c.name << ": flatnav " << c.args; }

class BadInputTable : public ::testing::TestWithParam<BadCase> {};

bool sanitized() {
#if defined(__SANITIZE_ADDRESS__)
  return true;
#else
  return false;
#endif
}

TEST_P(BadInputTable, ExitsWithOneLineNamingTheCauseAndWritesNothing) {
  const BadCase& c = GetParam();
  const fs::path out = work_dir() / ("out_" + c.name);
  fs::remove_all(out);
  static const fs::path good_csv = [] {
    const fs::path p = work_dir() / "good.csv";
    flatnav("trajectory --request " FLATNAV_SOURCE_DIR "/config/requests/rest_to_rest.yaml --out " + p.string());
    return p;
  }();
  std::string args = expand(c.args, "{dir}", bad_files().string());
  args = expand(args, "{out}", out.string());
  args = expand(args, "{map}", FLATNAV_SOURCE_DIR "/config/maps/depot.yaml");
  args = expand(args, "{src}", FLATNAV_SOURCE_DIR);
  args = expand(args, "{good_csv}", good_csv.string());
  const auto begin = std::chrono::steady_clock::now();
  const CliRun r = flatnav(args);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - begin).count();
  EXPECT_EQ(r.exit_code, c.exit_code) << args << "\n" << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_NE(r.err.find(c.names), std::string::npos) << "stderr should name '" << c.names << "': " << r.err;
  EXPECT_FALSE(fs::exists(out)) << "partial output " << out;
  if (c.memory) {
    rusage children{};
    getrusage(RUSAGE_CHILDREN, &children);  // the largest child this test process waited for
    EXPECT_LT(children.ru_maxrss / 1024.0, 200.0) << "peak resident MB of " << args;
  }
  // A guard against hangs, not a timing: refusals take 0.01-0.9 s (the slowest reads a library and a
  // map first), and a loaded 2-core machine running ctest -j2 took 1.06 s for that one.
  if (!sanitized()) {
    EXPECT_LT(seconds, 5.0) << args;
  }
}

INSTANTIATE_TEST_SUITE_P(EveryCommand, BadInputTable, ::testing::ValuesIn(table()),
                         [](const auto& info) { return info.param.name; });

}  // namespace
}  // namespace flatnav
