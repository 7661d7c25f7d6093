#pragma once
// The prepared map, cached beside the map file: its grid, its clearance field
// and the footprint grids (fine and coarse) of the footprints planned with, as
// arrays in one binary file that is mapped back lazily (a page is read from
// the file when a query first touches it), so that a later plan on the same
// map starts in milliseconds instead of rebuilding them. The cache records a
// hash of the map's content (its files' bytes and how they are read) and is
// refused when that no longer matches, when it holds another footprint, or when
// it is not a whole cache of this version. Native byte order: a cache is for
// the machine that wrote it. Its arrays are trusted once its header checks out
// (flatnav writes it atomically); it is a cache, never an input of its own.

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "flatnav/io/map_readers.hpp"
#include "flatnav/maps/clearance.hpp"
#include "flatnav/maps/footprint_grid.hpp"

namespace flatnav::io {

/// The cache's path for a map file: beside it, its name and ".flatnav-cache".
[[nodiscard]] std::string map_cache_path(const std::string& map_path);

/// A hash of what the map's grid is made from: the bytes of its files (a map_server YAML and its
/// image, or the one map file), the options and robot height it is read with, and whether unknown
/// cells block. Throws InputError as reading the map would (a missing file).
[[nodiscard]] std::uint64_t map_content_hash(const std::string& map_path, const RobotModel& robot,
                                             const MapLoadOptions& options, bool unknown_is_obstacle = true);

/// One footprint's grids, as a PlanningMap holds them.
struct CachedFootprint {
  double radius_m = 0.0;
  FootprintGrid fine;
  FootprintGrid coarse;
};

struct CachedMap {
  OccupancyGrid grid;
  std::unique_ptr<ClearanceField> field;  ///< The footprints' grids refer to it: it does not move.
  std::vector<CachedFootprint> footprints;

  /// The footprint of this radius (exactly), or null.
  [[nodiscard]] const CachedFootprint* footprint(double radius_m) const;
};

/// The grids of one footprint to write: a PlanningMap's footprint() and coarse_footprint().
struct FootprintGrids {
  double radius_m = 0.0;
  const FootprintGrid* fine = nullptr;
  const FootprintGrid* coarse = nullptr;
};

/// Writes the cache atomically (a failure leaves no partial file). At most kMaxCachedFootprints.
/// Throws InputError naming the path when it cannot be written.
void write_map_cache(const std::string& path, std::uint64_t content_hash, const OccupancyGrid& grid,
                     const ClearanceField& field, const std::vector<FootprintGrids>& footprints);
inline constexpr int kMaxCachedFootprints = 4;

/// The cache at `path`, mapped, when it was written by this version for a map of this content hash;
/// otherwise nullopt, and `why` says why in a few words (no such file, not a flatnav map cache,
/// written for another version, the map changed since, truncated).
[[nodiscard]] std::optional<CachedMap> read_map_cache(const std::string& path, std::uint64_t content_hash,
                                                      std::string& why);

}  // namespace flatnav::io
