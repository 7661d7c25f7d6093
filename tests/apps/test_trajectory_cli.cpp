// Runs the real `flatnav` executable: exit codes, output files, and the
// physics of what it writes.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "cli_support.hpp"
#include "flatnav/io/trajectory_csv.hpp"
#include "flatnav/primitives/robot_model.hpp"

namespace flatnav {
namespace {

using namespace flatnav::cli_test;

const std::string kRequests = FLATNAV_SOURCE_DIR "/config/requests/";

TEST(TrajectoryCli, HelpExitsZero) {
  EXPECT_EQ(flatnav("--help").exit_code, 0);
  const CliRun r = flatnav("trajectory --help");
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_NE(r.out.find("--request"), std::string::npos);
  EXPECT_NE(r.out.find("--robot"), std::string::npos);
}

TEST(TrajectoryCli, RestToRestMeetsItsKeyframesAndTheLeanLimit) {
  const fs::path csv = work_dir() / "r2r.csv";
  fs::remove(csv);
  const CliRun r = flatnav("trajectory --request " + kRequests + "rest_to_rest.yaml --out " + csv.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const double duration = json_number(r.out, "duration_s");
  EXPECT_GT(json_number(r.out, "stretch_factor"), 1.0);  // 1 m in 2 s needs more than 5 degrees
  EXPECT_EQ(json_number(r.out, "segments"), 1.0);
  EXPECT_LE(json_number(r.out, "max_lean_deg"), 5.0 + 1e-6);
  EXPECT_GE(json_number(r.out, "solve_time_us"), 0.0);
  EXPECT_EQ(slurp(csv).substr(0, slurp(csv).find('\n')), kTrajectoryCsvHeader);

  const auto rows = read_trajectory_csv(csv.string());
  EXPECT_EQ(rows.front().t_s, 0.0);
  EXPECT_NEAR(rows.back().t_s, duration, 1e-9);
  for (std::size_t i = 1; i + 1 < rows.size(); ++i) ASSERT_NEAR(rows[i].t_s - rows[i - 1].t_s, 0.002, 1e-9);
  EXPECT_NEAR(rows.back().x.x_m, 1.0, 1e-8);
  EXPECT_NEAR(rows.back().y.x_m, 0.0, 1e-8);
  EXPECT_NEAR(rows.back().x.v_mps, 0.0, 1e-8);
  double max_lean = 0.0;
  for (const auto& row : rows) max_lean = std::max(max_lean, std::hypot(row.x.lean_rad, row.y.lean_rad));
  EXPECT_LE(max_lean, 5.0 * M_PI / 180.0 * (1 + 1e-6));
  EXPECT_GT(max_lean, 4.95 * M_PI / 180.0);  // stretched no more than needed
}

TEST(TrajectoryCli, CsvSatisfiesTheEquationsOfMotion) {
  // From the columns alone: lambda1 theta'' + lambda2 phi'' = g phi, x = r (theta + phi), tau by Eq. 19.
  const fs::path csv = work_dir() / "recovery.csv";
  ASSERT_EQ(
      flatnav("trajectory --request " + kRequests + "recovery.yaml --out " + csv.string() + " --dt 0.001").exit_code,
      0);
  const auto rows = read_trajectory_csv(csv.string());
  const FlatConstants k = flat_constants(RobotModel{});
  const double h = 0.001;
  double worst_dynamics = 0.0, worst_position = 0.0, worst_torque = 0.0, max_torque = 1e-9;
  for (const auto& row : rows) max_torque = std::max(max_torque, std::abs(row.torque_x_nm));
  for (std::size_t i = 1; i + 1 < rows.size(); ++i) {
    auto second = [&](auto f) { return (f(rows[i + 1]) - 2 * f(rows[i]) + f(rows[i - 1])) / (h * h); };
    const double theta_accel = second([](const TrajectorySample& s) { return s.ball_angle_x_rad; });
    const double phi_accel = second([](const TrajectorySample& s) { return s.x.lean_rad; });
    const double phi = rows[i].x.lean_rad, phi_rate = rows[i].x.lean_rate_radps;
    worst_dynamics =
        std::max(worst_dynamics, std::abs(k.lambda1 * theta_accel + k.lambda2 * phi_accel - k.gravity_mps2 * phi));
    const double tau = k.alpha * theta_accel + (k.alpha + k.beta * std::cos(phi)) * rows[i].x.lean_accel_radps2 -
                       k.beta * std::sin(phi) * phi_rate * phi_rate;
    worst_torque = std::max(worst_torque, std::abs(tau - rows[i].torque_x_nm) / max_torque);
  }
  for (const auto& row : rows) {
    worst_position =
        std::max(worst_position, std::abs(row.x.x_m - k.radius_m * (row.ball_angle_x_rad + row.x.lean_rad)));
  }
  EXPECT_LT(worst_dynamics / k.gravity_mps2, 1e-5);
  EXPECT_LT(worst_position, 1e-9);
  EXPECT_LT(worst_torque, 1e-3);
  EXPECT_NEAR(rows.front().x.v_mps, 0.8, 1e-9);
  EXPECT_NEAR(rows.back().x.v_mps, 0.0, 1e-8);
}

double max_speed(const std::vector<TrajectorySample>& rows) {
  double best = 0.0;
  for (const auto& row : rows) best = std::max(best, std::hypot(row.x.v_mps, row.y.v_mps));
  return best;
}

double max_lean(const std::vector<TrajectorySample>& rows) {
  double best = 0.0;
  for (const auto& row : rows) best = std::max(best, std::hypot(row.x.lean_rad, row.y.lean_rad));
  return best;
}

TEST(TrajectoryCli, TwoKeyframesFarApartAreStretchedToTheSpeedLimitToo) {
  const fs::path csv = work_dir() / "far.csv";
  const fs::path request =
      write("far.yaml",
            "lean_limit_deg: 5\nkeyframes:\n"
            "  - {t: 0, x: [0, 0], v: [0, 0], lean: [0, 0], lean_rate: [0, 0], lean_accel: [0, 0]}\n"
            "  - {t: 3, x: [6, 0], v: [0, 0], lean: [0, 0], lean_rate: [0, 0], lean_accel: [0, 0]}\n");
  const CliRun r = flatnav("trajectory --request " + request.string() + " --out " + csv.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto rows = read_trajectory_csv(csv.string());
  EXPECT_LE(max_speed(rows), 1.0 + 1e-6);
  EXPECT_GT(max_speed(rows), 0.99);  // no more stretch than the speed needs
  EXPECT_LE(max_lean(rows), 5 * M_PI / 180 + 1e-9);
  EXPECT_NEAR(rows.back().x.x_m, 6.0, 1e-8);
}

/// Runs a bundled chain request into `csv_name`: it succeeds, has `segments` segments, and keeps the
/// CMU ballbot's lean (5 degrees) and speed (1 m/s) limits. The run, for its JSON line.
CliRun run_chain_request(const std::string& request, const std::string& csv_name, double segments,
                         std::vector<TrajectorySample>& rows) {
  const fs::path csv = work_dir() / csv_name;
  const CliRun r = flatnav("trajectory --request " + kRequests + request + " --out " + csv.string());
  EXPECT_EQ(r.exit_code, 0) << r.err;
  if (r.exit_code != 0) return r;  // no CSV to read: the caller's ASSERT stops the test
  EXPECT_EQ(json_number(r.out, "segments"), segments);
  rows = read_trajectory_csv(csv.string());
  EXPECT_LE(max_lean(rows), 5 * M_PI / 180 * (1 + 1e-6));
  EXPECT_LE(max_speed(rows), 1.0 + 1e-6);
  return r;
}

TEST(TrajectoryCli, ChainRequestPassesEveryKeyframeWithinTheLimits) {
  std::vector<TrajectorySample> rows;
  const CliRun r = run_chain_request("waypoints.yaml", "chain.csv", 4.0, rows);
  ASSERT_EQ(r.exit_code, 0);
  // The keyframe positions are passed in order, at the stretched keyframe times.
  const double stretch = json_number(r.out, "stretch_factor");
  const double xs[] = {0, 1, 2, 3, 3}, ys[] = {0, 0.5, 0, 1, 2.5};
  for (int j = 0; j < 5; ++j) {
    const double t = 2.0 * j * stretch;
    const auto nearest = std::min_element(rows.begin(), rows.end(), [&](const auto& a, const auto& b) {
      return std::abs(a.t_s - t) < std::abs(b.t_s - t);
    });
    ASSERT_LT(std::abs(nearest->t_s - t), 0.002);
    EXPECT_NEAR(nearest->x.x_m, xs[j], 0.003) << "keyframe " << j;  // within one 2 ms step at <= 1 m/s
    EXPECT_NEAR(nearest->y.x_m, ys[j], 0.003) << "keyframe " << j;
  }
}

TEST(TrajectoryCli, AutoTimeChoosesDurationsWithinTheLimits) {
  std::vector<TrajectorySample> rows;
  const CliRun r = run_chain_request("auto_time.yaml", "auto.csv", 6.0, rows);
  ASSERT_EQ(r.exit_code, 0);
  EXPECT_NEAR(rows.back().x.x_m, 0.0, 1e-8);
  EXPECT_NEAR(rows.back().y.x_m, 1.0, 1e-8);
  EXPECT_NEAR(rows.back().t_s, json_number(r.out, "duration_s"), 1e-9);
}

TEST(TrajectoryCli, SvgIsWrittenWhenAsked) {
  const fs::path svg = work_dir() / "plot.svg";
  fs::remove(svg);
  ASSERT_EQ(flatnav("trajectory --request " + kRequests + "rest_to_rest.yaml --out " + (work_dir() / "p.csv").string() +
                    " --svg " + svg.string())
                .exit_code,
            0);
  const std::string text = slurp(svg);
  EXPECT_NE(text.find("<svg"), std::string::npos);
  EXPECT_NE(text.find("polyline"), std::string::npos);
}

struct BadCase {
  const char* name;
  std::string request;  // YAML text; empty: use `args` only
  std::string extra_args;
  int expected_exit;
};

void PrintTo(const BadCase& c, std::ostream* os) { *os << c.name; }

class TrajectoryCliBadInput : public ::testing::TestWithParam<BadCase> {};

TEST_P(TrajectoryCliBadInput, ExitsWithTheRightCodeOneLineAndNoOutput) {
  const BadCase& c = GetParam();
  const fs::path out = work_dir() / (std::string(c.name) + ".csv");
  fs::remove(out);
  std::string args = "trajectory --out " + out.string() + " " + c.extra_args;
  if (!c.request.empty()) args += " --request " + write(std::string(c.name) + ".yaml", c.request).string();
  const CliRun r = flatnav(args);
  EXPECT_EQ(r.exit_code, c.expected_exit) << r.err;
  EXPECT_FALSE(fs::exists(out)) << "partial output written";
  EXPECT_FALSE(fs::exists(out.string() + ".tmp"));
  ASSERT_FALSE(r.err.empty());
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
}

const std::string kGoodTail = "  - {t: 3, x: [1, 0], v: [0, 0], lean: [0, 0], lean_rate: [0, 0], lean_accel: [0, 0]}\n";
const std::string kGoodHead =
    "keyframes:\n  - {t: 0, x: [0, 0], v: [0, 0], lean: [0, 0], lean_rate: [0, 0], lean_accel: [0, 0]}\n";

INSTANTIATE_TEST_SUITE_P(
    Cases, TrajectoryCliBadInput,
    ::testing::Values(
        BadCase{"missing_request", "", "--request /nonexistent/req.yaml", 2}, BadCase{"no_request_option", "", "", 2},
        BadCase{"malformed_yaml", "keyframes: [\n", "", 2}, BadCase{"empty_file", "\n", "", 2},
        BadCase{"nan_position", "keyframes:\n  - {t: 0, x: [.nan, 0]}\n" + kGoodTail, "", 2},
        BadCase{"infinite_time", "keyframes:\n  - {t: -.inf, x: [0, 0]}\n" + kGoodTail, "", 2},
        BadCase{"non_numeric", "keyframes:\n  - {t: zero, x: [0, 0]}\n" + kGoodTail, "", 2},
        BadCase{"decreasing_times", "keyframes:\n  - {t: 5, x: [0, 0]}\n" + kGoodTail, "", 2},
        BadCase{"underdetermined", "keyframes:\n  - {t: 0, x: [0, 0]}\n  - {t: 3, x: [1, 0]}\n", "", 2},
        BadCase{"negative_dt", kGoodHead + kGoodTail, "--dt -0.002", 2},
        BadCase{"zero_dt", kGoodHead + kGoodTail, "--dt 0", 2}, BadCase{"nan_dt", kGoodHead + kGoodTail, "--dt nan", 2},
        BadCase{"zero_lean_limit", "lean_limit_deg: 0\n" + kGoodHead + kGoodTail, "", 2},
        BadCase{"missing_robot", kGoodHead + kGoodTail, "--robot /nonexistent/robot.yaml", 2},
        BadCase{"auto_time_without_positions", "auto_time: true\n" + kGoodHead + "  - {v: [0, 0]}\n", "", 2},
        BadCase{"auto_time_not_bool", "auto_time: maybe\n" + kGoodHead + kGoodTail, "", 2},
        BadCase{"chain_missing_time", kGoodHead + "  - {x: [1, 0]}\n" + kGoodTail, "", 2},
        BadCase{"negative_smoothness", "smoothness_weight: -1\n" + kGoodHead + kGoodTail, "", 2},
        BadCase{"unknown_option", kGoodHead + kGoodTail, "--frobnicate 3", 2},
        BadCase{"lean_limit_unreachable",
                "lean_limit_deg: 5\nkeyframes:\n  - {t: 0, x: [0, 0], v: [0, 0], lean: [0.2, 0], lean_rate: [0, 0], "
                "lean_accel: [0, 0]}\n  - {t: 3, v: [0, 0], lean: [0, 0], lean_rate: [0, 0], lean_accel: [0, 0]}\n",
                "", 1}),
    [](const auto& info) { return std::string(info.param.name); });

TEST(TrajectoryCli, BadRobotFileIsBadInput) {
  const fs::path robot = write("bad_robot.yaml", "body_mass_kg: -51.66\n");
  const fs::path out = work_dir() / "bad_robot.csv";
  const CliRun r = flatnav("trajectory --request " + kRequests + "rest_to_rest.yaml --out " + out.string() +
                           " --robot " + robot.string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("bad_robot.yaml"), std::string::npos);
  EXPECT_NE(r.err.find("body_mass_kg"), std::string::npos);
  EXPECT_FALSE(fs::exists(out));
}

}  // namespace
}  // namespace flatnav
