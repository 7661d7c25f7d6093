#include "flatnav/io/map_cache.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <array>
#include <cstring>
#include <functional>
#include <string_view>

#include "flatnav/io/input_error.hpp"
#include "flatnav/io/output_files.hpp"
#include "yaml_helpers.hpp"

namespace flatnav {
namespace detail {

/// The cache's access to the arrays of ClearanceField and FootprintGrid (their friend).
struct MapCacheAccess {
  /// One array of the file: where it starts (page-aligned) and how many bytes it has.
  struct Array {
    std::uint64_t offset = 0, bytes = 0;
  };
  struct Grid {
    std::int32_t width = 0, height = 0;
    double resolution_m = 0, origin_x_m = 0, origin_y_m = 0, radius_m = 0;
    Array labels, moves;
  };
  /// The file's first page.
  struct Header {
    std::array<char, 8> magic{};
    std::uint32_t version = 0, byte_order = 0;
    std::uint64_t content_hash = 0;
    std::int32_t width = 0, height = 0;
    double resolution_m = 0, origin_x_m = 0, origin_y_m = 0;
    double max_clearance_m = 0;
    std::uint32_t unknown_is_obstacle = 0, footprints = 0;
    Array cells, columns, row_max, distance, left, right;
    std::array<Grid, io::kMaxCachedFootprints> fine{}, coarse{};
    std::uint64_t header_hash = 0;  ///< Of every byte before it.
  };
  static constexpr std::size_t kPage = 4096;
  static_assert(sizeof(Header) <= kPage);
  static constexpr std::array<char, 8> kMagic{'f', 'l', 'a', 't', 'n', 'a', 'v', 'C'};
  // Raised whenever the layout or anything cached changes meaning (the coarse block, the transform).
  static constexpr std::uint32_t kVersion = 4;
  static constexpr std::uint32_t kByteOrder = 0x01020304;

  static std::uint64_t hash_of(const Header& h) {
    return std::hash<std::string_view>{}(
        std::string_view(reinterpret_cast<const char*>(&h), offsetof(Header, header_hash)));
  }

  /// Appends bytes at the next page boundary of the file being written, returning where they went.
  struct Writer {
    std::FILE* out;
    std::uint64_t at = kPage;  // the header's page first
    Array put(const void* data, std::size_t bytes) {
      const Array a{at, bytes};
      if (bytes > 0 && std::fwrite(data, 1, bytes, out) != bytes) throw std::runtime_error("short write");
      at += bytes;
      static const std::array<char, kPage> zeros{};
      const std::size_t pad = (kPage - at % kPage) % kPage;
      if (pad > 0 && std::fwrite(zeros.data(), 1, pad, out) != pad) throw std::runtime_error("short write");
      at += pad;
      return a;
    }
  };

  static Grid put_grid(Writer& w, const FootprintGrid& g, double radius_m) {
    Grid out{g.width_, g.height_, g.resolution_m_, g.origin_x_m_, g.origin_y_m_, radius_m, {}, {}};
    out.labels = w.put(g.labels_.data(), g.labels_.size() * sizeof(std::int32_t));
    out.moves = w.put(g.moves_.data(), g.moves_.size());
    return out;
  }

  static void write(std::FILE* f, std::uint64_t content_hash, const OccupancyGrid& grid, const ClearanceField& field,
                    const std::vector<io::FootprintGrids>& footprints) {
    Header h;
    h.magic = kMagic, h.version = kVersion, h.byte_order = kByteOrder, h.content_hash = content_hash;
    h.width = grid.width, h.height = grid.height, h.resolution_m = grid.resolution_m;
    h.origin_x_m = grid.origin_x_m, h.origin_y_m = grid.origin_y_m, h.max_clearance_m = field.max_clearance_m_;
    h.unknown_is_obstacle = field.unknown_is_obstacle_;
    h.footprints = static_cast<std::uint32_t>(footprints.size());
    std::array<char, kPage> first{};
    if (std::fwrite(first.data(), 1, kPage, f) != kPage) throw std::runtime_error("short write");
    Writer w{f};
    h.cells = w.put(grid.cells.data(), grid.cells.size());
    h.columns = w.put(field.columns_.data(), field.columns_.size() * sizeof(std::uint16_t));
    h.row_max = w.put(field.row_max_m_.data(), field.row_max_m_.size() * sizeof(float));
    h.distance = w.put(field.distance_m_.data(), field.distance_m_.size() * sizeof(float));
    h.left = w.put(field.blocked_left_.data(), field.blocked_left_.size() * sizeof(std::uint8_t));
    h.right = w.put(field.blocked_right_.data(), field.blocked_right_.size() * sizeof(std::uint8_t));
    for (std::size_t i = 0; i < footprints.size(); ++i) {
      h.fine[i] = put_grid(w, *footprints[i].fine, footprints[i].radius_m);
      h.coarse[i] = put_grid(w, *footprints[i].coarse, footprints[i].radius_m);
    }
    h.header_hash = hash_of(h);
    std::memcpy(first.data(), &h, sizeof h);
    if (std::fseek(f, 0, SEEK_SET) != 0 || std::fwrite(first.data(), 1, kPage, f) != kPage)
      throw std::runtime_error("short write");
  }

  /// The array's place is whole pages within the file, and its size what the header's sizes make it.
  static bool fits(const Array& a, std::uint64_t expected_bytes, std::uint64_t file_bytes) {
    return a.bytes == expected_bytes && a.offset % kPage == 0 && a.offset >= kPage && a.offset <= file_bytes &&
           a.bytes <= file_bytes - a.offset;
  }

  static bool read_exactly(int fd, void* to, const Array& a) {
    return pread(fd, to, a.bytes, static_cast<off_t>(a.offset)) == static_cast<ssize_t>(a.bytes);
  }

  template <typename T>
  static ZeroedArray<T> map(int fd, const Array& a) {
    return ZeroedArray<T>::map_file(fd, a.offset, a.bytes / sizeof(T));
  }

  static bool grid_fits(const Grid& g, std::uint64_t file_bytes) {
    const std::uint64_t cells = std::uint64_t(std::max(0, g.width)) * std::uint64_t(std::max(0, g.height));
    return g.width > 0 && g.height > 0 && fits(g.labels, cells * sizeof(std::int32_t), file_bytes) &&
           fits(g.moves, cells, file_bytes);
  }

  static FootprintGrid map_grid(int fd, const Grid& g) {
    FootprintGrid out;
    out.width_ = g.width, out.height_ = g.height, out.resolution_m_ = g.resolution_m;
    out.origin_x_m_ = g.origin_x_m, out.origin_y_m_ = g.origin_y_m, out.radius_m_ = g.radius_m;
    out.labels_ = map<std::int32_t>(fd, g.labels);
    out.moves_ = map<std::uint8_t>(fd, g.moves);
    return out;
  }

  static std::optional<io::CachedMap> read(int fd, std::uint64_t file_bytes, std::uint64_t content_hash,
                                           std::string& why) {
    Header h;
    if (file_bytes < kPage || pread(fd, &h, sizeof h, 0) != static_cast<ssize_t>(sizeof h) || h.magic != kMagic) {
      why = "not a flatnav map cache";
      return std::nullopt;
    }
    if (h.version != kVersion || h.byte_order != kByteOrder) {
      why = "written by another version of flatnav or another machine";
      return std::nullopt;
    }
    if (h.header_hash != hash_of(h)) {
      why = "its header is damaged";
      return std::nullopt;
    }
    if (h.content_hash != content_hash) {
      why = "stale: the map changed since it was written";
      return std::nullopt;
    }
    const std::uint64_t cells = std::uint64_t(std::max(0, h.width)) * std::uint64_t(std::max(0, h.height));
    const std::uint64_t padded = std::uint64_t(std::max(0, h.width) + 2) * std::uint64_t(std::max(0, h.height) + 2);
    bool whole = h.width > 0 && h.height > 0 && h.footprints <= io::kMaxCachedFootprints &&
                 fits(h.cells, cells, file_bytes) && fits(h.columns, padded * sizeof(std::uint16_t), file_bytes) &&
                 fits(h.row_max, std::uint64_t(h.height) * sizeof(float), file_bytes) &&
                 fits(h.distance, cells * sizeof(float), file_bytes) &&
                 fits(h.left, cells * sizeof(std::uint8_t), file_bytes) &&
                 fits(h.right, cells * sizeof(std::uint8_t), file_bytes);
    for (std::uint32_t i = 0; whole && i < h.footprints; ++i) {
      whole = grid_fits(h.fine[i], file_bytes) && grid_fits(h.coarse[i], file_bytes) && h.fine[i].width == h.width &&
              h.fine[i].height == h.height;
    }
    if (!whole) {
      why = "truncated or inconsistent";
      return std::nullopt;
    }
    // The small arrays are read (the grid's cells are copied into a vector anyway), the large mapped.
    io::CachedMap out;
    out.grid.width = h.width, out.grid.height = h.height, out.grid.resolution_m = h.resolution_m;
    out.grid.origin_x_m = h.origin_x_m, out.grid.origin_y_m = h.origin_y_m;
    out.grid.cells.resize(cells);
    ClearanceField field;
    field.row_max_m_.resize(std::size_t(h.height));
    if (!read_exactly(fd, out.grid.cells.data(), h.cells) || !read_exactly(fd, field.row_max_m_.data(), h.row_max)) {
      why = "truncated or inconsistent";
      return std::nullopt;
    }
    field.width_ = h.width, field.height_ = h.height, field.set_resolution(h.resolution_m);
    field.origin_x_m_ = h.origin_x_m, field.origin_y_m_ = h.origin_y_m, field.max_clearance_m_ = h.max_clearance_m;
    field.unknown_is_obstacle_ = h.unknown_is_obstacle != 0;
    field.columns_ = map<std::uint16_t>(fd, h.columns);
    field.distance_m_ = map<float>(fd, h.distance);
    field.blocked_left_ = map<std::uint8_t>(fd, h.left);
    field.blocked_right_ = map<std::uint8_t>(fd, h.right);
    out.field = std::make_unique<ClearanceField>(std::move(field));
    for (std::uint32_t i = 0; i < h.footprints; ++i)
      out.footprints.push_back({h.fine[i].radius_m, map_grid(fd, h.fine[i]), map_grid(fd, h.coarse[i])});
    return out;
  }
};

}  // namespace detail

namespace io {

std::string map_cache_path(const std::string& map_path) { return map_path + ".flatnav-cache"; }

std::uint64_t map_content_hash(const std::string& map_path, const RobotModel& robot, const MapLoadOptions& options,
                               bool unknown_is_obstacle) {
  // Each file's size and hash (its bytes are read into huge pages and hashed where they lie: an image
  // is megabytes), then the hash of those and of how the map is read.
  std::string digest;
  for (const std::string& file : map_files(map_path)) {
    const FileBytes content = read_binary_file(file);
    const std::uint64_t size_and_hash[] = {content.size, std::hash<std::string_view>{}(content.view())};
    digest.append(reinterpret_cast<const char*>(size_and_hash), sizeof size_and_hash);
  }
  const double read_with[] = {options.moving_ai_resolution_m, options.z_min_m.value_or(-1.0),
                              options.z_max_m.value_or(-1.0), robot.height_m, unknown_is_obstacle ? 1.0 : 0.0};
  digest.append(reinterpret_cast<const char*>(read_with), sizeof read_with);
  return std::hash<std::string_view>{}(digest);
}

const CachedFootprint* CachedMap::footprint(double radius_m) const {
  for (const CachedFootprint& f : footprints)
    if (f.radius_m == radius_m) return &f;
  return nullptr;
}

void write_map_cache(const std::string& path, std::uint64_t content_hash, const OccupancyGrid& grid,
                     const ClearanceField& field, const std::vector<FootprintGrids>& footprints) {
  if (footprints.size() > std::size_t(kMaxCachedFootprints))
    throw InputError(path, "a map cache holds at most " + std::to_string(kMaxCachedFootprints) + " footprints");
  write_atomically(path, [&](std::FILE* f) {
    try {
      detail::MapCacheAccess::write(f, content_hash, grid, field, footprints);
    } catch (const std::runtime_error&) {
      throw InputError(path, "cannot be written");
    }
  });
}

std::optional<CachedMap> read_map_cache(const std::string& path, std::uint64_t content_hash, std::string& why) {
  const int fd = open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) {
    why = "no such file";
    return std::nullopt;
  }
  struct stat st {};
  std::optional<CachedMap> out;
  if (fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
    why = "not a regular file";
  } else {
    try {
      out = detail::MapCacheAccess::read(fd, static_cast<std::uint64_t>(st.st_size), content_hash, why);
    } catch (const std::bad_alloc&) {
      why = "cannot be mapped";
    }
  }
  close(fd);  // the mappings stay
  return out;
}

}  // namespace io
}  // namespace flatnav
