#pragma once
// `flatnav primitives`: generate a motion-primitive library.

#include <iosfwd>
#include <string>

namespace flatnav::apps {

struct PrimitivesOptions {
  std::string out_path;
  std::string lattice_path;  ///< Empty: the default lattice.
  std::string robot_path;
  std::string svg_path;
};

int run_primitives(const PrimitivesOptions& options, std::ostream& out, std::ostream& err);

}  // namespace flatnav::apps
