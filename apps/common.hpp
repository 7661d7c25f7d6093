#pragma once
// Helpers every command shares: finding bundled files, parsing and checking option values.

#include <filesystem>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "flatnav/maps/occupancy_grid.hpp"
#include "flatnav/primitives/lattice.hpp"
#include "flatnav/primitives/robot.hpp"
#include "flatnav/sim/simulator.hpp"

namespace flatnav::apps {

/// A file shipped with flatnav (e.g. "maps/depot.yaml" of config/): next to an installed executable
/// (../share/flatnav/), else in the source tree it was built from. Empty when neither exists.
[[nodiscard]] std::string bundled_file(const std::string& relative_path);

/// InputError("--name", ...) unless value is finite and positive.
void require_positive(const std::string& option, double value);

/// InputError("--name", ...) unless value is finite and >= 0.
void require_non_negative(const std::string& option, double value);

/// InputError("--seed", ...) when a seed is given without IMU noise, which is all it seeds.
void require_seed_has_noise(const std::optional<unsigned>& seed, double imu_noise_deg);

/// Parses "A,B" into two finite numbers; InputError naming `option` otherwise.
[[nodiscard]] std::pair<double, double> parse_pair(const std::string& text, const std::string& option);

/// InputError naming `option` unless the planner can take the grid with a lattice of
/// `resolution_m` (flatnav/planner/planning_map.hpp, extent_problem).
void require_plannable_extent(const OccupancyGrid& grid, double resolution_m, const std::string& option);

/// InputError naming `option` unless (x, y) lies on the grid.
void require_on_map(const OccupancyGrid& grid, double x_m, double y_m, const std::string& option);

/// "cascaded", "inverse-dynamics" or "feedforward"; InputError naming --controller otherwise.
[[nodiscard]] ControllerKind parse_controller(const std::string& name);

/// An --out-dir before any work: a writable folder, or one that can be created below a writable one.
/// Throws InputError naming --out-dir and the value as the user gave it.
void check_out_folder(const std::filesystem::path& dir, const std::string& option_value);

/// "T,VX,VY": a push at T s adding (VX, VY) m/s; InputError naming --push otherwise.
[[nodiscard]] Push parse_push(const std::string& text);

/// The most samples (rows of a CSV, states of a log) any command makes: bounds time and memory.
inline constexpr double kMaxSamples = 1'000'000;

/// InputError naming `option` unless duration_s / dt_s samples stay within kMaxSamples.
void require_sample_count(const std::string& option, double duration_s, double dt_s);

}  // namespace flatnav::apps
