// Campaigns from Python: a campaign or one shard of it run, shards as text (what a cluster's workers
// send back), and the merge into the campaign's summary.

#include <pybind11/stl.h>

#include "bindings.hpp"
#include "flatnav/campaigns/campaign.hpp"

namespace flatnav::python {
namespace {

CampaignSpec spec_of(int trips, unsigned seed, const std::vector<std::string>& controllers,
                     const std::vector<std::string>& maps, int rooms, const std::string& robot) {
  CampaignSpec spec;
  spec.trips = trips, spec.seed = seed, spec.controllers = controllers, spec.maps = maps, spec.rooms = rooms;
  spec.robot_path = robot;
  return spec;
}

py::dict report_dict(const CampaignReport& r) {
  py::dict out;
  out["summary_json"] = r.json;
  out["svg"] = r.svg;
  out["lines"] = r.lines;
  out["failures"] = r.failures;
  out["all_ok"] = r.all_ok;
  out["jobs"] = r.jobs;
  out["trips_per_core_s"] = r.trips_per_core_s;
  return out;
}

}  // namespace

void bind_campaigns(py::module_& m) {
  m.def(
      "campaign_shard",
      [](int trips, unsigned seed, const std::vector<std::string>& controllers, const std::vector<std::string>& maps,
         int rooms, const std::string& robot, std::array<int, 2> shard, int threads) {
        const CampaignSpec spec = spec_of(trips, seed, controllers, maps, rooms, robot);
        py::gil_scoped_release release;
        return shard_to_text(run_campaign_shard(spec, {shard[0], shard[1]}, threads, false));
      },
      py::arg("trips"), py::arg("seed") = 7u, py::arg("controllers") = std::vector<std::string>{"cascaded"},
      py::arg("maps") = std::vector<std::string>{}, py::arg("rooms") = 1, py::arg("robot") = "",
      py::arg("shard") = std::array<int, 2>{1, 1}, py::arg("threads") = 1,
      "Runs shard (K, N) of the campaign (the trip units u with u % N == K - 1: the same trips and seeds "
      "however it is split) on `threads` threads, and returns it as text for merge_campaign.");
  m.def(
      "merge_campaign",
      [](const std::vector<std::string>& shards) {
        std::vector<CampaignShardResult> parsed;
        for (std::size_t i = 0; i < shards.size(); ++i)
          parsed.push_back(shard_from_text(shards[i], "shard " + std::to_string(i + 1)));
        py::gil_scoped_release release;
        const CampaignReport report = merge_campaign(parsed);
        py::gil_scoped_acquire acquire;
        return report_dict(report);
      },
      py::arg("shards"),
      "Merges the texts of every shard of one campaign (any order) into its report: summary_json (the "
      "line `flatnav campaign` writes to campaign.json), svg, lines, failures, all_ok, jobs and "
      "trips_per_core_s. Raises InputError when a shard is missing, repeated or of another campaign.");
  m.def("campaign_timing_keys", &campaign_timing_keys,
        "The summary's keys that hold wall-clock figures: every other figure is the same however a campaign "
        "is split.");
}

}  // namespace flatnav::python
