#pragma once
// Checks of values a user gives (on the command line, or through the Python module): each throws
// InputError naming the value's source, with the one-line problem the CLI prints.

#include <string>

#include "flatnav/maps/occupancy_grid.hpp"
#include "flatnav/sim/controllers.hpp"

namespace flatnav::io {

/// InputError(source, ...) unless value is finite and positive.
void require_positive(const std::string& source, double value);

/// InputError(source, ...) unless value is finite and >= 0.
void require_non_negative(const std::string& source, double value);

/// InputError(source, ...) unless (x, y) lies on the grid.
void require_on_map(const OccupancyGrid& grid, double x_m, double y_m, const std::string& source);

/// The most samples (rows of a CSV, states of a log) a result may have: bounds time and memory.
inline constexpr double kMaxSamples = 1'000'000;

/// InputError(source, ...) unless duration_s / dt_s samples stay within kMaxSamples.
void require_sample_count(const std::string& source, double duration_s, double dt_s);

/// "cascaded", "inverse-dynamics", "lqr" or "feedforward"; InputError(source, ...) otherwise.
[[nodiscard]] ControllerKind parse_controller(const std::string& name, const std::string& source);

}  // namespace flatnav::io
