// `flatnav run` through the real executable.
#include <gtest/gtest.h>

#include <algorithm>
#include <vector>

#include "cli_support.hpp"
#include "flatnav/io/trajectory_csv.hpp"

namespace flatnav {
namespace {

using namespace flatnav::cli_test;

TEST(RunCli, TheDemoNeedsNoArgumentsAndWritesTheWholeReport) {
  const fs::path dir = work_dir() / "run_demo";
  fs::remove_all(dir);
  const CliRun r = flatnav("run --out-dir " + dir.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (const char* key : {"\"reached\": true", "\"fell\": false", "\"collided\": false", "\"replans\"", "\"replan_ms\"",
                          "\"planning_time_ms\"", "\"min_clearance_m\"", "\"final_error_m\""}) {
    EXPECT_NE(r.out.find(key), std::string::npos) << key << " in " << r.out;
  }
  EXPECT_GE(json_number(r.out, "replans"), 1.0);  // the demo is pushed
  EXPECT_LT(json_number(r.out, "final_error_m"), 0.1);
  EXPECT_GT(json_number(r.out, "min_clearance_m"), 0.0);
  const auto plan = read_trajectory_csv((dir / "plan.csv").string());
  EXPECT_NEAR(plan.front().x.x_m, 2.5, 1e-9);
  EXPECT_NEAR(plan.back().x.x_m, 25.0, 1e-8);
  const std::string log = slurp(dir / "simulation.csv");
  EXPECT_GT(std::count(log.begin(), log.end(), '\n'), 1000);
  const std::string svg = slurp(dir / "run.svg");
  for (const char* part :
       {"<svg", "reached the goal", "first plan", "executed", "pushes", "emergency limit", "planned lean"}) {
    EXPECT_NE(svg.find(part), std::string::npos) << part;
  }
  // The user typed no path: the picture names the map, not where this checkout happens to be.
  EXPECT_NE(svg.find("the bundled depot map"), std::string::npos);
  EXPECT_EQ(svg.find(FLATNAV_SOURCE_DIR), std::string::npos);
  EXPECT_EQ(r.out.find(FLATNAV_SOURCE_DIR), std::string::npos) << r.out;
}

TEST(RunCli, AMapWithStartAndGoalAndTheInverseDynamicsController) {
  const fs::path dir = work_dir() / "run_map";
  const CliRun r = flatnav("run --map " FLATNAV_SOURCE_DIR
                           "/config/maps/depot.yaml --start 3,12 --goal 12,10.5 "
                           "--controller inverse-dynamics --push 4,0,0.3 --out-dir " +
                           dir.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("\"reached\": true"), std::string::npos) << r.out;
}

TEST(RunCli, TheLqrControllerAndAPictureWhereTheUserAsks) {
  const fs::path dir = work_dir() / "run_lqr", svg = work_dir() / "run_lqr_picture.svg";
  fs::remove_all(dir);
  fs::remove(svg);
  const CliRun r = flatnav("run --map " FLATNAV_SOURCE_DIR
                           "/config/maps/depot.yaml --start 3,12 --goal 12,10.5 "
                           "--controller lqr --push 4,0,0.3 --out-dir " +
                           dir.string() + " --svg " + svg.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("\"reached\": true"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(dir / "run.svg"));
  const std::string picture = slurp(svg);
  EXPECT_NE(picture.find("planned lean"), std::string::npos);
  // The log carries the planned lean beside the executed one, and the saturation flag.
  const std::string log = slurp(dir / "simulation.csv");
  EXPECT_EQ(log.rfind("t,x,y,vx,vy,lean_x,lean_y,ref_x,ref_y,tau_x,tau_y,lean_rate_x,lean_rate_y,recovering,ref_lean_x,"
                      "ref_lean_y,lean_saturated\n",
                      0),
            0u);
}

TEST(RunCli, TheBagComesWithTheReportAndABadBagPathIsRefusedBeforeAnyWork) {
  // Its content is read back by ROS's own rosbag in tests/ros/test_trip_bag.py (label ros).
  const fs::path dir = work_dir() / "run_bag", bag = work_dir() / "run_bag.bag";
  fs::remove_all(dir);
  fs::remove(bag);
  const std::string trip =
      "run --map " FLATNAV_SOURCE_DIR "/config/maps/depot.yaml --start 3,12 --goal 12,10.5 --out-dir " + dir.string();
  const CliRun r = flatnav(trip + " --bag " + bag.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("\"bag\": \"" + bag.string() + "\""), std::string::npos) << r.out;
  EXPECT_EQ(slurp(bag).rfind("#ROSBAG V2.0\n", 0), 0u);
  for (const std::string& bad : {(dir / "plan.csv").string(), std::string("/nonexistent/trip.bag"), dir.string()}) {
    const CliRun refused = flatnav(trip + " --bag " + bad);
    EXPECT_EQ(refused.exit_code, 2) << bad << ": " << refused.out;
    EXPECT_NE(refused.err.find("--bag"), std::string::npos) << refused.err;
  }
  const fs::path no_path_bag = work_dir() / "run_bag_no_path.bag";
  fs::remove(no_path_bag);
  const CliRun blocked =
      flatnav("run --map " FLATNAV_SOURCE_DIR "/config/maps/depot.yaml --start 3,12 --goal 7.6,4.0 --out-dir " +
              dir.string() + " --bag " + no_path_bag.string());
  EXPECT_EQ(blocked.exit_code, 1) << blocked.err;
  EXPECT_FALSE(fs::exists(no_path_bag));
}

TEST(RunCli, BadInputExitsTwoAndNoPathExitsOne) {
  const fs::path dir = work_dir() / "run_bad";
  fs::remove_all(dir);
  const std::string map = " --map " FLATNAV_SOURCE_DIR "/config/maps/depot.yaml";
  for (const std::string& args :
       std::vector<std::string>{map + " --start 3,12", map + " --goal 3,12", " --controller feedforward",
                                " --controller pid", " --push 4,0", " --push nan,0,0", " --imu-noise-deg -1",
                                " --time-budget-ms 0", " --map /nonexistent.yaml --start 1,1 --goal 2,2"}) {
    const CliRun r = flatnav("run" + args + " --out-dir " + dir.string());
    EXPECT_EQ(r.exit_code, 2) << args << ": " << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << args << ": " << r.err;
  }
  const CliRun blocked = flatnav("run" + map + " --start 3,12 --goal 7.6,4.0 --out-dir " + dir.string());
  EXPECT_EQ(blocked.exit_code, 1) << blocked.err;
  EXPECT_NE(blocked.err.find("goal is in collision"), std::string::npos) << blocked.err;
  EXPECT_FALSE(fs::exists(dir / "run.svg"));
}

}  // namespace
}  // namespace flatnav
