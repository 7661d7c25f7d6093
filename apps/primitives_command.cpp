#include "primitives_command.hpp"

#include "flatnav/io/output_files.hpp"

#include <chrono>
#include <cmath>
#include <map>
#include <ostream>

#include "common.hpp"
#include "flatnav/io/json_line.hpp"
#include "flatnav/io/pictures.hpp"
#include "flatnav/io/primitive_library_yaml.hpp"
#include "flatnav/io/robot_yaml.hpp"
#include "flatnav/io/svg_plot.hpp"
#include "flatnav/io/trajectory_csv.hpp"

namespace flatnav::apps {
int run_primitives(const PrimitivesOptions& options, std::ostream& out, std::ostream& err) {
  io::check_outputs({{"--out", options.out_path}, {"--svg", options.svg_path}},
                    {options.lattice_path, options.robot_path});
  const Robot robot = load_robot(options.robot_path);
  const FlatConstants& k = robot.flat();
  const LatticeConfig lattice = options.lattice_path.empty() ? default_lattice(robot.model())
                                                             : read_lattice_yaml(options.lattice_path, robot.model());
  GenerationReport report;
  const auto begin = std::chrono::steady_clock::now();
  const PrimitiveLibrary library = generate_library(
      k, lattice, &report, 0,
      [&err](std::size_t done, std::size_t total) { err << "flatnav primitives: " << done << " / " << total << "\n"; });
  const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - begin).count();
  if (library.primitives.empty()) {
    err << "flatnav primitives: no solution: no primitive fits the limits on this lattice\n";
    return 1;
  }
  const std::string yaml = library_to_yaml(robot.model(), library);
  const std::string svg = options.svg_path.empty() ? "" : io::library_svg(k, library);
  io::OutputSet files;
  files.add_text(options.out_path, yaml);
  if (!options.svg_path.empty()) files.add_text(options.svg_path, svg);
  files.commit();
  std::map<std::array<double, 2>, int> starts;
  for (const Primitive& p : library.primitives) ++starts[p.start_velocity_mps];
  out << io::JsonLine()
             .add("count", static_cast<long>(library.primitives.size()))
             .add("generation_time_ms", ms)
             .add("start_velocities", static_cast<long>(starts.size()))
             .add("infeasible", static_cast<long>(report.infeasible))
             .add("pruned", static_cast<long>(report.pruned))
             .str()
      << "\n";
  return 0;
}

}  // namespace flatnav::apps
