#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <vector>

#include "../test_support.hpp"
#include "flatnav/io/input_error.hpp"
#include "flatnav/io/robot_yaml.hpp"
#include "flatnav/io/trajectory_csv.hpp"
#include "flatnav/io/trajectory_request.hpp"
#include "flatnav/primitives/time_scaling.hpp"

namespace flatnav {
namespace {

namespace fs = std::filesystem;

bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

fs::path temp_dir() {
  fs::path dir = fs::temp_directory_path() / ("flatnav_io_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  return dir;
}

TEST(RobotYaml, BundledCmuFileEqualsTheBuiltInDefaults) {
  const RobotModel file = read_robot_yaml(FLATNAV_SOURCE_DIR "/config/robots/cmu_ballbot.yaml");
  const RobotModel defaults;
  EXPECT_DOUBLE_EQ(file.ball_radius_m, defaults.ball_radius_m);
  EXPECT_DOUBLE_EQ(file.body_mass_kg, defaults.body_mass_kg);
  EXPECT_DOUBLE_EQ(file.body_inertia_kgm2, defaults.body_inertia_kgm2);
  EXPECT_DOUBLE_EQ(file.body_com_height_m, defaults.body_com_height_m);
  EXPECT_DOUBLE_EQ(file.lean_limit_rad, defaults.lean_limit_rad);
  EXPECT_DOUBLE_EQ(file.control_rate_hz, defaults.control_rate_hz);
  EXPECT_NEAR(defaults.lean_limit_rad, 5.0 * M_PI / 180.0, 1e-15);
}

TEST(RobotYaml, DegreesAreAcceptedAndConverted) {
  const RobotModel m = parse_robot_yaml("lean_limit_deg: 4\nbody_mass_kg: 40\n", "r.yaml");
  EXPECT_NEAR(m.lean_limit_rad, 4 * M_PI / 180, 1e-15);
  EXPECT_EQ(m.body_mass_kg, 40);
  EXPECT_EQ(m.ball_radius_m, RobotModel{}.ball_radius_m);  // absent keys keep the default
}

TEST(RobotYaml, RoundTripsThroughItsOwnYaml) {
  RobotModel m;
  m.body_mass_kg = 47.25;
  m.lean_limit_rad = 0.07;
  const RobotModel back = parse_robot_yaml(robot_to_yaml(m), "inline");
  EXPECT_EQ(back.body_mass_kg, 47.25);
  EXPECT_EQ(back.lean_limit_rad, 0.07);
}

TEST(RobotYaml, BadInputNamesTheFileAndTheProblem) {
  EXPECT_TRUE(contains(test::input_error_of([] { (void)parse_robot_yaml("body_mass_kg: -3\n", "r.yaml"); }),
                       "r.yaml: body_mass_kg"));
  EXPECT_TRUE(
      contains(test::input_error_of([] { (void)parse_robot_yaml("body_mass_kg: .nan\n", "r.yaml"); }), "finite"));
  EXPECT_TRUE(
      contains(test::input_error_of([] { (void)parse_robot_yaml("body_mass_kg: heavy\n", "r.yaml"); }), "number"));
  EXPECT_TRUE(contains(test::input_error_of([] { (void)parse_robot_yaml("bodymass: 3\n", "r.yaml"); }),
                       "unknown key 'bodymass'"));
  EXPECT_TRUE(contains(test::input_error_of([] { (void)parse_robot_yaml("a: [1, 2\n", "r.yaml"); }), "malformed YAML"));
  EXPECT_TRUE(contains(test::input_error_of([] { (void)parse_robot_yaml("- 1\n- 2\n", "r.yaml"); }), "map"));
  EXPECT_TRUE(contains(
      test::input_error_of([] { (void)parse_robot_yaml("lean_limit_deg: 5\nlean_limit_rad: 0.1\n", "r.yaml"); }),
      "not both"));
  EXPECT_TRUE(contains(test::input_error_of([] { (void)read_robot_yaml("/nonexistent/robot.yaml"); }), "no such file"));
  const fs::path empty = temp_dir() / "empty.yaml";
  std::ofstream(empty).close();
  EXPECT_TRUE(contains(test::input_error_of([&] { (void)read_robot_yaml(empty.string()); }), "empty"));
}

TEST(TrajectoryRequest, ParsesFreeComponentsAndAbsentKeys) {
  const TrajectoryRequest r = parse_trajectory_request(
      "lean_limit_deg: 5\n"
      "keyframes:\n"
      "  - {t: 0.5, x: [0, 1], v: [0.2, ~], lean: [0.01, 0]}\n"
      "  - {t: 2.5, v: [0, 0]}\n",
      "req.yaml");
  ASSERT_EQ(r.keyframes.size(), 2u);
  EXPECT_NEAR(*r.lean_limit_rad, 5 * M_PI / 180, 1e-15);
  EXPECT_EQ(r.keyframes[0].t_s, 0.5);
  EXPECT_EQ(*r.keyframes[0].axes[1].x_m, 1.0);
  EXPECT_EQ(*r.keyframes[0].axes[0].v_mps, 0.2);
  EXPECT_FALSE(r.keyframes[0].axes[1].v_mps.has_value());
  EXPECT_FALSE(r.keyframes[0].axes[0].lean_rate_radps.has_value());
  EXPECT_FALSE(r.keyframes[1].axes[0].x_m.has_value());
}

TEST(TrajectoryRequest, MalformedRequestsAreBadInput) {
  const std::string ok_second = "  - {t: 1, x: [1, 0]}\n";
  auto parse = [&](const std::string& text) {
    return test::input_error_of([&] { (void)parse_trajectory_request(text, "req.yaml"); });
  };
  EXPECT_TRUE(contains(parse("keyframes:\n  - {t: 1, x: [0, 0]}\n  - {t: 1, x: [1, 0]}\n"), "increase strictly"));
  EXPECT_TRUE(contains(parse("keyframes:\n  - {t: 2, x: [0, 0]}\n" + ok_second), "increase strictly"));
  EXPECT_TRUE(contains(parse("keyframes:\n  - {x: [0, 0]}\n" + ok_second), "t is missing"));
  EXPECT_TRUE(contains(parse("keyframes:\n  - {t: 0, x: [.nan, 0]}\n" + ok_second), "x[x] must be finite"));
  EXPECT_TRUE(contains(parse("keyframes:\n  - {t: 0, x: [0, .inf]}\n" + ok_second), "x[y] must be finite"));
  EXPECT_TRUE(contains(parse("keyframes:\n  - {t: 0, x: [abc, 0]}\n" + ok_second), "must be a number"));
  EXPECT_TRUE(contains(parse("keyframes:\n  - {t: 0, x: [0]}\n" + ok_second), "list [x, y]"));
  EXPECT_TRUE(contains(parse("keyframes:\n  - {t: 0, y: [0, 0]}\n" + ok_second), "unknown key 'y'"));
  EXPECT_TRUE(contains(parse("keyframes:\n  - {t: 0}\n"), "at least two"));
  EXPECT_TRUE(contains(parse("lean_limit_deg: -5\nkeyframes:\n  - {t: 0}\n" + ok_second), "lean limit"));
  EXPECT_TRUE(contains(parse("lean_limit_deg: 0\nkeyframes:\n  - {t: 0}\n" + ok_second), "lean limit"));
  EXPECT_TRUE(contains(parse("foo: 1\n"), "unknown key 'foo'"));
  EXPECT_TRUE(contains(parse("lean_limit_deg: 5\n"), "keyframes is missing"));
}

TEST(TrajectoryCsv, RoundTripsWithTwelveDigitsAndTimesStayIncreasingFarFromZero) {
  const FlatConstants k = test::cmu();
  const PlanarSolution sol =
      solve_planar(k, planar_problem(test::rest_keyframe(0, 0, 0), test::rest_keyframe(2, 1, -1)), 2.0);
  ASSERT_EQ(sol.status, SolveStatus::kOk);
  const auto samples = sample_trajectory(k, sol.segment, 1.0, 0.01);
  const std::string path =
      (fs::temp_directory_path() / ("flatnav_roundtrip_" + std::to_string(::getpid()) + ".csv")).string();
  write_trajectory_csv(path, samples);
  const auto back = read_trajectory_csv(path);
  fs::remove(path);
  ASSERT_EQ(back.size(), samples.size());
  for (std::size_t i = 0; i < samples.size(); ++i) {
    EXPECT_NEAR(back[i].t_s, samples[i].t_s, 1e-11);
    EXPECT_NEAR(back[i].y.x_m, samples[i].y.x_m, 1e-11);
    EXPECT_NEAR(back[i].torque_x_nm, samples[i].torque_x_nm, 1e-11 * (1 + std::abs(samples[i].torque_x_nm)));
  }
  EXPECT_DOUBLE_EQ(samples.back().t_s, 3.0);
  // An epoch-style clock: 2 ms steps near 1e9 s need 13 digits to stay distinct.
  auto late = sample_trajectory(k, sol.segment, 1e9, 0.002);
  write_trajectory_csv(path, late);
  const auto late_back = read_trajectory_csv(path);
  fs::remove(path);
  for (std::size_t i = 1; i < late_back.size(); ++i) ASSERT_GT(late_back[i].t_s, late_back[i - 1].t_s) << i;
}

/// What `write` puts in a file, as text.
template <typename Write>
std::string written_text(Write&& write) {
  char* text = nullptr;
  std::size_t size = 0;
  std::FILE* memory = open_memstream(&text, &size);
  write(memory);
  std::fclose(memory);
  std::string out(text, size);
  std::free(text);
  return out;
}

TEST(TrajectoryCsv, AChainWrittenInBlocksOnThreadsIsTheCsvOfItsSamplesAndEachIsObservedOnceInOrder) {
  // Long enough for several blocks of rows per thread, with segments that end inside them.
  const FlatConstants k = test::cmu();
  Chain chain{{}, 3.0};
  for (int i = 0; i < 5; ++i) {
    const PlanarSolution s =
        solve_planar(k, planar_problem(test::rest_keyframe(0, i, 0), test::rest_keyframe(11.3, i + 1.0, 0.5)), 11.3);
    ASSERT_EQ(s.status, SolveStatus::kOk);
    chain.segments.push_back(s.segment);
  }
  const double dt = 0.002;
  const auto samples = sample_trajectory(k, chain, dt);
  ASSERT_GT(static_cast<long>(samples.size()), 3 * 3 * kTrajectoryCsvRowsPerBlock);
  const std::string expected = written_text([&](std::FILE* f) { write_trajectory_csv(f, samples); });
  for (const int threads : {1, 2, 3}) {
    std::vector<double> observed_times;
    const std::string text = written_text([&](std::FILE* f) {
      write_trajectory_csv(f, k, chain, dt, threads,
                           [&](const TrajectorySample& s) { observed_times.push_back(s.t_s); });
    });
    EXPECT_TRUE(text == expected) << threads << " threads";
    ASSERT_EQ(observed_times.size(), samples.size()) << threads << " threads";
    for (std::size_t i = 0; i < samples.size(); ++i) ASSERT_EQ(observed_times[i], samples[i].t_s) << i;
  }
}

TEST(TrajectoryCsv, ValuesAreWrittenAsPrintfsTwelveDigitsWithinTheLastDigit) {
  // Magnitudes from 1e-14 to 1e17, both signs, zeros and values on tie-like decimals.
  std::mt19937_64 rng(5);
  std::vector<TrajectorySample> samples(4000);
  std::vector<double> written;
  for (std::size_t i = 0; i < samples.size(); ++i) {
    TrajectorySample& s = samples[i];
    s.t_s = 0.002 * double(i);
    double* fields[] = {&s.x.x_m,
                        &s.y.x_m,
                        &s.x.v_mps,
                        &s.y.v_mps,
                        &s.x.lean_rad,
                        &s.y.lean_rad,
                        &s.x.lean_rate_radps,
                        &s.y.lean_rate_radps,
                        &s.x.lean_accel_radps2,
                        &s.y.lean_accel_radps2,
                        &s.ball_angle_x_rad,
                        &s.ball_angle_y_rad,
                        &s.torque_x_nm,
                        &s.torque_y_nm};
    for (double* field : fields) {
      const double mantissa = double(rng() % 2000001) / 1000.0 - 1000.0;  // 3 decimals, or a random double
      *field =
          rng() % 3 == 0 ? mantissa : mantissa * std::pow(10.0, int(rng() % 32) - 17) * (1 + 1e-9 * double(rng() % 7));
      written.push_back(*field);
    }
  }
  char* text = nullptr;
  std::size_t size = 0;
  std::FILE* memory = open_memstream(&text, &size);
  write_trajectory_csv(memory, samples);
  std::fclose(memory);
  std::istringstream in(std::string(text, size));
  std::free(text);
  std::string line;
  std::getline(in, line);  // the header
  std::size_t n = 0, exact = 0;
  while (std::getline(in, line)) {
    std::istringstream row(line);
    std::string cell;
    std::getline(row, cell, ',');  // the time
    while (std::getline(row, cell, ',')) {
      ASSERT_LT(n, written.size());
      const double value = written[n++];
      char expected[40];
      std::snprintf(expected, sizeof expected, "%.12g", value);
      if (cell == expected) {
        ++exact;
        continue;
      }
      // Otherwise the same notation, one unit away in the twelfth significant digit at most.
      const double got = std::stod(cell), printf_value = std::stod(expected);
      EXPECT_EQ(cell.find('e') == std::string::npos, std::string(expected).find('e') == std::string::npos)
          << cell << " vs " << expected;
      EXPECT_LE(std::abs(got - printf_value), 1.0000001e-11 * std::abs(printf_value)) << cell << " vs " << expected;
    }
  }
  EXPECT_EQ(n, written.size());
  EXPECT_GT(double(exact), 0.99 * double(n));
}

TEST(TrajectoryCsv, BadCsvIsRejected) {
  EXPECT_TRUE(contains(test::input_error_of([] { (void)parse_trajectory_csv("a,b\n1,2\n", "f.csv"); }), "header"));
  const std::string header = std::string(kTrajectoryCsvHeader) + "\n";
  EXPECT_TRUE(
      contains(test::input_error_of([&] { (void)parse_trajectory_csv(header + "1,2,3\n", "f.csv"); }), "line 2"));
  EXPECT_TRUE(contains(test::input_error_of([&] { (void)parse_trajectory_csv(header, "f.csv"); }), "no rows"));
}

TEST(TrajectoryCsv, FailedWriteLeavesNoFile) {
  const std::string path = "/nonexistent_dir_flatnav/out.csv";
  EXPECT_TRUE(contains(test::input_error_of([&] { write_trajectory_csv(path, {}); }), "cannot be written"));
  EXPECT_FALSE(fs::exists(path));
}

TEST(TrajectorySampling, StepsByDtAndEndsExactlyAtTheEnd) {
  const FlatConstants k = test::cmu();
  const PlanarSolution sol =
      solve_planar(k, planar_problem(test::rest_keyframe(0, 0, 0), test::rest_keyframe(1.005, 1, 0)), 1.005);
  ASSERT_EQ(sol.status, SolveStatus::kOk);
  const auto samples = sample_trajectory(k, sol.segment, 0.0, 0.01);
  ASSERT_EQ(samples.size(), 102u);  // 0, 0.01, ..., 1.00, then 1.005
  EXPECT_NEAR(samples[100].t_s, 1.0, 1e-12);
  EXPECT_EQ(samples.back().t_s, 1.005);
  EXPECT_NEAR(samples.back().x.x_m, 1.0, 1e-9);
}

}  // namespace
}  // namespace flatnav
