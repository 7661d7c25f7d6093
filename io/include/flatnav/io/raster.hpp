#pragma once
// RGB rasters encoded as PNG (libpng) and embedded in SVG as base64 data:
// how a map of millions of cells stays a small, sharp picture.

#include <cstdint>
#include <string>
#include <vector>

namespace flatnav::io {

struct Rgb {
  std::uint8_t r, g, b;
};

struct Raster {
  int width = 0;
  int height = 0;
  std::vector<Rgb> pixels;  ///< Row-major, row 0 at the top.
};

/// PNG file bytes of the raster.
[[nodiscard]] std::string encode_png(const Raster& raster);

/// RFC 4648 base64.
[[nodiscard]] std::string base64(const std::string& bytes);

}  // namespace flatnav::io
