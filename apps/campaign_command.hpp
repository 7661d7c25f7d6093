#pragma once
// `flatnav campaign`: the closed-loop campaign (campaigns/). Seeded random trips over several maps,
// each planned, executed in the simulated ballbot with re-planning and pushes, and checked from the
// log against the map, once per controller on the same trips. Runs on every core with a progress bar
// on a terminal, prints one line per map and controller, and writes campaign.json (p50 / p99 / max
// per controller) and campaign.svg. With --shard K/N it runs only the K-th of N disjoint parts and
// writes that shard's trips (shard-K-of-N.json); --merge reads a whole set of shards and writes the
// campaign's summary and picture, as the unsharded run would.

#include <algorithm>
#include <string>
#include <thread>
#include <vector>

namespace flatnav::apps {

struct CampaignCommandOptions {
  int trips = 1000;  ///< Per controller, spread over the maps.
  unsigned seed = 7;
  std::vector<std::string> controllers{"cascaded", "lqr", "inverse-dynamics"};
  std::vector<std::string> maps;  ///< map_server YAML files; empty: the bundled depot and the test maps.
  int rooms = 1;                  ///< Generated rooms with doors added to the maps.
  int jobs = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  std::string out_dir = "out/campaign";
  std::string robot_path;
  std::string shard;               ///< "K/N"; empty: the whole campaign.
  std::vector<std::string> merge;  ///< Shard files to merge instead of running trips.
};

/// Runs the campaign (or a shard, or a merge), printing to stdout (the progress bar to stderr). 0
/// when every trip of every controller arrives without a fall or a contact (a shard: when it ran), 1
/// otherwise; bad input throws InputError.
[[nodiscard]] int run_campaign(const CampaignCommandOptions& options);

}  // namespace flatnav::apps
