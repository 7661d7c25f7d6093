#pragma once
// What the binding files share: the value types Python holds (a trajectory with the constants that
// sample it, a map with its clearance field), the conversions of records to NumPy columns, and the
// checks that turn bad arguments into flatnav.InputError with the CLI's one-line messages.

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <array>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "flatnav/io/map_readers.hpp"
#include "flatnav/maps/clearance.hpp"
#include "flatnav/maps/occupancy_grid.hpp"
#include "flatnav/primitives/chain.hpp"
#include "flatnav/primitives/robot.hpp"

namespace flatnav::python {

namespace py = pybind11;

/// A chain with the flat constants of its robot: all it takes to sample it.
struct Trajectory {
  Chain chain;
  FlatConstants constants;
};

/// A map as Python holds it: the grid and its clearance field, built once when it is loaded.
struct Map {
  std::string source;  ///< The file it came from (or "array").
  OccupancyGrid grid;
  std::shared_ptr<const ClearanceField> field;
};

/// Per record field, a NumPy column over one shared buffer of records (no copy): the buffer lives
/// as long as any column does. `columns` names each field and gives its byte offset in a record.
template <typename Record>
py::dict record_columns(std::vector<Record> records, const std::vector<std::pair<const char*, std::size_t>>& columns) {
  auto* owned = new std::vector<Record>(std::move(records));
  py::capsule keep(owned, [](void* p) { delete static_cast<std::vector<Record>*>(p); });
  py::dict out;
  const auto* base = reinterpret_cast<const char*>(owned->data());
  for (const auto& [name, offset] : columns) {
    py::array_t<double> column({static_cast<py::ssize_t>(owned->size())}, {static_cast<py::ssize_t>(sizeof(Record))},
                               reinterpret_cast<const double*>(base + offset), keep);
    py::detail::array_proxy(column.ptr())->flags &= ~py::detail::npy_api::NPY_ARRAY_WRITEABLE_;
    out[name] = column;
  }
  return out;
}

/// A map file read by its extension (io's load_map, the GIL released) with its clearance field.
Map map_from_file(const std::string& path, const Robot& robot, const MapLoadOptions& options);

/// The trajectory CSV's column names, each with its value's byte offset in a TrajectorySample.
const std::vector<std::pair<const char*, std::size_t>>& trajectory_columns();
/// The trajectory CSV's columns (t, x, y, vx, vy, lean_x, ...) of samples, as NumPy arrays.
py::dict sample_columns(std::vector<TrajectorySample> samples);

/// Throws InputError ("<name>: <problem>", flatnav.InputError in Python) unless value is finite.
void require_finite(const char* name, double value);
/// A call's robot argument: a flatnav.Robot (used in place), a robot YAML's path, or None (the CMU
/// ballbot). Valid while the call runs.
class RobotArgument {
 public:
  explicit RobotArgument(const py::object& robot);
  [[nodiscard]] const Robot& get() const { return *robot_; }

 private:
  std::optional<Robot> owned_;
  const Robot* robot_ = nullptr;
};
/// The same, as a value.
Robot robot_or_default(const py::object& robot);

void bind_primitives(py::module_& m);
void bind_maps(py::module_& m);
void bind_planning(py::module_& m);
void bind_campaigns(py::module_& m);

}  // namespace flatnav::python
