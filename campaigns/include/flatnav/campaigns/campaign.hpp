#pragma once
// The closed-loop campaign as a library: what a campaign is (CampaignSpec), one shard of it run
// (CampaignShardResult), shards written and read losslessly, and the merge of a whole set of shards
// into the campaign's summary and picture. A campaign run whole is the merge of its one shard, so
// any split gives the same summary but for the figures of the wall clock (campaign_timing_keys).

#include <cstddef>
#include <string>
#include <vector>

#include "flatnav/maps/occupancy_grid.hpp"
#include "flatnav/nav/navigator.hpp"
#include "flatnav/trips/random_trips.hpp"

namespace flatnav {

/// What decides a campaign's trips: every shard of one campaign has the same spec.
struct CampaignSpec {
  int trips = 1000;  ///< Per controller, spread over the maps.
  unsigned seed = 7;
  std::vector<std::string> controllers{"cascaded", "lqr", "inverse-dynamics"};
  std::vector<std::string> maps;  ///< map_server YAML files.
  int rooms = 1;                  ///< Generated rooms with doors added to the maps.
  std::string robot_path;         ///< Empty: the CMU ballbot.
};

/// Shard `index` of `count` (1-based): the trip units u (a trip of one controller, with the unpushed
/// twin of a pushed trip) with u % count == index - 1. One shard of one is the whole campaign.
struct CampaignShard {
  int index = 1;
  int count = 1;
};

/// What one trip did, reduced to the campaign's figures.
struct TripRecord {
  long job = 0;  ///< Its place in the campaign's job list (the same in every split).
  int map = 0, controller = 0;
  TripSpec spec;
  bool planned = false, pushed = false, reached = false, fell = false, collided = false;
  bool twin = false;  ///< A pushed trip's spec run without its pushes: only to measure the time a push cost.
  int stops = 0;      ///< Times it came to rest on a stop (no moving plan), and why (the reasons).
  std::vector<std::string> stop_reasons;
  double unpushed_duration_s = 0.0;  ///< Pushed trips: the twin's duration (set by the merge).
  double max_lean_deg = 0.0, lean_over_plan_deg = 0.0, tracking_cm = 0.0, duration_s = 0.0, saturated_s = 0.0;
  double min_clearance_cm = 0.0;  ///< Of the executed footprint.
  std::vector<double> replan_ms, search_ms, moving_search_ms;
  [[nodiscard]] bool ok() const { return planned && reached && !fell && !collided; }
};

/// A shard, run: its trips' records and what the merge needs to check and summarize them.
struct CampaignShardResult {
  CampaignSpec spec;
  CampaignShard shard;
  long total_jobs = 0;  ///< Of the whole campaign.
  std::vector<std::string> map_names, map_sources;
  std::vector<TripRecord> records;       ///< This shard's, in job order.
  std::vector<StepTimes> control_steps;  ///< Per controller.
  double wall_s = 0.0;
  int threads = 1;
};

/// Runs one shard on `threads` threads (a progress bar on stderr when `progress`). Throws InputError
/// (naming the CLI's option) on a bad spec or shard, a map it cannot read or a robot without an LQR design.
[[nodiscard]] CampaignShardResult run_campaign_shard(const CampaignSpec& spec, const CampaignShard& shard, int threads,
                                                     bool progress);

/// A shard as text (YAML), every number round-tripping exactly, and back; the reader throws
/// InputError naming `source` on anything else.
[[nodiscard]] std::string shard_to_text(const CampaignShardResult& shard);
[[nodiscard]] CampaignShardResult shard_from_text(const std::string& text, const std::string& source);
/// shard_from_text of a file; InputError when it is missing, unreadable or not a regular file.
[[nodiscard]] CampaignShardResult read_shard(const std::string& path);

/// The merge's answer: the summary (one JSON line), the picture (SVG), a line per map and controller,
/// the failed trips as `flatnav run` replays, and throughput.
struct CampaignReport {
  std::string json, svg;
  std::vector<std::string> lines, failures;
  bool all_ok = false;  ///< Every trip of every controller arrived without a fall or a contact.
  long jobs = 0;
  double wall_s = 0.0;            ///< The longest shard's.
  int threads = 0;                ///< The shards' together.
  double trips_per_core_s = 0.0;  ///< Trips (twins included) over the shards' summed wall time x threads.
};

/// Merges a whole set of shards of one campaign (in any order); InputError when they are of different
/// campaigns, or some shard is missing or repeated.
[[nodiscard]] CampaignReport merge_campaign(const std::vector<CampaignShardResult>& shards);

/// The summary's keys that hold wall-clock figures (re-plan and search times, control-step times,
/// wall_s, jobs): they differ from run to run; every other figure is the same however a campaign is split.
[[nodiscard]] std::vector<std::string> campaign_timing_keys();

}  // namespace flatnav
