// The flatnav._flatnav extension module: the bindings of bind_*.cpp, and flatnav's InputError as a
// Python exception (a ValueError) carrying the CLI's one-line message.

#include "bindings.hpp"
#include "flatnav/io/input_error.hpp"

PYBIND11_MODULE(_flatnav, m) {
  namespace py = pybind11;
  m.doc() = "flatnav's C++ core: flat-output trajectories, maps and planning for the ballbot.";
  // Bad input of any kind raises flatnav.InputError, a ValueError; std::bad_alloc is a MemoryError.
  py::register_exception<flatnav::InputError>(m, "InputError", PyExc_ValueError);
  flatnav::python::bind_primitives(m);
  flatnav::python::bind_maps(m);
  flatnav::python::bind_planning(m);
  flatnav::python::bind_campaigns(m);
}
