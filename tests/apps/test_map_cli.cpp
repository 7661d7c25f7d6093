// `flatnav map` through the real executable: the JSON line, the picture, bad input.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "../test_support.hpp"
#include "cli_support.hpp"

namespace flatnav {
namespace {

using namespace flatnav::cli_test;

TEST(MapCli, ReportsAMapServerMapAndDrawsIt) {
  const std::string depot = test::data_map("depot.yaml");
  const fs::path svg = work_dir() / "depot.svg";
  fs::remove(svg);
  const CliRun r = flatnav("map --map " + depot + " --svg " + svg.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(json_number(r.out, "width"), 604);
  EXPECT_EQ(json_number(r.out, "height"), 307);
  EXPECT_EQ(json_number(r.out, "resolution_m"), 0.05);
  EXPECT_EQ(
      json_number(r.out, "free_cells") + json_number(r.out, "occupied_cells") + json_number(r.out, "unknown_cells"),
      604 * 307);
  EXPECT_GT(json_number(r.out, "max_clearance_m"), 1.0);
  EXPECT_NE(r.out.find("\"origin\": ["), std::string::npos);
  const std::string text = slurp(svg);
  EXPECT_NE(text.find("data:image/png;base64,"), std::string::npos);
  EXPECT_NE(text.find(" m</text>"), std::string::npos);  // the metre scale
}

TEST(MapCli, AGeneratedRoomIsWrittenAsAMapServerMapThatTheOtherCommandsRead) {
  const fs::path yaml = work_dir() / "room7.yaml", pgm = work_dir() / "room7.pgm";
  fs::remove(yaml), fs::remove(pgm);
  const CliRun made = flatnav("map --generated-room 7 --out " + yaml.string());
  ASSERT_EQ(made.exit_code, 0) << made.err;
  ASSERT_TRUE(fs::exists(pgm));
  const CliRun read = flatnav("map --map " + yaml.string());
  ASSERT_EQ(read.exit_code, 0) << read.err;
  EXPECT_EQ(read.out, made.out);  // the same size, cells and clearance
  for (const std::string& bad : {std::string("map"), "map --generated-room 7 --map " + yaml.string(),
                                 "map --generated-room 7 --out " + (work_dir() / "room7.pgm").string(),
                                 std::string("map --generated-room -1")}) {
    const CliRun r = flatnav(bad);
    EXPECT_EQ(r.exit_code, 2) << bad << ": " << r.out;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << bad << ": " << r.err;
  }
}

TEST(MapCli, ReadsOctoMapWithAHeightBandAndMovingAiWithAResolution) {
  const std::string octree = test::data_map("geb079.bt"), arena = test::data_map("arena.map");
  const CliRun low = flatnav("map --map " + octree + " --height-band 0.1,0.5");
  const CliRun high = flatnav("map --map " + octree + " --height-band 0.1,1.5");
  ASSERT_EQ(low.exit_code, 0) << low.err;
  ASSERT_EQ(high.exit_code, 0) << high.err;
  EXPECT_EQ(std::count(low.err.begin(), low.err.end(), '\n'), 0) << "octomap's own chatter leaked: " << low.err;
  // A taller slice can only see more occupied cells.
  EXPECT_GE(json_number(high.out, "occupied_cells"), json_number(low.out, "occupied_cells"));
  const CliRun a = flatnav("map --map " + arena + " --resolution 0.5");
  ASSERT_EQ(a.exit_code, 0) << a.err;
  EXPECT_EQ(json_number(a.out, "resolution_m"), 0.5);
  EXPECT_EQ(json_number(a.out, "width"), 49);
}

struct BadMap {
  const char* name;
  std::string yaml;  // written as <name>.yaml next to ok.pgm / bad images; empty: use args only
  std::string args;
};

void PrintTo(const BadMap& c, std::ostream* os) { *os << c.name; }

class MapCliBadInput : public ::testing::TestWithParam<BadMap> {};

TEST_P(MapCliBadInput, ExitsTwoWithOneLineAndNoPicture) {
  const BadMap& c = GetParam();
  write("ok.pgm", "P5\n2 2\n255\n\xff\xff\xff\xff");
  write("truncated.pgm", "P5\n20 20\n255\n\xff\xff");
  write("wide.pgm", "P5\n2 2\n65535\n\xff\xff\xff\xff\xff\xff\xff\xff");
  write("text.pgm", "hello, not an image\n");
  write("not.bt", "hello, not an octree\n");
  std::string args = c.args;
  if (!c.yaml.empty()) args = "--map " + write(std::string(c.name) + ".yaml", c.yaml).string() + " " + args;
  const fs::path svg = work_dir() / (std::string(c.name) + ".svg");
  fs::remove(svg);
  const CliRun r = flatnav("map " + args + " --svg " + svg.string());
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_FALSE(fs::exists(svg));
}

INSTANTIATE_TEST_SUITE_P(
    Cases, MapCliBadInput,
    ::testing::Values(BadMap{"missing_map", "", "--map /nonexistent/map.yaml"},
                      BadMap{"missing_image", "image: nothing.pgm\nresolution: 0.05\n", ""},
                      BadMap{"truncated_image", "image: truncated.pgm\nresolution: 0.05\n", ""},
                      BadMap{"not_pgm", "image: text.pgm\nresolution: 0.05\n", ""},
                      BadMap{"wrong_maxval", "image: wide.pgm\nresolution: 0.05\n", ""},
                      BadMap{"no_resolution", "image: ok.pgm\n", ""},
                      BadMap{"negative_resolution", "image: ok.pgm\nresolution: -1\n", ""},
                      BadMap{"nan_resolution", "image: ok.pgm\nresolution: .nan\n", ""},
                      BadMap{"threshold_above_one", "image: ok.pgm\nresolution: 0.05\noccupied_thresh: 2\n", ""},
                      BadMap{"malformed_yaml", "image: [ok.pgm\n", ""},
                      BadMap{"not_an_octree", "", "--map " + (work_dir() / "not.bt").string()},
                      BadMap{"unknown_extension", "", "--map /etc/hostname"},
                      BadMap{"bad_height_band", "", "--map " + (work_dir() / "not.bt").string() + " --height-band 1,x"},
                      BadMap{"zero_resolution_option", "image: ok.pgm\nresolution: 0.05\n", "--resolution 0"}),
    [](const auto& info) { return std::string(info.param.name); });

TEST(MapCli, AHeightBandWithNoCellsIsBadInput) {
  const std::string octree = test::data_map("geb079.bt");
  const CliRun r = flatnav("map --map " + octree + " --height-band 40,41");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("no known voxels"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace flatnav
