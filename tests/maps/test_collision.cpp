#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "flatnav/maps/collision.hpp"
#include "flatnav/primitives/time_scaling.hpp"
#include "flatnav/primitives/trajectory_sampling.hpp"
#include "maps_test_support.hpp"

namespace flatnav {
namespace {

const FlatConstants kCmu = flat_constants(RobotModel{});

Chain rest_to_rest(double x0, double y0, double x1, double y1, double duration_s) {
  const Keyframe from{0.0, {KeyframeAxis{x0, 0.0, 0.0, 0.0, 0.0}, KeyframeAxis{y0, 0.0, 0.0, 0.0, 0.0}}};
  const Keyframe to{duration_s, {KeyframeAxis{x1, 0.0, 0.0, 0.0, 0.0}, KeyframeAxis{y1, 0.0, 0.0, 0.0, 0.0}}};
  const std::vector<Keyframe> keyframes{from, to};
  return solve_chain(kCmu, keyframes).chain;
}

/// 10 m x 4 m at 5 cm with a one-cell wall across at x = 6 m.
OccupancyGrid walled_room() {
  OccupancyGrid g = test::free_grid(200, 80, 0.05);
  for (int iy = 0; iy < 80; ++iy) g.at(120, iy) = Cell::kOccupied;
  return g;
}

TEST(Collision, BernsteinBoundHoldsEverywhere) {
  std::mt19937 rng(3);
  std::normal_distribution<double> n(0.0, 1.0);
  for (int trial = 0; trial < 50; ++trial) {
    std::array<double, kNumCoefficients> c;
    for (double& v : c) v = n(rng);
    const double bound = bernstein_abs_bound(c);
    for (int i = 0; i <= 1000; ++i) {
      const double s = i / 1000.0;
      double value = 0.0;
      for (int k = kNumCoefficients - 1; k >= 0; --k) value = value * s + c[k];
      ASSERT_LE(std::abs(value), bound + 1e-12);
    }
  }
}

TEST(Collision, SpeedBoundIsAboveTheSampledSpeed) {
  const Chain chain = rest_to_rest(1, 1, 4, 2, 4.0);
  const double bound = speed_bound_mps(chain.segments[0], kCmu);
  EXPECT_GE(bound, max_speed_mps(chain.segments[0], kCmu));
  EXPECT_LE(bound, 3.0 * max_speed_mps(chain.segments[0], kCmu));  // and not uselessly loose
}

TEST(Collision, EachPieceOfAPreparedSegmentBoundsTheDistanceCoveredThereTighterThanTheWholeSegmentsBound) {
  const PlanarSegment segment = rest_to_rest(0.0, 0.0, 1.5, 0.4, 3.0).segments.front();
  const PreparedSegment prepared = prepare_segment(segment, kCmu);
  const double duration_s = segment.duration_s();
  double charged_m = 0.0;  // what the walk may assume the whole segment covers
  for (int i = 0; i < kSpeedPieces; ++i) {
    const double piece_bound_m = 1.0 / prepared.units_per_metre[i];  // per unit of the segment's clock
    for (int j = 0; j <= 200; ++j) {
      const double t_s = (i + j / 200.0) / kSpeedPieces * duration_s;
      const PlanarState state = segment_state(kCmu, segment, t_s);
      ASSERT_LE(std::hypot(state.x.v_mps, state.y.v_mps) * duration_s, piece_bound_m + 1e-12) << t_s;
    }
    charged_m += piece_bound_m / kSpeedPieces;
  }
  // A rest-to-rest move is slow at its ends, and a piece's Bernstein bound is tighter than the whole
  // segment's: the pieces charge less than half what the one bound does, and stay within twice the
  // straight move's own length (which a rest-to-rest nonic covers without turning).
  EXPECT_LT(charged_m, 0.5 * speed_bound_mps(segment, kCmu) * duration_s);
  EXPECT_LT(charged_m, 2.0 * std::hypot(1.5, 0.4));
}

TEST(Collision, FreeMotionIsCollisionFreeWithItsMinimumClearance) {
  const ClearanceField field(walled_room());
  const CollisionReport r = check_collision(field, rest_to_rest(1, 2, 4, 2, 5.0), kCmu, 0.25);
  EXPECT_TRUE(r.collision_free);
  // Closest at the start: 1 m from the map's left edge, less the radius and at most the bound's slack.
  EXPECT_LE(r.min_clearance_m, 1.0 - 0.25);
  EXPECT_GE(r.min_clearance_m, 1.0 - 0.25 - 0.05 * (0.5 * M_SQRT2 + M_SQRT1_2));
  EXPECT_NEAR(r.min_clearance_time_s, 0.0, 0.5);
  EXPECT_GT(r.steps, 2);
}

TEST(Collision, AThinWallIsNeverJumped) {
  // Fast enough that a 0.1 s sampler would step over the 5 cm wall.
  const ClearanceField field(walled_room());
  const Chain chain = rest_to_rest(1, 2, 9, 2, 3.0);
  const CollisionReport r = check_collision(field, chain, kCmu, 0.25);
  ASSERT_FALSE(r.collision_free);
  // Contact is when the footprint reaches the wall's face at x = 6.0 - 0.25 (less the bound's slack).
  double t_true = 0.0;
  for (double t = 0.0; t <= 3.0; t += 1e-4) {
    if (from_flat(kCmu, chain.segments[0].x.jet(t)).x_m + 0.25 >= 6.0) {
      t_true = t;
      break;
    }
  }
  EXPECT_LE(r.first_contact_s, t_true);
  const double x_at_contact = from_flat(kCmu, chain.segments[0].x.jet(r.first_contact_s)).x_m;
  EXPECT_GT(x_at_contact, 6.0 - 0.25 - 2 * 0.05 - 0.01);  // within the clearance bound's slack of the wall
}

TEST(Collision, ChainsAreCheckedAcrossSegmentsAndLeavingTheMapIsContact) {
  const ClearanceField field(walled_room());
  const std::vector<Keyframe> keyframes{
      {0.0, {KeyframeAxis{1.0, 0.0, 0.0, 0.0, 0.0}, KeyframeAxis{1.0, 0.0, 0.0, 0.0, 0.0}}},
      {3.0,
       {KeyframeAxis{3.0, std::nullopt, std::nullopt, std::nullopt, std::nullopt},
        KeyframeAxis{2.0, std::nullopt, std::nullopt, std::nullopt, std::nullopt}}},
      {6.0, {KeyframeAxis{4.0, 0.0, 0.0, 0.0, 0.0}, KeyframeAxis{5.0, 0.0, 0.0, 0.0, 0.0}}}};  // y = 5: off the map
  const Chain chain = solve_chain(kCmu, keyframes).chain;
  const CollisionReport r = check_collision(field, chain, kCmu, 0.25);
  ASSERT_FALSE(r.collision_free);
  EXPECT_GT(r.first_contact_s, 3.0);  // in the second segment
  EXPECT_GT(from_flat(kCmu, chain.segments[1].y.jet(r.first_contact_s - 3.0)).x_m, 4.0 - 0.25 - 0.2);
}

TEST(Collision, APreparedSegmentMovedByAnOffsetIsCheckedAsTheMovedSegment) {
  // The lattice tries each primitive from every cell: prepared once at the origin, moved by (dx, dy).
  const ClearanceField field(walled_room());
  const PlanarSegment at_origin = rest_to_rest(0.0, 0.0, 1.5, 0.4, 3.0).segments.front();
  const PreparedSegment prepared = prepare_segment(at_origin, kCmu);
  int contacts = 0;
  for (const std::array<double, 2> offset :
       {std::array<double, 2>{1.0, 1.0}, {4.2, 2.0}, {5.0, 0.1}, {4.6, 3.5}, {8.0, 2.0}}) {
    const Chain moved = rest_to_rest(offset[0], offset[1], offset[0] + 1.5, offset[1] + 0.4, 3.0);
    const CollisionReport want = check_collision(field, moved, kCmu, 0.25);
    const CollisionReport got = check_collision(field, prepared, offset[0], offset[1], 0.25);
    ASSERT_EQ(got.collision_free, want.collision_free) << offset[0] << "," << offset[1];
    // The same instants up to rounding (the moved chain is solved anew); a lower bound that rounding
    // puts in the next cell may step differently, by less than a cell.
    if (want.collision_free) {
      EXPECT_NEAR(got.min_clearance_m, want.min_clearance_m, field.resolution_m());
    } else {
      EXPECT_NEAR(got.first_contact_s, want.first_contact_s, 0.05);
      ++contacts;
    }
  }
  EXPECT_GE(contacts, 2);  // the offsets across the wall and past the map edge do touch
}

}  // namespace
}  // namespace flatnav
