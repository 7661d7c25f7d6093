#include "flatnav/trips/random_trips.hpp"

#include <cmath>
#include <random>

namespace flatnav {

std::vector<TripSpec> random_trips(const NavigationWorld& world, int count, unsigned seed, const CampaignOptions& o) {
  std::mt19937 rng(seed);
  const OccupancyGrid& g = world.grid();
  std::uniform_real_distribution<double> ux(g.origin_x_m, g.origin_x_m + g.width * g.resolution_m);
  std::uniform_real_distribution<double> uy(g.origin_y_m, g.origin_y_m + g.height * g.resolution_m);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const double radius = world.planning_radius_m() + o.min_clearance_m;
  auto random_free = [&] {
    for (;;) {
      const std::array<double, 2> p{ux(rng), uy(rng)};
      if (world.field().footprint_free(p[0], p[1], radius) && world.planning_map().component(p[0], p[1]) != 0) return p;
    }
  };
  std::vector<TripSpec> trips;
  for (int attempts = 0; static_cast<int>(trips.size()) < count && attempts < 1000 * count; ++attempts) {
    TripSpec trip{random_free(), random_free(), {}};
    const double d = std::hypot(trip.goal_m[0] - trip.start_m[0], trip.goal_m[1] - trip.start_m[1]);
    if (d < o.min_distance_m || d > o.max_distance_m) continue;
    if (world.planning_map().component(trip.start_m[0], trip.start_m[1]) !=
        world.planning_map().component(trip.goal_m[0], trip.goal_m[1]))
      continue;
    for (double p = o.push_probability; unit(rng) < p; p *= o.push_probability) {
      const double speed = 0.2 + (o.max_push_mps - 0.2) * unit(rng), heading = 2.0 * M_PI * unit(rng);
      trip.pushes.push_back({o.first_push_s + (o.push_window_s - o.first_push_s) * unit(rng), speed * std::cos(heading),
                             speed * std::sin(heading)});
    }
    trips.push_back(std::move(trip));
  }
  return trips;
}

}  // namespace flatnav
