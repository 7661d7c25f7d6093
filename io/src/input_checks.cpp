#include "flatnav/io/input_checks.hpp"

#include <cmath>
#include <cstdio>

#include "flatnav/io/input_error.hpp"

namespace flatnav::io {

void require_positive(const std::string& source, double value) {
  if (!std::isfinite(value) || value <= 0.0) throw InputError(source, "must be a positive finite number");
}

void require_non_negative(const std::string& source, double value) {
  if (!std::isfinite(value) || value < 0.0) throw InputError(source, "must be a finite number >= 0");
}

void require_on_map(const OccupancyGrid& grid, double x_m, double y_m, const std::string& source) {
  const double x1 = grid.origin_x_m + grid.width * grid.resolution_m,
               y1 = grid.origin_y_m + grid.height * grid.resolution_m;
  if (!(x_m >= grid.origin_x_m && x_m <= x1 && y_m >= grid.origin_y_m && y_m <= y1)) {
    char bounds[160];
    std::snprintf(bounds, sizeof bounds, "is outside the map (x %.6g to %.6g, y %.6g to %.6g)", grid.origin_x_m, x1,
                  grid.origin_y_m, y1);
    throw InputError(source, bounds);
  }
}

void require_sample_count(const std::string& source, double duration_s, double dt_s) {
  const double samples = duration_s / dt_s;
  if (!(samples <= kMaxSamples)) {
    char text[200];
    std::snprintf(text, sizeof text,
                  "the result would last %.6g s, %.3g samples at %.6g s each: the limit is %.0f samples", duration_s,
                  samples, dt_s, kMaxSamples);
    throw InputError(source, text);
  }
}

ControllerKind parse_controller(const std::string& name, const std::string& source) {
  if (name == "cascaded") return ControllerKind::kCascaded;
  if (name == "inverse-dynamics") return ControllerKind::kInverseDynamics;
  if (name == "feedforward") return ControllerKind::kFeedforward;
  if (name == "lqr") return ControllerKind::kLqr;
  throw InputError(source, "must be cascaded, inverse-dynamics, lqr or feedforward, not '" + name + "'");
}

}  // namespace flatnav::io
