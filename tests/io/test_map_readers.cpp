#include <gtest/gtest.h>

#include <octomap/OcTree.h>
#include <unistd.h>
#include <filesystem>

#include "../maps/maps_test_support.hpp"
#include "flatnav/io/map_readers.hpp"
#include "flatnav/io/map_writer.hpp"
#include "flatnav/maps/generated_map.hpp"

namespace flatnav {
namespace {

using test::input_error_of;
using test::write_file;

bool has(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

std::string p5(int w, int h, const std::string& pixels, int maxval = 255) {
  return "P5\n# a comment\n" + std::to_string(w) + " " + std::to_string(h) + "\n" + std::to_string(maxval) + "\n" +
         pixels;
}

TEST(MapServerWriter, AGridWrittenReadsBackCellForCell) {
  OccupancyGrid grid = generated_room(9);
  grid.origin_x_m = -3.25, grid.origin_y_m = 0.1;  // not exact in binary: the YAML must keep it
  for (int ix = 0; ix < 40; ++ix) grid.at(ix, 5) = Cell::kUnknown;
  grid.at(0, 0) = Cell::kOccupied, grid.at(grid.width - 1, grid.height - 1) = Cell::kFree;
  const auto dir = std::filesystem::temp_directory_path() / ("flatnav_map_writer_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::string yaml = (dir / "room.yaml").string();
  write_map_server(yaml, grid);
  ASSERT_TRUE(std::filesystem::exists(dir / "room.pgm"));
  const OccupancyGrid back = read_map_server(yaml);
  EXPECT_EQ(back.width, grid.width);
  EXPECT_EQ(back.height, grid.height);
  EXPECT_EQ(back.resolution_m, grid.resolution_m);
  EXPECT_EQ(back.origin_x_m, grid.origin_x_m);
  EXPECT_EQ(back.origin_y_m, grid.origin_y_m);
  EXPECT_TRUE(back.cells == grid.cells);
  EXPECT_EQ(count_cells(back).unknown, 40);
  std::filesystem::remove_all(dir);
}

TEST(Pgm, ReadsBinaryAndAsciiWithComments) {
  const PgmImage a = parse_pgm(p5(3, 2, std::string("\x00\x10\x20\x30\x40\xff", 6)), "a.pgm");
  EXPECT_EQ(a.width, 3);
  EXPECT_EQ(a.height, 2);
  EXPECT_EQ(a.pixels[1], 0x10);
  EXPECT_EQ(a.pixels[5], 255);
  const PgmImage b = parse_pgm("P2\n2 2 # size\n15\n0 5\n10 15\n", "b.pgm");
  EXPECT_EQ(b.maxval, 15);
  EXPECT_EQ(b.pixels[3], 15);
}

TEST(Pgm, BadImagesAreRejected) {
  EXPECT_TRUE(has(input_error_of([] { (void)parse_pgm("P6\n1 1\n255\nabc", "x.pgm"); }), "not a PGM"));
  EXPECT_TRUE(has(input_error_of([] { (void)parse_pgm(p5(4, 4, "abc"), "x.pgm"); }), "truncated"));
  EXPECT_TRUE(has(input_error_of([] { (void)parse_pgm("P5\n4 4\n", "x.pgm"); }), "truncated"));
  EXPECT_TRUE(has(input_error_of([] { (void)parse_pgm(p5(1, 1, "a", 65535), "x.pgm"); }), "maxval"));
  EXPECT_TRUE(has(input_error_of([] { (void)parse_pgm(p5(1, 1, "a", 0), "x.pgm"); }), "maxval"));
  EXPECT_TRUE(has(input_error_of([] { (void)parse_pgm("P5\n-3 4\n255\n", "x.pgm"); }), "whole number"));
  EXPECT_TRUE(has(input_error_of([] { (void)parse_pgm(p5(1, 1, "\xff", 100), "x.pgm"); }), "above maxval"));
  // Found by fuzzing: a few bytes claiming a huge image must fail fast, without allocating it.
  EXPECT_TRUE(has(input_error_of([] { (void)parse_pgm("P5 9000 9000 255 ", "x.pgm"); }), "truncated"));
  EXPECT_TRUE(has(input_error_of([] { (void)parse_pgm("P2 9000 9000 255 1 2 3", "x.pgm"); }), "truncated"));
  // Past the cell limit every grid is refused by its count, whatever the file holds.
  EXPECT_TRUE(has(input_error_of([] { (void)parse_pgm("P5 16000 16000 255 ", "x.pgm"); }), "the limit is 1e+08"));
  // And a side longer than the distance transform's rows can be, however few its cells.
  EXPECT_TRUE(has(input_error_of([] { (void)parse_pgm("P5 1000001 2 255 ", "x.pgm"); }),
                  "1000001 x 2 cells: a side may have at most 1000000 cells"));
  EXPECT_TRUE(has(input_error_of([] { (void)parse_pgm("P5 3 1000001 255 ", "x.pgm"); }),
                  "3 x 1000001 cells: a side may have at most 1000000 cells"));
}

TEST(MapServer, FollowsMapServerSemantics) {
  // One image row: shades 0 (black), 100, 128, 200, 254, 255 (white). Thresholds 0.65 / 0.196.
  write_file("row.pgm", p5(6, 2, std::string("\x00\x64\x80\xc8\xfe\xff\x00\x00\x00\x00\x00\x00", 12)));
  const std::string yaml = write_file("row.yaml",
                                      "image: row.pgm\nresolution: 0.5\norigin: [1.0, -2.0, 0.0]\n"
                                      "occupied_thresh: 0.65\nfree_thresh: 0.196\n")
                               .string();
  const OccupancyGrid g = read_map_server(yaml);
  EXPECT_EQ(g.width, 6);
  EXPECT_EQ(g.resolution_m, 0.5);
  EXPECT_EQ(g.origin_x_m, 1.0);
  EXPECT_EQ(g.origin_y_m, -2.0);
  // The first image row is the top of the map: grid row 1. p = (255 - v) / 255.
  const int shades[6] = {0, 100, 128, 200, 254, 255};
  for (int ix = 0; ix < 6; ++ix) {
    const double p = (255.0 - shades[ix]) / 255.0;
    const Cell expected = p > 0.65 ? Cell::kOccupied : p < 0.196 ? Cell::kFree : Cell::kUnknown;
    EXPECT_EQ(g.at(ix, 1), expected) << "shade " << shades[ix];
    EXPECT_EQ(g.at(ix, 0), Cell::kOccupied);  // the black bottom row
  }
  // negate: p = v / 255.
  write_file("neg.yaml", "image: row.pgm\nresolution: 0.5\nnegate: 1\noccupied_thresh: 0.65\nfree_thresh: 0.196\n");
  const OccupancyGrid n = read_map_server((test::maps_tmp() / "neg.yaml").string());
  EXPECT_EQ(n.at(0, 1), Cell::kFree);
  EXPECT_EQ(n.at(5, 1), Cell::kOccupied);
  // scale: in-between cells by p >= 0.5; raw: the value itself.
  write_file("scale.yaml", "image: row.pgm\nresolution: 0.5\nmode: scale\n");
  const OccupancyGrid s = read_map_server((test::maps_tmp() / "scale.yaml").string());
  EXPECT_EQ(s.at(1, 1), Cell::kOccupied);  // p = 155/255 = 0.61, between the thresholds, >= 0.5
  EXPECT_EQ(s.at(2, 1), Cell::kFree);      // p = 127/255 = 0.498, between the thresholds, < 0.5
  write_file("raw.yaml", "image: row.pgm\nresolution: 0.5\nmode: raw\n");
  const OccupancyGrid r = read_map_server((test::maps_tmp() / "raw.yaml").string());
  EXPECT_EQ(r.at(0, 1), Cell::kFree);
  EXPECT_EQ(r.at(1, 1), Cell::kOccupied);
  EXPECT_EQ(r.at(5, 1), Cell::kUnknown);
}

TEST(MapServer, EveryModeWithAndWithoutNegateReadsTheImageAsMapServerDoes) {
  // map_server: the shade is negated first (255 - v) in every mode; raw then takes the shade itself
  // as the value (255: unknown; flatnav counts 50 and up as occupied); trinary and scale take
  // p = (255 - shade) / 255 against the thresholds, scale splitting the band between them at 0.5.
  const int shades[8] = {0, 1, 49, 50, 100, 128, 200, 255};
  std::string row;
  for (int v : shades) row += static_cast<char>(v);
  write_file("modes.pgm", p5(8, 1, row));
  for (const std::string mode : {"trinary", "scale", "raw"}) {
    for (int negate : {0, 1}) {
      const std::string yaml = write_file("modes.yaml", "image: modes.pgm\nresolution: 1\nmode: " + mode +
                                                            "\nnegate: " + std::to_string(negate) +
                                                            "\noccupied_thresh: 0.65\nfree_thresh: 0.196\n")
                                   .string();
      const OccupancyGrid g = read_map_server(yaml);
      for (int ix = 0; ix < 8; ++ix) {
        const int shade = negate ? 255 - shades[ix] : shades[ix];
        const double p = (255.0 - shade) / 255.0;
        Cell expected = p > 0.65 ? Cell::kOccupied : p < 0.196 ? Cell::kFree : Cell::kUnknown;
        if (mode == "scale" && expected == Cell::kUnknown) expected = p >= 0.5 ? Cell::kOccupied : Cell::kFree;
        if (mode == "raw") expected = shade == 255 ? Cell::kUnknown : shade >= 50 ? Cell::kOccupied : Cell::kFree;
        EXPECT_EQ(g.at(ix, 0), expected) << mode << " negate " << negate << " shade " << shades[ix];
      }
    }
  }
}

TEST(MapServer, BadYamlIsRejected) {
  write_file("ok.pgm", p5(2, 2, "\xff\xff\xff\xff"));
  auto error = [](const std::string& yaml) {
    const std::string path = write_file("bad.yaml", yaml).string();
    return input_error_of([&] { (void)read_map_server(path); });
  };
  EXPECT_TRUE(has(error("image: ok.pgm\n"), "resolution is missing"));
  EXPECT_TRUE(has(error("image: ok.pgm\nresolution: -0.05\n"), "positive"));
  EXPECT_TRUE(has(error("image: ok.pgm\nresolution: .nan\n"), "finite"));
  EXPECT_TRUE(has(error("image: ok.pgm\nresolution: 0.05\noccupied_thresh: 1.5\n"), "[0, 1]"));
  EXPECT_TRUE(has(error("image: ok.pgm\nresolution: 0.05\nfree_thresh: -0.1\n"), "[0, 1]"));
  EXPECT_TRUE(has(error("image: missing.pgm\nresolution: 0.05\n"), "no such file"));
  EXPECT_TRUE(has(error("resolution: 0.05\n"), "image is missing"));
  EXPECT_TRUE(has(error("image: ok.pgm\nresolution: 0.05\nmode: fancy\n"), "mode"));
  EXPECT_TRUE(has(error("image: ok.pgm\nresolution: 0.05\norigin: [0, 0, 0.5]\n"), "rotated"));
  EXPECT_TRUE(has(error("image: ok.pgm\nresolution: [0.05\n"), "malformed YAML"));
}

TEST(MapServer, RealNav2MapsLoadWithTheirDocumentedSizes) {
  const std::string depot = test::data_map("depot.yaml"), warehouse = test::data_map("warehouse.yaml");
  const std::string benchmark = test::data_map("100by100_15.yaml");
  const OccupancyGrid d = read_map_server(depot);
  EXPECT_EQ(d.width, 604);
  EXPECT_EQ(d.height, 307);
  EXPECT_EQ(d.resolution_m, 0.05);
  const OccupancyGrid w = read_map_server(warehouse);
  EXPECT_EQ(w.width, 1006);
  EXPECT_EQ(w.height, 1674);
  EXPECT_EQ(w.origin_x_m, -15.1);
  const OccupancyGrid b = read_map_server(benchmark);  // negate: 1, mostly free
  EXPECT_EQ(b.width, 2000);
  const CellCounts counts = count_cells(b);
  EXPECT_GT(counts.free, counts.occupied);
  EXPECT_EQ(counts.unknown, 0);
}

TEST(MovingAi, ReadsRowsTopDownAndRejectsBadFiles) {
  const std::string path = write_file("m.map", "type octile\nheight 2\nwidth 3\nmap\n.@.\nT.G\n").string();
  const OccupancyGrid g = read_moving_ai(path, 0.5);
  EXPECT_EQ(g.resolution_m, 0.5);
  EXPECT_EQ(g.at(1, 1), Cell::kOccupied);  // '@' in the first (top) row
  EXPECT_EQ(g.at(0, 0), Cell::kOccupied);  // 'T'
  EXPECT_EQ(g.at(2, 0), Cell::kFree);      // 'G'
  const std::string short_row = write_file("s.map", "type octile\nheight 2\nwidth 3\nmap\n...\n..\n").string();
  EXPECT_TRUE(has(input_error_of([&] { (void)read_moving_ai(short_row); }), "row 2"));
  const std::string junk = write_file("j.map", "hello\n").string();
  EXPECT_TRUE(has(input_error_of([&] { (void)read_moving_ai(junk); }), "Moving AI"));
}

std::string write_octree(const std::string& name, const std::vector<std::pair<octomap::point3d, bool>>& voxels) {
  octomap::OcTree tree(0.1);
  for (const auto& [p, occupied] : voxels) tree.updateNode(p, occupied);
  const std::string path = (test::maps_tmp() / name).string();
  tree.writeBinary(path);
  return path;
}

TEST(OctoMap, ProjectsTheHeightBandWithOccupiedWinning) {
  const std::string path = write_octree("t.bt", {{{0.05, 0.05, 0.55}, false},
                                                 {{0.05, 0.05, 1.05}, true},    // same column: occupied wins
                                                 {{0.35, 0.05, 0.55}, false},   // free only
                                                 {{0.65, 0.05, 2.55}, true},    // above the band: ignored
                                                 {{0.95, 0.05, 0.05}, true}});  // floor: below the band
  const OccupancyGrid g = read_octomap(path, 0.1, 1.5);
  const auto cell = [&](double x, double y) {
    const CellIndex c = g.cell_of(x, y);
    return g.at(c.ix, c.iy);
  };
  EXPECT_EQ(g.resolution_m, 0.1);
  EXPECT_EQ(cell(0.05, 0.05), Cell::kOccupied);
  EXPECT_EQ(cell(0.35, 0.05), Cell::kFree);
  EXPECT_EQ(cell(0.65, 0.05), Cell::kUnknown);
  EXPECT_EQ(cell(0.95, 0.05), Cell::kUnknown);
}

TEST(OctoMap, BadOctreesAreRejected) {
  const std::string text = write_file("not.bt", "this is not an octree\n").string();
  EXPECT_TRUE(has(input_error_of([&] { (void)read_octomap(text, 0.1, 1.5); }), "not an OctoMap"));
  const std::string empty = write_octree("empty.bt", {});
  EXPECT_FALSE(input_error_of([&] { (void)read_octomap(empty, 0.1, 1.5); }).empty());
  const std::string high = write_octree("high.bt", {{{0.05, 0.05, 3.05}, true}});
  EXPECT_TRUE(has(input_error_of([&] { (void)read_octomap(high, 0.1, 1.5); }), "no known voxels"));
  EXPECT_TRUE(has(input_error_of([&] { (void)read_octomap(high, 1.5, 0.1); }), "z_max > z_min"));
}

TEST(MovingAi, AHeaderClaimingMoreCellsThanTheFileHoldsIsRejectedBeforeAllocating) {
  // 9000 x 9000 (within the cell limit) from two cells of text: refused from the header and the file length.
  EXPECT_TRUE(
      has(input_error_of([&] { (void)parse_moving_ai("type octile\nheight 9000\nwidth 9000\nmap\n..\n", "m"); }),
          "shorter"));
  // 100000 x 100000, 1e10 cells: refused by the count.
  EXPECT_TRUE(
      has(input_error_of([&] { (void)parse_moving_ai("type octile\nheight 100000\nwidth 100000\nmap\n..\n", "m"); }),
          "the limit is 1e+08"));
}

TEST(OctoMap, FuzzFindingsAreRejectedOrReadCleanly) {
  // From scripts/fuzz.sh: an .ot tree whose keys cannot address the height band made octomap's box
  // iterator call through a null tree (UBSan). Each must now parse or give a one-line InputError.
  for (const auto& entry : std::filesystem::directory_iterator(FLATNAV_SOURCE_DIR "/tests/fuzz/regressions")) {
    if (entry.path().string().find("octomap") == std::string::npos) continue;
    SCOPED_TRACE(entry.path().string());
    try {
      const OccupancyGrid g = read_octomap(entry.path().string(), 0.1, 1.5);
      EXPECT_EQ(g.cells.size(), std::size_t(g.width) * g.height);
    } catch (const InputError& e) {
      EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos);
    }
  }
}

TEST(OctoMap, TheRealBuildingLoads) {
  const std::string path = test::data_map("geb079.bt");
  const OccupancyGrid g = read_octomap(path, kFloorClearance_m, 1.5);
  EXPECT_NEAR(g.resolution_m, 0.08, 1e-9);
  const CellCounts counts = count_cells(g);
  EXPECT_GT(counts.free, 1000);
  EXPECT_GT(counts.occupied, 1000);
}

}  // namespace
}  // namespace flatnav
