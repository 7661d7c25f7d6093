// `flatnav plan` through the real executable.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>

#include "cli_support.hpp"
#include "flatnav/io/trajectory_csv.hpp"

namespace flatnav {
namespace {

using namespace flatnav::cli_test;

const std::string kDepot = FLATNAV_SOURCE_DIR "/config/maps/depot.yaml";

TEST(PlanCli, PlansOnTheBundledMapAndWritesATrajectory) {
  const fs::path csv = work_dir() / "plan.csv", svg = work_dir() / "plan.svg";
  const CliRun r =
      flatnav("plan --map " + kDepot + " --start 2.5,2 --goal 11,9.5 --out " + csv.string() + " --svg " + svg.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("\"status\": \"ok\""), std::string::npos);
  const auto rows = read_trajectory_csv(csv.string());
  EXPECT_NEAR(rows.front().x.x_m, 2.5, 1e-9);
  EXPECT_NEAR(rows.back().x.x_m, 11.0, 1e-8);
  EXPECT_NEAR(rows.back().y.x_m, 9.5, 1e-8);
  EXPECT_NEAR(json_number(r.out, "duration_s"), rows.back().t_s, 1e-6);
  EXPECT_GT(json_number(r.out, "min_clearance_m"), 0.0);
  const std::string picture = slurp(svg);
  for (const char* part : {"<svg", "search reach", "keyframes", "speed (m/s)", "Combined lean"}) {
    EXPECT_NE(picture.find(part), std::string::npos) << part;
  }
}

TEST(PlanCli, OmplKeyframesAnAnytimeSearchAndAMovingGoal) {
  const fs::path csv = work_dir() / "plan_alt.csv";
  for (const std::string args :
       {"--planner ompl-rrtconnect --time-budget-ms 500", "--anytime --time-budget-ms 800", "--goal-velocity 0,0.4"}) {
    const CliRun r =
        flatnav("plan --map " + kDepot + " --start 2.5,2 --goal 11,9.5 --out " + csv.string() + " " + args);
    ASSERT_EQ(r.exit_code, 0) << args << ": " << r.err;
    const auto rows = read_trajectory_csv(csv.string());
    EXPECT_NEAR(rows.back().x.x_m, 11.0, 1e-8) << args;
    EXPECT_NEAR(rows.back().y.x_m, 9.5, 1e-8) << args;
    EXPECT_NEAR(rows.back().y.v_mps, args.find("goal-velocity") != std::string::npos ? 0.4 : 0.0, 1e-8) << args;
    EXPECT_LE(json_number(r.out, "max_lean_deg"), 5.0 + 1e-6) << args;
    EXPECT_LE(json_number(r.out, "max_speed_mps"), 1.0 + 1e-5) << args;
    EXPECT_GE(json_number(r.out, "solutions"), 1.0) << args;
  }
}

TEST(PlanCli, KeepsTheMarginWhereThereIsRoomAndSaysWhereItPassesClosest) {
  const fs::path csv = work_dir() / "plan_margin.csv";
  const std::string query = "plan --map " + kDepot + " --start 2.5,2 --goal 25,7.3 --out " + csv.string();
  const CliRun with = flatnav(query);
  ASSERT_EQ(with.exit_code, 0) << with.err;
  EXPECT_NE(with.out.find("\"margin_kept\": true"), std::string::npos) << with.out;
  EXPECT_DOUBLE_EQ(json_number(with.out, "margin_m"), 0.05);
  EXPECT_GE(json_number(with.out, "min_clearance_m"), 0.05 - 2e-3);
  EXPECT_NE(with.out.find("\"tightest_point_m\": ["), std::string::npos) << with.out;
  const double tightest_s = json_number(with.out, "tightest_time_s");
  EXPECT_GE(tightest_s, 0.0);
  EXPECT_LE(tightest_s, json_number(with.out, "duration_s"));
  const CliRun without = flatnav(query + " --margin 0");
  ASSERT_EQ(without.exit_code, 0) << without.err;
  EXPECT_NE(without.out.find("\"margin_kept\": false"), std::string::npos) << without.out;
  EXPECT_GT(json_number(without.out, "min_clearance_m"), 0.0);
}

TEST(PlanCli, AMapCacheGivesTheSamePlanAndIsRefusedOnceTheMapChanges) {
  const fs::path dir = work_dir() / "cached";
  fs::create_directories(dir);
  for (const char* file : {"depot.yaml", "depot.pgm"})
    fs::copy_file(fs::path(kDepot).parent_path() / file, dir / file, fs::copy_options::overwrite_existing);
  const std::string map = (dir / "depot.yaml").string();
  const CliRun made = flatnav("map --map " + map + " --cache");
  ASSERT_EQ(made.exit_code, 0) << made.err;
  EXPECT_NE(made.out.find("depot.yaml.flatnav-cache"), std::string::npos) << made.out;
  ASSERT_TRUE(fs::exists(map + ".flatnav-cache"));
  const std::string query = " --start 2.5,2 --goal 25,7.3 --out ";
  const CliRun fresh = flatnav("plan --map " + kDepot + query + (dir / "fresh.csv").string());
  const CliRun cached = flatnav("plan --map " + map + query + (dir / "cached.csv").string());
  ASSERT_EQ(cached.exit_code, 0) << cached.err;
  EXPECT_NE(fresh.out.find("\"map_cache\": \"none\""), std::string::npos) << fresh.out;
  EXPECT_NE(cached.out.find("\"map_cache\": \"used\""), std::string::npos) << cached.out;
  EXPECT_EQ(slurp(dir / "cached.csv"), slurp(dir / "fresh.csv"));
  // Another margin than the cache was made for: refused, and planned afresh.
  const CliRun other = flatnav("plan --map " + map + query + (dir / "other.csv").string() + " --margin 0.1");
  ASSERT_EQ(other.exit_code, 0) << other.err;
  EXPECT_NE(other.out.find("\"map_cache\": \"refused\""), std::string::npos) << other.out;
  EXPECT_NE(other.err.find("another footprint or margin"), std::string::npos) << other.err;
  // The map changes (its YAML's text): the cache is stale.
  std::ofstream(map, std::ios::app) << "# edited\n";
  const CliRun stale = flatnav("plan --map " + map + query + (dir / "stale.csv").string());
  ASSERT_EQ(stale.exit_code, 0) << stale.err;
  EXPECT_NE(stale.out.find("\"map_cache\": \"refused\""), std::string::npos) << stale.out;
  EXPECT_NE(stale.err.find("stale"), std::string::npos) << stale.err;
  EXPECT_EQ(std::count(stale.err.begin(), stale.err.end(), '\n'), 1) << stale.err;
  EXPECT_EQ(slurp(dir / "stale.csv"), slurp(dir / "fresh.csv"));
}

TEST(PlanCli, NoPathExitsOneWithTheReason) {
  const fs::path csv = work_dir() / "no_plan.csv";
  fs::remove(csv);
  const CliRun r = flatnav("plan --map " + kDepot + " --start 2.5,2 --goal 7.6,4.0 --out " + csv.string());
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.out.find("\"status\": \"no_path\""), std::string::npos);
  EXPECT_NE(r.err.find("goal is in collision"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(csv));
}

TEST(PlanCli, BadInputExitsTwo) {
  const fs::path csv = work_dir() / "bad_plan.csv";
  for (const std::string args :
       {"--start 2.5 --goal 11,9.5", "--start nan,2 --goal 11,9.5", "--start 2.5,2 --goal 11,9.5 --planner rrt",
        "--start 2.5,2 --goal 11,9.5 --weight 0.5", "--start 2.5,2 --goal 11,9.5 --planner ompl-rrtconnect --anytime",
        "--start 2.5,2 --goal 11,9.5 --goal-velocity 3,0", "--start 2.5,2 --goal 11,9.5 --goal-velocity inf,0"}) {
    const CliRun r = flatnav("plan --map " + kDepot + " " + args + " --out " + csv.string());
    EXPECT_EQ(r.exit_code, 2) << args << ": " << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  }
  EXPECT_FALSE(fs::exists(csv));
}

}  // namespace
}  // namespace flatnav
