#pragma once
// Helpers every command shares: finding bundled files, parsing and checking option values.

#include <filesystem>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "flatnav/io/input_checks.hpp"
#include "flatnav/maps/occupancy_grid.hpp"
#include "flatnav/primitives/lattice.hpp"
#include "flatnav/primitives/robot.hpp"
#include "flatnav/sim/simulator.hpp"

namespace flatnav::apps {

// The value checks the Python module shares (io/input_checks.hpp).
using io::kMaxSamples;
using io::require_non_negative;
using io::require_on_map;
using io::require_positive;
using io::require_sample_count;

/// "cascaded", "inverse-dynamics", "lqr" or "feedforward"; InputError naming --controller otherwise.
[[nodiscard]] inline ControllerKind parse_controller(const std::string& name) {
  return io::parse_controller(name, "--controller");
}

/// A file shipped with flatnav (e.g. "maps/depot.yaml" of config/): next to an installed executable
/// (../share/flatnav/), else in the source tree it was built from. Empty when neither exists.
[[nodiscard]] std::string bundled_file(const std::string& relative_path);

/// The threads a one-shot command builds a map's clearance field and writes its CSV on: every core
/// it may run on (it has no control thread to keep).
[[nodiscard]] int setup_threads();

/// InputError("--seed", ...) when a seed is given without IMU noise, which is all it seeds.
void require_seed_has_noise(const std::optional<unsigned>& seed, double imu_noise_deg);

/// Parses "A,B" into two finite numbers; InputError naming `option` otherwise.
[[nodiscard]] std::pair<double, double> parse_pair(const std::string& text, const std::string& option);

/// InputError naming `option` unless the planner can take the grid with a lattice of
/// `resolution_m` (flatnav/planner/planning_map.hpp, extent_problem).
void require_plannable_extent(const OccupancyGrid& grid, double resolution_m, const std::string& option);

/// An --out-dir before any work: a writable folder, or one that can be created below a writable one.
/// Throws InputError naming --out-dir and the value as the user gave it.
void check_out_folder(const std::filesystem::path& dir, const std::string& option_value);

/// "T,VX,VY": a push at T s adding (VX, VY) m/s; InputError naming --push otherwise.
[[nodiscard]] Push parse_push(const std::string& text);

}  // namespace flatnav::apps
