#include "flatnav/io/map_view.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "flatnav/io/raster.hpp"
#include "flatnav/io/svg_plot.hpp"

namespace flatnav::io {
namespace {

constexpr int kMaxPixels = 1600;

std::string fmt(double v) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.6g", v);
  return buffer;
}

/// Free cells fade from orange (the footprint cannot fit) through yellow to white at 1.5 m.
Rgb free_colour(double clearance_m, double radius_m) {
  if (clearance_m < radius_m) return {246, 178, 107};
  const double t = std::min(1.0, (clearance_m - radius_m) / 1.5);
  return {255, static_cast<std::uint8_t>(236 + 19 * t), static_cast<std::uint8_t>(179 + 76 * t)};
}

Raster render(const OccupancyGrid& grid, const ClearanceField& field, double radius_m, int block) {
  Raster raster;
  raster.width = (grid.width + block - 1) / block;
  raster.height = (grid.height + block - 1) / block;
  raster.pixels.resize(std::size_t(raster.width) * raster.height);
  for (int py = 0; py < raster.height; ++py) {
    for (int px = 0; px < raster.width; ++px) {
      // A block shows its most important cell: occupied, then unknown, then the least clearance.
      int rank = -1;
      double clearance = 1e30;
      for (int dy = 0; dy < block; ++dy) {
        const int iy = grid.height - 1 - (py * block + dy);
        if (iy < 0) continue;
        for (int dx = 0; dx < block && px * block + dx < grid.width; ++dx) {
          const int ix = px * block + dx;
          const Cell c = grid.at(ix, iy);
          const int r = c == Cell::kOccupied ? 2 : c == Cell::kUnknown ? 1 : 0;
          rank = std::max(rank, r);
          if (c == Cell::kFree) clearance = std::min(clearance, double(field.cell_distance_m(ix, iy)));
        }
      }
      raster.pixels[std::size_t(py) * raster.width + px] = rank == 2   ? Rgb{40, 40, 40}
                                                           : rank == 1 ? Rgb{170, 170, 178}
                                                                       : free_colour(clearance, radius_m);
    }
  }
  return raster;
}

/// A path drawn over the map: dots, one-colour polyline, or pieces coloured by value.
template <typename Px, typename Py>
std::string draw_path(const MapPath& path, Px px, Py py) {
  std::string out;
  const std::size_t n = std::min(path.xs.size(), path.ys.size());
  if (path.points) {
    const std::size_t stride = std::max<std::size_t>(1, n / 30000);
    out += "<g fill='" + path.color + "' fill-opacity='0.5'>";
    for (std::size_t i = 0; i < n; i += stride) {
      out += "<circle cx='" + fmt(px(path.xs[i])) + "' cy='" + fmt(py(path.ys[i])) + "' r='" +
             fmt(path.point_radius_px) + "'/>";
    }
    return out + "</g>\n";
  }
  const std::size_t stride = std::max<std::size_t>(1, n / 4000);
  auto polyline = [&](std::size_t begin, std::size_t end, const std::string& colour) {
    std::string points;
    for (std::size_t i = begin; i < end; i += stride) points += fmt(px(path.xs[i])) + "," + fmt(py(path.ys[i])) + " ";
    points += fmt(px(path.xs[end - 1])) + "," + fmt(py(path.ys[end - 1]));
    out += "<polyline fill='none' stroke='" + colour + "' stroke-width='" + fmt(path.width_px) +
           "' stroke-linecap='round' points='" + points + "'/>\n";
  };
  if (path.values.size() != n || n < 2) {
    if (n > 0) polyline(0, n, path.color);
    return out;
  }
  // Coloured by value: about 300 pieces, each the colour of its middle point, sharing their ends.
  const std::size_t piece = std::max<std::size_t>(2, n / 300);
  for (std::size_t begin = 0; begin + 1 < n; begin += piece - 1) {
    const std::size_t end = std::min(n, begin + piece);
    polyline(begin, end, ramp_colour(path.values[(begin + end - 1) / 2] / path.value_max));
  }
  return out;
}

}  // namespace

std::string ramp_colour(double t) {
  t = std::clamp(std::isfinite(t) ? t : 0.0, 0.0, 1.0);
  // Blue -> cyan-green -> yellow -> red, piecewise linear.
  const double stops[4][3] = {{40, 80, 220}, {30, 170, 120}, {240, 200, 30}, {220, 40, 30}};
  const double u = t * 3.0;
  const int i = std::min(2, static_cast<int>(u));
  const double f = u - i;
  char buffer[8];
  std::snprintf(buffer, sizeof buffer, "#%02x%02x%02x", int(stops[i][0] + f * (stops[i + 1][0] - stops[i][0])),
                int(stops[i][1] + f * (stops[i + 1][1] - stops[i][1])),
                int(stops[i][2] + f * (stops[i + 1][2] - stops[i][2])));
  return buffer;
}

std::string map_svg(const std::string& title, const OccupancyGrid& grid, const ClearanceField& field,
                    double footprint_radius_m, const std::vector<MapPath>& paths) {
  const int block = std::max(1, (std::max(grid.width, grid.height) + kMaxPixels - 1) / kMaxPixels);
  const Raster raster = render(grid, field, footprint_radius_m, block);
  const double width_m = grid.width * grid.resolution_m, height_m = grid.height * grid.resolution_m;
  const double scale = std::min(1000.0 / width_m, 800.0 / height_m);  // px per metre
  const double left = 70, top = 50, w = width_m * scale, h = height_m * scale;
  auto px = [&](double x) { return left + (x - grid.origin_x_m) * scale; };
  auto py = [&](double y) { return top + h - (y - grid.origin_y_m) * scale; };
  std::string out = "<?xml version='1.0' encoding='UTF-8'?>\n<svg xmlns='http://www.w3.org/2000/svg' width='" +
                    fmt(std::max(w + left + 30, 1100.0)) + "' height='" + fmt(h + top + 110) +
                    "' font-family='sans-serif'>\n";
  out += "<rect width='100%' height='100%' fill='#fafafa'/>\n";
  out += "<text x='" + fmt(left) + "' y='24' font-size='16' font-weight='bold'>" + xml_escape(title) + "</text>\n";
  out += "<image x='" + fmt(left) + "' y='" + fmt(top) + "' width='" + fmt(w) + "' height='" + fmt(h) +
         "' preserveAspectRatio='none' style='image-rendering:pixelated' href='data:image/png;base64," +
         base64(encode_png(raster)) + "'/>\n";
  out += "<rect x='" + fmt(left) + "' y='" + fmt(top) + "' width='" + fmt(w) + "' height='" + fmt(h) +
         "' fill='none' stroke='#444'/>\n";
  for (double t : nice_ticks(grid.origin_x_m, grid.origin_x_m + width_m)) {
    out += "<text x='" + fmt(px(t)) + "' y='" + fmt(top + h + 15) + "' font-size='11' text-anchor='middle'>" + fmt(t) +
           "</text>\n";
  }
  for (double t : nice_ticks(grid.origin_y_m, grid.origin_y_m + height_m)) {
    out += "<text x='" + fmt(left - 6) + "' y='" + fmt(py(t) + 4) + "' font-size='11' text-anchor='end'>" + fmt(t) +
           "</text>\n";
  }
  out += "<text x='" + fmt(left + w / 2) + "' y='" + fmt(top + h + 32) +
         "' font-size='11' text-anchor='middle'>x (m)</text>\n";
  for (const MapPath& path : paths) out += draw_path(path, px, py);
  // Metre scale bar and legend.
  // The largest 1, 2 or 5 times a power of ten up to a quarter of the map's width.
  const double quarter = width_m / 4, power = std::pow(10.0, std::floor(std::log10(quarter)));
  const double bar_m = quarter >= 5 * power ? 5 * power : quarter >= 2 * power ? 2 * power : power;
  const double bar_y = top + h + 55;
  out += "<line x1='" + fmt(left) + "' y1='" + fmt(bar_y) + "' x2='" + fmt(left + bar_m * scale) + "' y2='" +
         fmt(bar_y) + "' stroke='black' stroke-width='3'/>\n";
  out += "<text x='" + fmt(left + bar_m * scale + 8) + "' y='" + fmt(bar_y + 4) + "' font-size='12'>" + fmt(bar_m) +
         " m</text>\n";
  const std::pair<const char*, const char*> legend[] = {{"#282828", "occupied"},
                                                        {"#aaaab2", "unknown"},
                                                        {"#f6b26b", "footprint does not fit"},
                                                        {"#ffecb3", "free, near obstacles"},
                                                        {"#ffffff", "free, 1.5 m or more"}};
  double x = left + bar_m * scale + 80;
  for (const auto& [colour, label] : legend) {
    out += "<rect x='" + fmt(x) + "' y='" + fmt(bar_y - 8) + "' width='14' height='14' fill='" + colour +
           "' stroke='#888'/>\n<text x='" + fmt(x + 18) + "' y='" + fmt(bar_y + 4) + "' font-size='12'>" + label +
           "</text>\n";
    x += 30 + 7.0 * std::string(label).size();
  }
  x = left;  // the paths' legend on a line of its own
  for (const MapPath& path : paths) {
    const double y = bar_y + 22;
    if (!path.values.empty()) {  // a colour bar: 0 ... value_max
      for (int i = 0; i < 20; ++i) {
        out += "<rect x='" + fmt(x + 3 * i) + "' y='" + fmt(y - 5) + "' width='3' height='10' fill='" +
               ramp_colour(i / 19.0) + "'/>";
      }
      out += "\n<text x='" + fmt(x + 64) + "' y='" + fmt(y + 4) + "' font-size='12'>" + xml_escape(path.label) + ": " +
             xml_escape(path.value_label) + " 0 to " + fmt(path.value_max) + "</text>\n";
      x += 90 + 7.0 * (path.label.size() + path.value_label.size() + 10);
      continue;
    }
    if (path.points) {
      out += "<circle cx='" + fmt(x + 8) + "' cy='" + fmt(y) + "' r='3' fill='" + path.color + "' fill-opacity='0.5'/>";
    } else {
      out += "<line x1='" + fmt(x) + "' y1='" + fmt(y) + "' x2='" + fmt(x + 16) + "' y2='" + fmt(y) + "' stroke='" +
             path.color + "' stroke-width='2'/>";
    }
    out +=
        "\n<text x='" + fmt(x + 20) + "' y='" + fmt(y + 4) + "' font-size='12'>" + xml_escape(path.label) + "</text>\n";
    x += 40 + 7.0 * path.label.size();
  }
  return out + "</svg>\n";
}

}  // namespace flatnav::io
