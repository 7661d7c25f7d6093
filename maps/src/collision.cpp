#include "flatnav/maps/collision.hpp"

#include <algorithm>
#include <array>
#include <cmath>

#include "flatnav/primitives/detail/bernstein.hpp"

namespace flatnav {
namespace {

/// Ball position of both axes as unit-time polynomials: (r/lambda1)(S + (lambda1 - lambda2) S''/g).
PlanarPolynomial position_curve(const PlanarSegment& segment, const FlatConstants& k) {
  const double t = segment.duration_s();
  const double to_x = k.radius_m / k.lambda1;
  const double lean = to_x * (k.lambda1 - k.lambda2) / (k.gravity_mps2 * t * t);
  PlanarPolynomial curve;
  for (auto [c, out] : {std::pair{&segment.x.coefficients, &curve.x}, std::pair{&segment.y.coefficients, &curve.y}}) {
    for (int i = 0; i < kNumCoefficients; ++i) (*out)[i] = to_x * (*c)[i];
    for (int i = 2; i < kNumCoefficients; ++i) (*out)[i - 2] += lean * i * (i - 1) * (*c)[i];
  }
  return curve;
}

double horner(const std::array<double, kNumCoefficients>& c, double s) {
  double value = c[kNumCoefficients - 1];
  for (int i = kNumCoefficients - 2; i >= 0; --i) value = value * s + c[i];
  return value;
}

}  // namespace

double bernstein_abs_bound(const std::array<double, kNumCoefficients>& a) {
  double bound = 0.0;
  for (const double b : detail::to_bernstein<kNumCoefficients - 1>(a)) bound = std::max(bound, std::abs(b));
  return bound;
}

double speed_bound_mps(const PlanarSegment& segment, const FlatConstants& k) {
  const PlanarPolynomial v = velocity_curve(segment, k);
  return std::hypot(bernstein_abs_bound(v.x), bernstein_abs_bound(v.y));
}

PreparedSegment prepare_segment(const PlanarSegment& segment, const FlatConstants& k) {
  return {position_curve(segment, k), segment.duration_s(), std::max(speed_bound_mps(segment, k), 1e-9)};
}

namespace {

/// Walks one prepared segment, moved by (dx, dy), whose clock starts at start_s; false at the first contact.
bool walk_segment(const ClearanceField& field, const PreparedSegment& segment, double dx_m, double dy_m,
                  double footprint_radius_m, double tolerance_m, double start_s, CollisionReport& report) {
  const double search_m = footprint_radius_m + std::max(tolerance_m, field.resolution_m());
  // Reciprocals: the walk is a chain of dependent steps, and a division would sit on it twice.
  const double per_duration = 1.0 / segment.duration_s, per_speed = 1.0 / segment.speed_bound_mps;
  double t_s = 0.0;
  while (true) {
    const double s = t_s * per_duration;
    const double x = horner(segment.position.x, s) + dx_m, y = horner(segment.position.y, s) + dy_m;
    // The cheap lower bound while it proves the footprint clear; the exact clearance where it cannot
    // (and when the upper bound already shows contact, that is the answer too).
    const double bound = field.clearance_lower_bound_m(x, y) - footprint_radius_m;
    double clearance = bound;
    if (bound <= tolerance_m) {
      const double upper = field.clearance_upper_bound_m(x, y) - footprint_radius_m;
      clearance = upper <= tolerance_m ? upper : field.clearance_m(x, y, search_m) - footprint_radius_m;
    }
    ++report.steps;
    if (clearance < report.min_clearance_m) {
      report.min_clearance_m = clearance;
      report.min_clearance_time_s = start_s + t_s;
    }
    if (clearance <= tolerance_m) {
      report.collision_free = false;
      report.first_contact_s = start_s + t_s;
      return false;
    }
    if (t_s >= segment.duration_s) return true;
    // Within clearance / speed the footprint cannot reach anything.
    t_s = std::min(segment.duration_s, t_s + clearance * per_speed);
  }
}

}  // namespace

CollisionReport check_collision(const ClearanceField& field, const PreparedSegment& segment, double dx_m, double dy_m,
                                double footprint_radius_m, double tolerance_m) {
  CollisionReport report;
  report.min_clearance_m = std::numeric_limits<double>::infinity();
  (void)walk_segment(field, segment, dx_m, dy_m, footprint_radius_m, tolerance_m, 0.0, report);
  return report;
}

CollisionReport check_collision(const ClearanceField& field, const Chain& chain, const FlatConstants& k,
                                double footprint_radius_m, double tolerance_m) {
  CollisionReport report;
  report.min_clearance_m = std::numeric_limits<double>::infinity();
  double segment_start_s = chain.start_time_s;
  for (const PlanarSegment& segment : chain.segments) {
    if (!walk_segment(field, prepare_segment(segment, k), 0.0, 0.0, footprint_radius_m, tolerance_m, segment_start_s,
                      report)) {
      return report;
    }
    segment_start_s += segment.duration_s();
  }
  return report;
}

}  // namespace flatnav
