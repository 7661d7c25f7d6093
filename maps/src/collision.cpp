#include "flatnav/maps/collision.hpp"

#include <algorithm>
#include <array>
#include <cmath>

#include "flatnav/primitives/detail/bernstein.hpp"
#include "flatnav/primitives/planar_extrema.hpp"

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

namespace {

constexpr int kDegree = kNumCoefficients - 1;

/// Per piece i of kSpeedPieces, the matrix from a polynomial's monomial coefficients on [0, 1] to the
/// Bernstein coefficients of its restriction to [i / n, (i + 1) / n] (reparametrized to [0, 1]):
/// the change of basis after the substitution s = (i + u) / n. Built at compile time.
using PieceMatrix = std::array<std::array<double, kDegree + 1>, kDegree + 1>;
constexpr std::array<PieceMatrix, kSpeedPieces> piece_matrices() {
  std::array<PieceMatrix, kSpeedPieces> out{};
  const double h = 1.0 / kSpeedPieces;
  for (int piece = 0; piece < kSpeedPieces; ++piece) {
    const double a = piece * h;
    // shift[k][m]: the u^k coefficient of (a + h u)^m = C(m, k) a^(m - k) h^k.
    PieceMatrix shift{};
    for (int m = 0; m <= kDegree; ++m) {
      for (int k = 0; k <= m; ++k) {
        double term = detail::binomial(m, k);
        for (int e = 0; e < m - k; ++e) term *= a;
        for (int e = 0; e < k; ++e) term *= h;
        shift[k][m] = term;
      }
    }
    for (int j = 0; j <= kDegree; ++j) {
      for (int m = 0; m <= kDegree; ++m) {
        double sum = 0.0;
        for (int k = 0; k <= j; ++k) sum += detail::kToBernstein<kDegree>[j][k] * shift[k][m];
        out[piece][j][m] = sum;
      }
    }
  }
  return out;
}
constexpr auto kPieceMatrices = piece_matrices();

/// The largest |Bernstein coefficient| of the polynomial on each piece: a bound on |p| there.
std::array<double, kSpeedPieces> piece_bounds(const std::array<double, kNumCoefficients>& monomial) {
  std::array<double, kSpeedPieces> bounds{};
  for (int piece = 0; piece < kSpeedPieces; ++piece) {
    for (int j = 0; j <= kDegree; ++j) {
      double b = 0.0;
      for (int m = 0; m <= kDegree; ++m) b += kPieceMatrices[piece][j][m] * monomial[m];
      bounds[piece] = std::max(bounds[piece], std::abs(b));
    }
  }
  return bounds;
}

}  // namespace

PreparedSegment prepare_segment(const PlanarSegment& segment, const FlatConstants& k) {
  PreparedSegment prepared{position_curve(segment, k), segment.duration_s(), {}};
  const PlanarPolynomial v = velocity_curve(segment, k);
  const auto x = piece_bounds(v.x), y = piece_bounds(v.y);
  for (int i = 0; i < kSpeedPieces; ++i) {
    const double speed_bound_mps = std::max(std::sqrt(x[i] * x[i] + y[i] * y[i]), 1e-9);
    prepared.units_per_metre[i] = 1.0 / (speed_bound_mps * prepared.duration_s);
  }
  return prepared;
}

namespace {

/// The latest clock (unit time, at most 1) up to which the footprint, from clock s, cannot cover
/// `clearance_m`: the pieces' bounds spent in turn. Past s always (to a piece's end at least, when
/// the clearance is positive).
double clear_until(const PreparedSegment& segment, double s, double clearance_m) {
  for (int i = std::min(static_cast<int>(s * kSpeedPieces), kSpeedPieces - 1); i < kSpeedPieces; ++i) {
    const double end = static_cast<double>(i + 1) / kSpeedPieces;
    const double reach = s + clearance_m * segment.units_per_metre[i];
    if (reach <= end) return reach;
    clearance_m -= (end - s) / segment.units_per_metre[i];  // at most once a piece
    s = end;
  }
  return 1.0;
}

/// Walks one prepared segment, moved by (dx, dy), whose clock starts at start_s; false at the first contact.
bool walk_segment(const ClearanceField& field, const PreparedSegment& segment, double dx_m, double dy_m,
                  double footprint_radius_m, double tolerance_m, double start_s, CollisionReport& report) {
  const double search_m = footprint_radius_m + std::max(tolerance_m, field.resolution_m());
  double s = 0.0;  // the segment's unit clock
  while (true) {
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
      report.min_clearance_time_s = start_s + s * segment.duration_s;
    }
    if (clearance <= tolerance_m) {
      report.collision_free = false;
      report.first_contact_s = start_s + s * segment.duration_s;
      return false;
    }
    if (s >= 1.0) return true;
    s = clear_until(segment, s, clearance);  // within the clearance the footprint cannot reach anything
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
