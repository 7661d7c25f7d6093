#include <fcntl.h>
#include <octomap/AbstractOcTree.h>
#include <octomap/OcTree.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <memory>

#include "flatnav/maps/io/map_readers.hpp"
#include "flatnav/primitives/io/yaml_helpers.hpp"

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

std::unique_ptr<octomap::OcTree> read_tree(const std::string& path) {
  const std::string extension = std::filesystem::path(path).extension().string();
  SilencedStderr quiet;
  if (extension == ".bt") {
    auto tree = std::make_unique<octomap::OcTree>(0.1);
    if (!tree->readBinary(path)) return nullptr;
    return tree;
  }
  std::unique_ptr<octomap::AbstractOcTree> any(octomap::AbstractOcTree::read(path));
  if (auto* tree = dynamic_cast<octomap::OcTree*>(any.get())) {
    any.release();
    return std::unique_ptr<octomap::OcTree>(tree);
  }
  return nullptr;
}

}  // namespace

OccupancyGrid read_octomap(const std::string& path, double z_min_m, double z_max_m) {
  (void)io::read_text_file(path);  // same missing / empty file errors as every reader
  if (!(z_max_m > z_min_m) || !std::isfinite(z_min_m) || !std::isfinite(z_max_m)) {
    throw InputError(path, "the height band must have z_max > z_min, both finite");
  }
  const std::unique_ptr<octomap::OcTree> tree = read_tree(path);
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
  grid.width = static_cast<int>(std::ceil((max_x - grid.origin_x_m) / resolution - 1e-9));
  grid.height = static_cast<int>(std::ceil((max_y - grid.origin_y_m) / resolution - 1e-9));
  if (grid.width <= 0 || grid.height <= 0) throw InputError(path, "the octree has no horizontal extent");
  grid.cells.assign(std::size_t(grid.width) * grid.height, Cell::kUnknown);
  long known = 0;
  const octomap::point3d low(min_x, min_y, z_min_m), high(max_x, max_y, z_max_m);
  for (auto it = tree->begin_leafs_bbx(low, high), end = tree->end_leafs_bbx(); it != end; ++it) {
    const bool occupied = tree->isNodeOccupied(*it);
    const double half = it.getSize() / 2.0;
    const CellIndex lo = grid.cell_of(it.getX() - half + 1e-9, it.getY() - half + 1e-9);
    const CellIndex hi = grid.cell_of(it.getX() + half - 1e-9, it.getY() + half - 1e-9);
    for (int iy = std::max(0, lo.iy); iy <= std::min(grid.height - 1, hi.iy); ++iy) {
      for (int ix = std::max(0, lo.ix); ix <= std::min(grid.width - 1, hi.ix); ++ix) {
        Cell& cell = grid.at(ix, iy);
        if (occupied) cell = Cell::kOccupied;  // occupied wins, as in octomap_server's projection
        else if (cell == Cell::kUnknown) cell = Cell::kFree;
      }
    }
    ++known;
  }
  if (known == 0) throw InputError(path, "the height band holds no known voxels");
  return grid;
}

}  // namespace flatnav
