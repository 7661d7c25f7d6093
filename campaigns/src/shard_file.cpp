// A campaign shard as text: JSON (which YAML reads), every number printed to round-trip exactly, so
// that merging shards read back gives what merging them in memory gives.

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "flatnav/campaigns/campaign.hpp"
#include "flatnav/io/input_error.hpp"

namespace flatnav {
namespace {

constexpr const char* kFormat = "flatnav campaign shard 1";

std::string number(double v) {
  char text[40];
  std::snprintf(text, sizeof text, "%.17g", v);
  return text;
}

std::string quoted(const std::string& s) {
  std::string out(1, '"');
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    if (static_cast<unsigned char>(c) < 0x20) {
      char escape[8];
      std::snprintf(escape, sizeof escape, "\\u%04x", c);
      out += escape;
      continue;
    }
    out += c;
  }
  out += '"';
  return out;
}

template <typename T, typename F>
std::string list(const std::vector<T>& items, F&& item) {
  std::string out = "[";
  for (std::size_t i = 0; i < items.size(); ++i) {
    if (i > 0) out.append(", ");
    out.append(item(items[i]));
  }
  out.append("]");
  return out;
}

std::string numbers(const std::vector<double>& v) {
  return list(v, [](double x) { return number(x); });
}

/// A control-step histogram: its maximum and its non-empty bins as [bin, count].
std::string step_times_text(const StepTimes& t) {
  std::string bins = "[";
  for (const auto& [bin, count] : t.nonzero_bins()) {
    if (bins.size() > 1) bins.append(", ");
    bins.append("[").append(std::to_string(bin)).append(", ").append(std::to_string(count)).append("]");
  }
  bins.append("]");
  std::string out = "{\"max_us\": ";
  out.append(number(t.max_us())).append(", \"bins\": ").append(bins).append("}");
  return out;
}

std::string record_text(const TripRecord& r) {
  std::string out = "{\"job\": " + std::to_string(r.job) + ", \"map\": " + std::to_string(r.map) +
                    ", \"controller\": " + std::to_string(r.controller);
  out += ", \"start\": " + numbers({r.spec.start_m[0], r.spec.start_m[1]}) +
         ", \"goal\": " + numbers({r.spec.goal_m[0], r.spec.goal_m[1]});
  out += ", \"pushes\": " + list(r.spec.pushes, [](const Push& p) { return numbers({p.t_s, p.vx_mps, p.vy_mps}); });
  const auto flag = [](bool b) { return std::string(b ? "true" : "false"); };
  out += ", \"planned\": " + flag(r.planned) + ", \"pushed\": " + flag(r.pushed) + ", \"reached\": " + flag(r.reached) +
         ", \"fell\": " + flag(r.fell) + ", \"collided\": " + flag(r.collided) + ", \"twin\": " + flag(r.twin);
  out += ", \"stops\": " + std::to_string(r.stops) + ", \"stop_reasons\": " + list(r.stop_reasons, quoted);
  out += ", \"figures\": " + numbers({r.max_lean_deg, r.lean_over_plan_deg, r.tracking_cm, r.duration_s, r.saturated_s,
                                      r.min_clearance_cm});
  out += ", \"replan_ms\": " + numbers(r.replan_ms) + ", \"search_ms\": " + numbers(r.search_ms) +
         ", \"moving_search_ms\": " + numbers(r.moving_search_ms) + "}";
  return out;
}

std::vector<double> doubles(const YAML::Node& node) {
  std::vector<double> out;
  for (const YAML::Node& v : node) out.push_back(v.as<double>());
  return out;
}

TripRecord record_of(const YAML::Node& n) {
  TripRecord r;
  r.job = n["job"].as<long>(), r.map = n["map"].as<int>(), r.controller = n["controller"].as<int>();
  const std::vector<double> start = doubles(n["start"]), goal = doubles(n["goal"]);
  r.spec.start_m = {start.at(0), start.at(1)}, r.spec.goal_m = {goal.at(0), goal.at(1)};
  for (const YAML::Node& p : n["pushes"]) {
    const std::vector<double> v = doubles(p);
    r.spec.pushes.push_back({v.at(0), v.at(1), v.at(2)});
  }
  r.planned = n["planned"].as<bool>(), r.pushed = n["pushed"].as<bool>(), r.reached = n["reached"].as<bool>();
  r.fell = n["fell"].as<bool>(), r.collided = n["collided"].as<bool>(), r.twin = n["twin"].as<bool>();
  r.stops = n["stops"].as<int>();
  for (const YAML::Node& why : n["stop_reasons"]) r.stop_reasons.push_back(why.as<std::string>());
  const std::vector<double> f = doubles(n["figures"]);
  r.max_lean_deg = f.at(0), r.lean_over_plan_deg = f.at(1), r.tracking_cm = f.at(2), r.duration_s = f.at(3);
  r.saturated_s = f.at(4), r.min_clearance_cm = f.at(5);
  r.replan_ms = doubles(n["replan_ms"]), r.search_ms = doubles(n["search_ms"]);
  r.moving_search_ms = doubles(n["moving_search_ms"]);
  return r;
}

}  // namespace

std::string shard_to_text(const CampaignShardResult& s) {
  const CampaignSpec& c = s.spec;
  std::string out = "{\"format\": " + quoted(kFormat) + ",\n";
  out += " \"spec\": {\"trips\": " + std::to_string(c.trips) + ", \"seed\": " + std::to_string(c.seed) +
         ", \"controllers\": " + list(c.controllers, quoted) + ", \"maps\": " + list(c.maps, quoted) +
         ", \"rooms\": " + std::to_string(c.rooms) + ", \"robot\": " + quoted(c.robot_path) + "},\n";
  out += " \"shard\": [" + std::to_string(s.shard.index) + ", " + std::to_string(s.shard.count) +
         "], \"total_jobs\": " + std::to_string(s.total_jobs) + ", \"threads\": " + std::to_string(s.threads) +
         ", \"wall_s\": " + number(s.wall_s) + ",\n";
  out += " \"map_names\": " + list(s.map_names, quoted) + ",\n \"map_sources\": " + list(s.map_sources, quoted) + ",\n";
  out += " \"control_steps\": " + list(s.control_steps, step_times_text) + ",\n";
  out += " \"records\": [\n";
  for (std::size_t i = 0; i < s.records.size(); ++i) {
    out.append(i > 0 ? ",\n  " : "  ");
    out.append(record_text(s.records[i]));
  }
  return out + "\n ]}\n";
}

CampaignShardResult shard_from_text(const std::string& text, const std::string& source) {
  try {
    const YAML::Node root = YAML::Load(text);
    if (!root.IsMap() || !root["format"] || root["format"].as<std::string>() != kFormat)
      throw InputError(source, "is not a flatnav campaign shard");
    CampaignShardResult s;
    const YAML::Node spec = root["spec"];
    s.spec.trips = spec["trips"].as<int>(), s.spec.seed = spec["seed"].as<unsigned>();
    s.spec.controllers = spec["controllers"].as<std::vector<std::string>>();
    s.spec.maps = spec["maps"].as<std::vector<std::string>>();
    s.spec.rooms = spec["rooms"].as<int>(), s.spec.robot_path = spec["robot"].as<std::string>();
    s.shard = {root["shard"][0].as<int>(), root["shard"][1].as<int>()};
    s.total_jobs = root["total_jobs"].as<long>(), s.threads = root["threads"].as<int>();
    s.wall_s = root["wall_s"].as<double>();
    s.map_names = root["map_names"].as<std::vector<std::string>>();
    s.map_sources = root["map_sources"].as<std::vector<std::string>>();
    for (const YAML::Node& t : root["control_steps"]) {
      StepTimes steps;
      for (const YAML::Node& bin : t["bins"]) steps.add_bin(bin[0].as<int>(), bin[1].as<std::uint32_t>());
      steps.add_max_us(t["max_us"].as<double>());
      s.control_steps.push_back(steps);
    }
    for (const YAML::Node& r : root["records"]) s.records.push_back(record_of(r));
    if (s.map_names.size() != s.map_sources.size() || s.spec.controllers.size() != s.control_steps.size())
      throw InputError(source, "is not a whole campaign shard");
    for (const TripRecord& r : s.records)
      if (r.map < 0 || r.map >= static_cast<int>(s.map_names.size()) || r.controller < 0 ||
          r.controller >= static_cast<int>(s.spec.controllers.size()))
        throw InputError(source, "has a trip of a map or controller it does not list");
    return s;
  } catch (const YAML::Exception& e) {
    throw InputError(source, std::string("is not a campaign shard (") + e.what() + ")");
  } catch (const std::out_of_range&) {
    throw InputError(source, "is not a campaign shard (a list is too short)");
  }
}

CampaignShardResult read_shard(const std::string& path) {
  std::error_code error;
  if (!std::filesystem::is_regular_file(path, error)) throw InputError(path, "no such file (or not a regular file)");
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  if (!in.good() && !in.eof()) throw InputError(path, "cannot be read");
  return shard_from_text(text.str(), path);
}

}  // namespace flatnav
