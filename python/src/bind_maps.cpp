// Maps from Python: map_server YAML, OctoMap and Moving AI files loaded as the CLI loads them, their
// cells and clearance as NumPy arrays (views, no copies), and exact clearance queries.

#include <pybind11/stl.h>

#include <cmath>

#include "bindings.hpp"
#include "flatnav/io/input_checks.hpp"
#include "flatnav/io/input_error.hpp"
#include "flatnav/io/map_readers.hpp"

namespace flatnav::python {
namespace {

Map load(const std::string& path, const py::object& robot, double moving_ai_resolution_m, std::optional<double> z_min_m,
         std::optional<double> z_max_m) {
  io::require_positive("moving_ai_resolution_m", moving_ai_resolution_m);
  const Robot r = robot_or_default(robot);
  MapLoadOptions options;
  options.moving_ai_resolution_m = moving_ai_resolution_m, options.z_min_m = z_min_m, options.z_max_m = z_max_m;
  py::gil_scoped_release release;
  Map map{path, load_map(path, r.model(), options), nullptr};
  map.field = std::make_shared<const ClearanceField>(map.grid);
  return map;
}

/// The point's exact clearance (to the nearest blocking cell, or the map's outside), up to search_m.
double clearance_at(const Map& map, double x_m, double y_m, double search_m) {
  return map.field->clearance_m(x_m, y_m, search_m);
}

}  // namespace

Map map_from_file(const std::string& path, const Robot& robot, const MapLoadOptions& options) {
  py::gil_scoped_release release;
  Map map{path, load_map(path, robot.model(), options), nullptr};
  map.field = std::make_shared<const ClearanceField>(map.grid);
  return map;
}

void bind_maps(py::module_& m) {
  py::class_<Map>(m, "Map", "An occupancy grid with its exact clearance field (built when it is loaded).")
      .def_readonly("source", &Map::source)
      .def_property_readonly("width", [](const Map& map) { return map.grid.width; })
      .def_property_readonly("height", [](const Map& map) { return map.grid.height; })
      .def_property_readonly("resolution_m", [](const Map& map) { return map.grid.resolution_m; })
      .def_property_readonly("origin_m",
                             [](const Map& map) {
                               return std::array<double, 2>{map.grid.origin_x_m, map.grid.origin_y_m};
                             })
      .def_property_readonly(
          "cells",
          [](py::object self) {
            const Map& map = self.cast<const Map&>();
            py::array_t<std::uint8_t> view({map.grid.height, map.grid.width}, {map.grid.width, 1},
                                           reinterpret_cast<const std::uint8_t*>(map.grid.cells.data()), self);
            py::detail::array_proxy(view.ptr())->flags &= ~py::detail::npy_api::NPY_ARRAY_WRITEABLE_;
            return view;
          },
          "The cells, row iy (y up from the origin) by column ix: 0 free, 1 occupied, 2 unknown. A "
          "read-only view.")
      .def_property_readonly(
          "clearance",
          [](py::object self) {
            const Map& map = self.cast<const Map&>();
            py::array_t<float> view(
                {map.grid.height, map.grid.width},
                {map.grid.width * static_cast<py::ssize_t>(sizeof(float)), static_cast<py::ssize_t>(sizeof(float))},
                map.field->cell_distances_m(), self);
            py::detail::array_proxy(view.ptr())->flags &= ~py::detail::npy_api::NPY_ARRAY_WRITEABLE_;
            return view;
          },
          "Per cell, the centre's distance to the nearest blocking cell's centre, m (0 in one; the "
          "outside of the map blocks). A read-only view.")
      .def_property_readonly("max_clearance_m", [](const Map& map) { return map.field->max_clearance_m(); })
      .def(
          "clearance_m",
          [](const Map& map, py::array_t<double> x, py::array_t<double> y, double search_m) {
            io::require_positive("search_m", search_m);
            return py::vectorize([&](double px, double py_) { return clearance_at(map, px, py_, search_m); })(x, y);
          },
          py::arg("x"), py::arg("y"), py::arg("search_m") = 5.0,
          "The exact distance from points (m, arrays or scalars) to the nearest blocking cell (as a filled "
          "square) or the map's outside, wherever it is below search_m; otherwise a value of at least "
          "search_m. 0 outside the map.")
      .def(
          "footprint_free",
          [](const Map& map, py::array_t<double> x, py::array_t<double> y, double radius_m) {
            io::require_positive("radius_m", radius_m);
            return py::vectorize([&](double px, double py_) { return map.field->footprint_free(px, py_, radius_m); })(
                x, y);
          },
          py::arg("x"), py::arg("y"), py::arg("radius_m"),
          "Whether a disc of radius_m at each point touches nothing (exact).")
      .def(
          "cell_of",
          [](const Map& map, double x_m, double y_m) {
            const CellIndex c = map.grid.cell_of(x_m, y_m);
            return std::array<int, 2>{c.ix, c.iy};
          },
          py::arg("x"), py::arg("y"), "The (ix, iy) of the cell holding a point (may be off the grid).");
  m.def("load_map", &load, py::arg("path"), py::arg("robot") = py::none(), py::arg("moving_ai_resolution_m") = 1.0,
        py::arg("z_min_m") = py::none(), py::arg("z_max_m") = py::none(),
        "Reads a map by its extension, as `flatnav plan --map` does: a map_server YAML (with its PGM), a "
        "Moving AI .map (at moving_ai_resolution_m a cell) or an OctoMap .bt/.ot (the band z_min_m to "
        "z_max_m, by default from above the floor to the robot's top). Raises flatnav.InputError.");
}

}  // namespace flatnav::python
