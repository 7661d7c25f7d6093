#pragma once
// Continuous collision checking of flat-output trajectories against a
// clearance field. Not sampling at a fixed step: from each checked instant the
// next is as far ahead as the robot can travel within its remaining clearance
// at guaranteed speed bounds (Bernstein bounds on the ball velocity over each
// piece of the segment), so no obstacle, however thin, can be jumped.

#include "flatnav/maps/clearance.hpp"
#include "flatnav/primitives/chain.hpp"

namespace flatnav {

struct CollisionReport {
  bool collision_free = true;
  double first_contact_s = 0.0;  ///< Time (chain clock) of the first contact; valid when !collision_free.
  double min_clearance_m = 0.0;  ///< Smallest footprint clearance seen (distance to the nearest blocking cell less
                                 ///< the radius: exact within a cell of contact, a lower bound farther out), m.
  double min_clearance_time_s = 0.0;
  long steps = 0;  ///< Instants checked.
};

/// A guaranteed upper bound on |(vx, vy)| of the ball over a segment, m/s.
[[nodiscard]] double speed_bound_mps(const PlanarSegment& segment, const FlatConstants& k);

/// Bound on |p(s)| over [0, 1] of a polynomial from its Bernstein coefficients (convex hull property).
[[nodiscard]] double bernstein_abs_bound(const std::array<double, kNumCoefficients>& monomial);

/// How many equal pieces of its clock a prepared segment's speed is bounded over, each on its own:
/// Bernstein bounds tighten as the interval shrinks, and a slow start or end is not charged the
/// segment's top speed. The walk's steps are inversely proportional to the bound.
inline constexpr int kSpeedPieces = 8;

/// A segment's ball path prepared once for many checks at different offsets (a lattice primitive tried
/// from every cell): its position polynomials on unit time, and per piece of its clock the least
/// clock the ball can take to cover a metre there: the reciprocal of a guaranteed bound on the distance
/// it covers per unit of that clock (the piece's speed bound x duration). Reciprocals, because the
/// walk multiplies by them in its chain of dependent steps.
struct PreparedSegment {
  PlanarPolynomial position;
  double duration_s = 0.0;
  std::array<double, kSpeedPieces> units_per_metre{};  ///< Finite (a still piece's bound has a tiny floor).
};

[[nodiscard]] PreparedSegment prepare_segment(const PlanarSegment& segment, const FlatConstants& k);

/// The same check as for a chain, of one prepared segment moved by (dx_m, dy_m), on its own clock.
[[nodiscard]] CollisionReport check_collision(const ClearanceField& field, const PreparedSegment& segment, double dx_m,
                                              double dy_m, double footprint_radius_m, double tolerance_m = 1e-3);

/// Checks the round footprint along the whole chain. A point counts as contact
/// when its exact clearance is within `tolerance_m` of the radius.
[[nodiscard]] CollisionReport check_collision(const ClearanceField& field, const Chain& chain, const FlatConstants& k,
                                              double footprint_radius_m, double tolerance_m = 1e-3);

}  // namespace flatnav
