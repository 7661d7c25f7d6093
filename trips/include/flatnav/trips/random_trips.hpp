#pragma once
// Seeded random trips for closed-loop campaigns (flatnav campaign, tests and benchmarks): start
// and goal in the same free-space component with room around them, some
// pushed, the way Nav2 runs its system tests.

#include <vector>

#include "flatnav/trips/trip.hpp"

namespace flatnav {

/// A trip of a randomized campaign.
struct TripSpec {
  std::array<double, 2> start_m{}, goal_m{};
  std::vector<Push> pushes;
};

struct CampaignOptions {
  double min_distance_m = 3.0;  ///< Start to goal, straight line.
  double max_distance_m = 40.0;
  double min_clearance_m = 0.5;   ///< Of the footprint plus tracking margin at start and goal: room
                                  ///< to absorb a push there.
  double push_probability = 0.5;  ///< Per trip: pushed once (and again with this probability squared).
  double max_push_mps = 0.5;      ///< Pushes are 0.2 m/s up to this, in a random direction.
  double first_push_s = 3.0;      ///< Pushes come between this and push_window_s.
  double push_window_s = 25.0;
};

/// `count` trips with start and goal in the same free-space component, seeded (same seed, same trips).
[[nodiscard]] std::vector<TripSpec> random_trips(const NavigationWorld& world, int count, unsigned seed,
                                                 const CampaignOptions& options = {});

}  // namespace flatnav
