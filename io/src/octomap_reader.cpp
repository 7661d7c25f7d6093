#include <fcntl.h>
#include <octomap/AbstractOcTree.h>
#include <octomap/OcTree.h>
#include <unistd.h>

#include <cmath>
#include <memory>
#include <sstream>

#include "flatnav/io/map_readers.hpp"
#include "yaml_helpers.hpp"

namespace flatnav {
namespace {

/// OctoMap prints progress and its own errors on stderr; the CLI promises one line. Silence it while reading.
class SilencedStderr {
 public:
  SilencedStderr() : saved_(dup(STDERR_FILENO)) {
    const int null = open("/dev/null", O_WRONLY);
    if (null >= 0) dup2(null, STDERR_FILENO), close(null);
  }
  ~SilencedStderr() {
    if (saved_ >= 0) dup2(saved_, STDERR_FILENO), close(saved_);
  }
  SilencedStderr(const SilencedStderr&) = delete;
  SilencedStderr& operator=(const SilencedStderr&) = delete;

 private:
  int saved_;
};

/// The tree in the bytes: binary (.bt) or full (.ot) OctoMap, told apart by their header line.
std::unique_ptr<octomap::OcTree> read_tree(const std::string& bytes) {
  SilencedStderr quiet;
  std::istringstream in(bytes);
  if (bytes.rfind("# Octomap OcTree binary file", 0) == 0) {
    auto tree = std::make_unique<octomap::OcTree>(0.1);
    if (!tree->readBinary(in)) return nullptr;
    return tree;
  }
  if (bytes.rfind("# Octomap OcTree file", 0) != 0) return nullptr;
  std::unique_ptr<octomap::AbstractOcTree> any(octomap::AbstractOcTree::read(in));
  if (dynamic_cast<octomap::OcTree*>(any.get()))
    return std::unique_ptr<octomap::OcTree>(static_cast<octomap::OcTree*>(any.release()));
  return nullptr;
}

}  // namespace

OccupancyGrid read_octomap(const std::string& path, double z_min_m, double z_max_m) {
  return parse_octomap(io::read_text_file(path), path, z_min_m, z_max_m);
}

OccupancyGrid parse_octomap(const std::string& bytes, const std::string& path, double z_min_m, double z_max_m) {
  if (!(z_max_m > z_min_m) || !std::isfinite(z_min_m) || !std::isfinite(z_max_m)) {
    throw InputError(path, "the height band must have z_max > z_min, both finite");
  }
  const std::unique_ptr<octomap::OcTree> tree = read_tree(bytes);
  if (!tree) throw InputError(path, "not an OctoMap occupancy octree (.bt binary or .ot OcTree)");
  if (tree->size() == 0) throw InputError(path, "the octree is empty");
  double min_x, min_y, min_z, max_x, max_y, max_z;
  tree->getMetricMin(min_x, min_y, min_z);
  tree->getMetricMax(max_x, max_y, max_z);
  const double resolution = tree->getResolution();
  OccupancyGrid grid;
  grid.resolution_m = resolution;
  grid.origin_x_m = std::floor(min_x / resolution) * resolution;
  grid.origin_y_m = std::floor(min_y / resolution) * resolution;
  if (!(resolution > 0.0) || !std::isfinite(max_x - min_x) || !std::isfinite(max_y - min_y)) {
    throw InputError(path, "the octree has no valid resolution or extent");
  }
  const double width = std::ceil((max_x - grid.origin_x_m) / resolution - 1e-9),
               height = std::ceil((max_y - grid.origin_y_m) / resolution - 1e-9);
  if (const std::string why = grid_size_problem(width, height); !why.empty())
    throw InputError(path, "the octree's footprint is too large for a 2-D grid: " + why);
  grid.width = static_cast<int>(width);
  grid.height = static_cast<int>(height);
  if (grid.width <= 0 || grid.height <= 0) throw InputError(path, "the octree has no horizontal extent");
  grid.cells.assign(std::size_t(grid.width) * grid.height, Cell::kUnknown);
  long known = 0;
  // The band clamped to the tree's own extent: octomap's box iterator misbehaves (null tree) on a box
  // its keys cannot address.
  const double z_low = std::max(z_min_m, min_z), z_high = std::min(z_max_m, max_z);
  const octomap::point3d low(min_x, min_y, z_low), high(max_x, max_y, z_high);
  octomap::OcTreeKey low_key, high_key;
  const bool band_in_tree =
      z_low <= z_high && tree->coordToKeyChecked(low, low_key) && tree->coordToKeyChecked(high, high_key);
  for (auto it = band_in_tree ? tree->begin_leafs_bbx(low_key, high_key) : tree->end_leafs_bbx(),
            end = tree->end_leafs_bbx();
       it != end; ++it) {
    const bool occupied = tree->isNodeOccupied(*it);
    const double half = it.getSize() / 2.0;
    const CellIndex lo = grid.cell_of(it.getX() - half + 1e-9, it.getY() - half + 1e-9);
    const CellIndex hi = grid.cell_of(it.getX() + half - 1e-9, it.getY() + half - 1e-9);
    for (int iy = std::max(0, lo.iy); iy <= std::min(grid.height - 1, hi.iy); ++iy) {
      for (int ix = std::max(0, lo.ix); ix <= std::min(grid.width - 1, hi.ix); ++ix) {
        Cell& cell = grid.at(ix, iy);
        if (occupied)
          cell = Cell::kOccupied;  // occupied wins, as in octomap_server's projection
        else if (cell == Cell::kUnknown)
          cell = Cell::kFree;
      }
    }
    ++known;
  }
  if (known == 0) throw InputError(path, "the height band holds no known voxels");
  return grid;
}

}  // namespace flatnav
