#include "campaign_command.hpp"

#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

#include "common.hpp"
#include "flatnav/campaigns/campaign.hpp"
#include "flatnav/io/input_error.hpp"
#include "flatnav/io/output_files.hpp"

namespace flatnav::apps {
namespace {

/// The maps of a campaign given none: the bundled depot, and the test maps where the source tree is.
std::vector<std::string> default_maps() {
  std::vector<std::string> paths{bundled_file("maps/depot.yaml")};
  for (const char* name : {"warehouse.yaml", "100by100_15.yaml"}) {
    const std::string path = std::string(FLATNAV_SOURCE_DIR "/tests/data/maps/") + name;
    if (std::filesystem::exists(path)) paths.push_back(path);
  }
  return paths;
}

CampaignShard parse_shard(const std::string& text) {
  std::istringstream in(text);
  CampaignShard shard;
  char slash = 0;
  in >> shard.index >> slash >> shard.count;
  if (in.fail() || slash != '/' || !(in >> std::ws).eof() || shard.count < 1 || shard.index < 1 ||
      shard.index > shard.count || shard.count > 100'000)
    throw InputError("--shard", "expected K/N with 1 <= K <= N <= 100000, got '" + text + "'");
  return shard;
}

/// The output folder, before any trip: one `flatnav run` would accept, whose files can be replaced.
void check_out_dir(const std::filesystem::path& dir, const std::vector<std::string>& files,
                   const std::string& option_value) {
  check_out_folder(dir, option_value);
  std::vector<io::OutputPath> outputs;
  for (const std::string& f : files) outputs.push_back({"--out-dir", f});
  if (std::filesystem::is_directory(dir)) io::check_outputs(outputs, {});
}

void create_dir(const std::filesystem::path& dir, const std::string& option_value) {
  std::error_code error;
  std::filesystem::create_directories(dir, error);
  if (error) throw InputError("--out-dir", option_value + ": cannot create the folder: " + error.message());
}

int write_report(const CampaignReport& report, const std::filesystem::path& dir, const std::string& option_value) {
  for (const std::string& line : report.lines) std::printf("%s\n", line.c_str());
  for (const std::string& line : report.failures) std::fprintf(stderr, "%s\n", line.c_str());
  const std::string json_path = (dir / "campaign.json").string(), svg_path = (dir / "campaign.svg").string();
  create_dir(dir, option_value);
  io::OutputSet files;
  files.add_text(json_path, report.json + "\n");
  files.add_text(svg_path, report.svg);
  files.commit();
  std::printf("%ld trips in %.0f s on %d threads (%.2f trips a second a core); wrote %s and %s\n", report.jobs,
              report.wall_s, report.threads, report.trips_per_core_s, json_path.c_str(), svg_path.c_str());
  return report.all_ok ? 0 : 1;
}

}  // namespace

int run_campaign(const CampaignCommandOptions& args) {
  const std::filesystem::path dir(args.out_dir);
  if (!args.merge.empty()) {
    if (!args.shard.empty()) throw InputError("--merge", "merges shards: leave --shard out");
    check_out_dir(dir, {(dir / "campaign.json").string(), (dir / "campaign.svg").string()}, args.out_dir);
    std::vector<CampaignShardResult> shards;
    for (const std::string& path : args.merge) shards.push_back(read_shard(path));
    return write_report(merge_campaign(shards), dir, args.out_dir);
  }
  CampaignSpec spec;
  spec.trips = args.trips, spec.seed = args.seed, spec.controllers = args.controllers;
  spec.maps = args.maps.empty() ? default_maps() : args.maps;
  spec.rooms = args.rooms, spec.robot_path = args.robot_path;
  const CampaignShard shard = args.shard.empty() ? CampaignShard{} : parse_shard(args.shard);
  const std::string shard_path =
      (dir / ("shard-" + std::to_string(shard.index) + "-of-" + std::to_string(shard.count) + ".json")).string();
  if (args.shard.empty())
    check_out_dir(dir, {(dir / "campaign.json").string(), (dir / "campaign.svg").string()}, args.out_dir);
  else
    check_out_dir(dir, {shard_path}, args.out_dir);
  const CampaignShardResult result = run_campaign_shard(spec, shard, args.jobs, true);
  if (args.shard.empty()) return write_report(merge_campaign({result}), dir, args.out_dir);
  create_dir(dir, args.out_dir);
  io::OutputSet files;
  files.add_text(shard_path, shard_to_text(result));
  files.commit();
  std::printf("shard %d/%d: %zu of the campaign's %ld trips in %.0f s on %d threads; wrote %s\n", shard.index,
              shard.count, result.records.size(), result.total_jobs, result.wall_s, args.jobs, shard_path.c_str());
  return 0;
}

}  // namespace flatnav::apps
