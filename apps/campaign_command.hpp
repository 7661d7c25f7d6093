#pragma once
// `flatnav campaign`: the closed-loop campaign. Seeded random trips over several maps, each planned,
// executed in the simulated ballbot with re-planning and pushes, and checked from the log against the
// map, once per controller on the same trips. Runs on every core with a progress bar on a terminal,
// prints one line per map and controller, and writes campaign.json (p50 / p99 / max per controller)
// and campaign.svg (histograms of executed minus planned lean, tracking error, pushed lean, re-plan
// time and trip duration, one colour per controller).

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
};

/// Runs the campaign, printing to stdout (the progress bar to stderr). 0 when every trip of every
/// controller arrives without a fall or a contact, 1 otherwise; bad input throws InputError.
[[nodiscard]] int run_campaign(const CampaignCommandOptions& options);

}  // namespace flatnav::apps
