#include "primitives_command.hpp"

#include "flatnav/io/output_files.hpp"

#include <chrono>
#include <cmath>
#include <map>
#include <ostream>

#include "common.hpp"
#include "flatnav/io/json_line.hpp"
#include "flatnav/io/primitive_library_yaml.hpp"
#include "flatnav/io/robot_yaml.hpp"
#include "flatnav/io/svg_plot.hpp"
#include "flatnav/io/trajectory_csv.hpp"

namespace flatnav::apps {
namespace {

/// One panel per start speed (first direction), every primitive from that start velocity drawn.
std::string library_svg(const FlatConstants& k, const PrimitiveLibrary& library) {
  const auto velocities = lattice_velocities(library.lattice);
  std::vector<io::Panel> panels;
  const char* colours[] = {"#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b", "#e377c2", "#7f7f7f"};
  for (std::size_t speed = 0; speed < library.lattice.speeds_mps.size(); ++speed) {
    const auto start = velocities[speed == 0 ? 0 : 1 + (speed - 1) * library.lattice.directions];
    io::Panel panel{"From " + std::to_string(library.lattice.speeds_mps[speed]).substr(0, 4) + " m/s along +x",
                    "x (m)",
                    "y (m)",
                    {},
                    true};
    int drawn = 0;
    for (const Primitive& p : library.primitives) {
      if (p.start_velocity_mps != start) continue;
      io::Series s{drawn == 0 ? "primitives" : "", colours[drawn % 8], {}, {}};
      for (int i = 0; i <= 40; ++i) {
        const double t = p.duration_s * i / 40.0;
        s.xs.push_back(from_flat(k, p.segment.x.jet(t)).x_m);
        s.ys.push_back(from_flat(k, p.segment.y.jet(t)).x_m);
      }
      panel.series.push_back(std::move(s));
      ++drawn;
    }
    if (drawn > 0) panels.push_back(std::move(panel));
  }
  return io::render_panels("flatnav primitives (" + std::to_string(library.primitives.size()) + ")", panels, 900, 420);
}

}  // namespace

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
  const std::string svg = options.svg_path.empty() ? "" : library_svg(k, library);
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
