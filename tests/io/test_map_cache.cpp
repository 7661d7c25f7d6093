// The map cache: a cache written and mapped back holds the same grid, clearance field and footprint
// grids as built afresh; a changed map, a truncated, damaged or foreign file is refused, with why.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <random>

#include "flatnav/io/map_cache.hpp"
#include "flatnav/io/map_writer.hpp"
#include "flatnav/maps/generated_map.hpp"

namespace flatnav {
namespace {

namespace fs = std::filesystem;

constexpr double kRadius_m = 0.25, kGrown_m = 0.30;

/// A map_server map of a generated room in a scratch folder of its own.
struct RoomOnDisk {
  explicit RoomOnDisk(const std::string& name) {
    dir = fs::temp_directory_path() / ("flatnav_map_cache_" + name + "_" + std::to_string(::getpid()));
    fs::create_directories(dir);
    yaml = (dir / "room.yaml").string();
    grid = generated_room(4);
    write_map_server(yaml, grid);
    cache = io::map_cache_path(yaml);
  }
  ~RoomOnDisk() { fs::remove_all(dir); }
  [[nodiscard]] std::uint64_t hash() const { return io::map_content_hash(yaml, RobotModel{}, {}); }
  /// Writes the cache for the map as read back (the footprint grids of both radii).
  void write_cache() const {
    const OccupancyGrid read = load_map(yaml, RobotModel{}, {});
    const ClearanceField field(read);
    const FootprintGrid plain(field, kRadius_m), grown(field, kGrown_m);
    const FootprintGrid plain_coarse = plain.coarsened(4), grown_coarse = grown.coarsened(4);
    io::write_map_cache(cache, hash(), read, field,
                        {{kRadius_m, &plain, &plain_coarse}, {kGrown_m, &grown, &grown_coarse}});
  }
  fs::path dir;
  std::string yaml, cache;
  OccupancyGrid grid;
};

void expect_same_grid(const FootprintGrid& a, const FootprintGrid& b) {
  ASSERT_EQ(a.width(), b.width());
  ASSERT_EQ(a.height(), b.height());
  EXPECT_EQ(a.resolution_m(), b.resolution_m());
  for (int iy = 0; iy < a.height(); ++iy)
    for (int ix = 0; ix < a.width(); ++ix) {
      ASSERT_EQ(a.component(ix, iy), b.component(ix, iy)) << ix << "," << iy;
      if (a.free(ix, iy)) {
        ASSERT_EQ(a.moves(a.index(ix, iy)), b.moves(b.index(ix, iy))) << ix << "," << iy;
      }
    }
}

TEST(MapCache, HoldsWhatIsBuiltAfresh) {
  const RoomOnDisk room("same");
  room.write_cache();
  std::string why;
  const auto cached = io::read_map_cache(room.cache, room.hash(), why);
  ASSERT_TRUE(cached) << why;
  const OccupancyGrid read = load_map(room.yaml, RobotModel{}, {});
  EXPECT_EQ(cached->grid.width, read.width);
  EXPECT_EQ(cached->grid.origin_x_m, read.origin_x_m);
  EXPECT_EQ(cached->grid.cells, read.cells);
  const ClearanceField fresh(read);
  const ClearanceField& field = *cached->field;
  EXPECT_EQ(field.max_clearance_m(), fresh.max_clearance_m());
  for (int iy = 0; iy < read.height; ++iy)
    for (int ix = 0; ix < read.width; ++ix) ASSERT_EQ(field.cell_distance_m(ix, iy), fresh.cell_distance_m(ix, iy));
  std::mt19937 rng(3);  // the exact query, which reads the row index, at random points
  std::uniform_real_distribution<double> ux(0.0, read.width * read.resolution_m),
      uy(0.0, read.height * read.resolution_m);
  for (int i = 0; i < 2000; ++i) {
    const double x = ux(rng), y = uy(rng);
    ASSERT_EQ(field.clearance_m(x, y, 2.0), fresh.clearance_m(x, y, 2.0)) << x << "," << y;
  }
  for (const double r : {kRadius_m, kGrown_m}) {
    const io::CachedFootprint* f = cached->footprint(r);
    ASSERT_NE(f, nullptr) << r;
    const FootprintGrid grid(fresh, r);
    expect_same_grid(f->fine, grid);
    expect_same_grid(f->coarse, grid.coarsened(4));
  }
  EXPECT_EQ(cached->footprint(0.2), nullptr);
}

TEST(MapCache, AnUpdateOfAMappedFieldIsTheFreshFieldsUpdate) {
  const RoomOnDisk room("update");
  room.write_cache();
  std::string why;
  auto cached = io::read_map_cache(room.cache, room.hash(), why);
  ASSERT_TRUE(cached) << why;
  OccupancyGrid changed = cached->grid;
  std::vector<CellIndex> cells;
  for (int ix = 20; ix < 30; ++ix) changed.at(ix, 30) = Cell::kOccupied, cells.push_back({ix, 30});
  cached->field->update(changed, cells);
  const ClearanceField fresh(changed);
  for (int iy = 0; iy < changed.height; ++iy)
    for (int ix = 0; ix < changed.width; ++ix)
      ASSERT_EQ(cached->field->cell_distance_m(ix, iy), fresh.cell_distance_m(ix, iy)) << ix << "," << iy;
  // The file itself is untouched (the mapping is private): it still reads as the map it was written for.
  const auto again = io::read_map_cache(room.cache, room.hash(), why);
  ASSERT_TRUE(again) << why;
  EXPECT_EQ(again->field->cell_distance_m(25, 30), ClearanceField(room.grid).cell_distance_m(25, 30));
}

TEST(MapCache, AChangedMapIsRefusedAsStale) {
  RoomOnDisk room("stale");
  room.write_cache();
  const std::uint64_t before = room.hash();
  room.grid.at(10, 10) = room.grid.at(10, 10) == Cell::kFree ? Cell::kOccupied : Cell::kFree;
  write_map_server(room.yaml, room.grid);  // the image changes, the cache does not
  EXPECT_NE(room.hash(), before);
  std::string why;
  EXPECT_FALSE(io::read_map_cache(room.cache, room.hash(), why));
  EXPECT_NE(why.find("stale"), std::string::npos) << why;
}

TEST(MapCache, TruncatedDamagedForeignAndMissingFilesAreRefused) {
  const RoomOnDisk room("bad");
  room.write_cache();
  const auto size = fs::file_size(room.cache);
  std::string why;
  fs::resize_file(room.cache, size - 5000);
  EXPECT_FALSE(io::read_map_cache(room.cache, room.hash(), why));
  EXPECT_NE(why.find("truncated"), std::string::npos) << why;
  room.write_cache();
  {
    std::fstream f(room.cache, std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(40);  // inside the header's numbers
    f.put('\x7f');
  }
  EXPECT_FALSE(io::read_map_cache(room.cache, room.hash(), why));
  EXPECT_NE(why.find("damaged"), std::string::npos) << why;
  std::ofstream(room.cache, std::ios::binary) << "P5\n2 2\n255\nabcd";
  EXPECT_FALSE(io::read_map_cache(room.cache, room.hash(), why));
  EXPECT_NE(why.find("not a flatnav map cache"), std::string::npos) << why;
  fs::remove(room.cache);
  EXPECT_FALSE(io::read_map_cache(room.cache, room.hash(), why));
  EXPECT_NE(why.find("no such file"), std::string::npos) << why;
}

}  // namespace
}  // namespace flatnav
