// `flatnav simulate` and `flatnav recover` through the real executable.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "cli_support.hpp"
#include "flatnav/io/trajectory_csv.hpp"

namespace flatnav {
namespace {

using namespace flatnav::cli_test;

const std::string kRequests = FLATNAV_SOURCE_DIR "/config/requests/";

bool json_flag(const std::string& json, const std::string& key) {
  return json.find("\"" + key + "\": true") != std::string::npos;
}

fs::path planned(const std::string& request) {
  const fs::path csv = work_dir() / (request + ".plan.csv");
  EXPECT_EQ(flatnav("trajectory --request " + kRequests + request + ".yaml --out " + csv.string()).exit_code, 0);
  return csv;
}

TEST(SimulateCli, ExecutesAPlanAndLogsEveryControlStep) {
  const fs::path plan = planned("rest_to_rest"), log = work_dir() / "sim.csv", svg = work_dir() / "sim.svg";
  const CliRun r =
      flatnav("simulate --trajectory " + plan.string() + " --out " + log.string() + " --svg " + svg.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_FALSE(json_flag(r.out, "fell"));
  EXPECT_LT(json_number(r.out, "final_error_m"), 0.02);
  EXPECT_LE(json_number(r.out, "max_lean_deg"), 6.0);
  const std::string text = slurp(log);
  EXPECT_EQ(text.rfind("t,x,y,vx,vy,lean_x,lean_y,ref_x,ref_y,tau_x,tau_y", 0), 0u);
  EXPECT_GT(std::count(text.begin(), text.end(), '\n'), 500 * 3);  // 500 Hz for the plan plus settling
  EXPECT_NE(slurp(svg).find("<svg"), std::string::npos);
}

TEST(SimulateCli, PushWithRecoveryStopsAndIsCheckedAgainstAMap) {
  const fs::path plan = planned("rest_to_rest"), log = work_dir() / "push.csv";
  // An empty 20 m x 20 m room around the start, as a map_server map.
  std::string pixels(400 * 400, '\xfe');
  write("room.pgm", "P5\n400 400\n255\n" + pixels);
  const fs::path map = write("room.yaml", "image: room.pgm\nresolution: 0.05\norigin: [-10, -10, 0]\n");
  const CliRun r = flatnav("simulate --trajectory " + plan.string() + " --out " + log.string() +
                           " --push 1.0,1.0,0 --recover --map " + map.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_FALSE(json_flag(r.out, "fell"));
  EXPECT_GE(json_number(r.out, "recoveries"), 1.0);
  EXPECT_FALSE(json_flag(r.out, "collided"));
  EXPECT_GT(json_number(r.out, "min_clearance_m"), 5.0);
}

TEST(SimulateCli, FeedforwardAndInverseDynamicsRun) {
  const fs::path plan = planned("rest_to_rest");
  for (const char* controller : {"feedforward", "inverse-dynamics"}) {
    const CliRun r = flatnav(std::string("simulate --controller ") + controller + " --trajectory " + plan.string() +
                             " --out " + (work_dir() / "c.csv").string());
    ASSERT_EQ(r.exit_code, 0) << controller << ": " << r.err;
    EXPECT_FALSE(json_flag(r.out, "fell")) << controller;
  }
}

TEST(RecoverCli, WritesAStoppingTrajectoryWithinTheLeanLimit) {
  const fs::path csv = work_dir() / "stop.csv";
  const CliRun r = flatnav("recover --lean-deg 2,0 --velocity 1,0 --out " + csv.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto rows = read_trajectory_csv(csv.string());
  EXPECT_NEAR(rows.front().x.v_mps, 1.0, 1e-9);
  EXPECT_NEAR(rows.front().x.lean_rad, 2 * M_PI / 180, 1e-9);
  EXPECT_NEAR(rows.back().x.v_mps, 0.0, 1e-8);
  double lean = 0.0;
  for (const auto& row : rows) lean = std::max(lean, std::hypot(row.x.lean_rad, row.y.lean_rad));
  EXPECT_LE(lean, 5 * M_PI / 180 * (1 + 1e-6));
  EXPECT_NEAR(json_number(r.out, "stop_distance_m"), rows.back().x.x_m, 1e-6);
  const CliRun fixed = flatnav("recover --lean-deg 0,0 --velocity 0.3,0 --duration 6 --out " + csv.string());
  ASSERT_EQ(fixed.exit_code, 0) << fixed.err;
  EXPECT_NEAR(json_number(fixed.out, "duration_s"), 6.0, 1e-9);
}

struct BadRun {
  const char* name;
  std::string args;
  int exit_code;
};

void PrintTo(const BadRun& c, std::ostream* os) { *os << c.name; }

class SimulateCliBadInput : public ::testing::TestWithParam<BadRun> {};

TEST_P(SimulateCliBadInput, ExitsWithOneLineAndNoOutput) {
  write("not_a_trajectory.csv", "a,b,c\n1,2,3\n");
  write("backwards.csv",
        std::string(kTrajectoryCsvHeader) + "\n1,0,0,0,0,0,0,0,0,0,0,0,0,0,0\n0,0,0,0,0,0,0,0,0,0,0,0,0,0,0\n");
  const fs::path out = work_dir() / (std::string(GetParam().name) + ".out.csv");
  fs::remove(out);
  const CliRun r = flatnav(GetParam().args + " --out " + out.string());
  EXPECT_EQ(r.exit_code, GetParam().exit_code) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_FALSE(fs::exists(out));
}

INSTANTIATE_TEST_SUITE_P(
    Cases, SimulateCliBadInput,
    ::testing::Values(
        BadRun{"missing_trajectory", "simulate --trajectory /nonexistent.csv", 2},
        BadRun{"not_a_trajectory", "simulate --trajectory " + (work_dir() / "not_a_trajectory.csv").string(), 2},
        BadRun{"backwards_times", "simulate --trajectory " + (work_dir() / "backwards.csv").string(), 2},
        BadRun{"unknown_controller",
               "simulate --controller pid --trajectory " + (work_dir() / "backwards.csv").string(), 2},
        BadRun{"bad_push", "simulate --push 1,2 --trajectory " + (work_dir() / "backwards.csv").string(), 2},
        BadRun{"nan_lean", "recover --lean-deg nan,0 --velocity 0,0", 2},
        BadRun{"negative_duration", "recover --lean-deg 0,0 --velocity 1,0 --duration -2", 2},
        BadRun{"past_emergency_limit", "recover --lean-deg 15,0 --velocity 0,0", 1}),
    [](const auto& info) { return std::string(info.param.name); });

}  // namespace
}  // namespace flatnav
