#include "common.hpp"

#include <sched.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <sstream>
#include <system_error>
#include <thread>

#include "flatnav/io/input_error.hpp"
#include "flatnav/planner/planning_map.hpp"

namespace flatnav::apps {

std::string bundled_file(const std::string& relative_path) {
  namespace fs = std::filesystem;
  std::error_code error;
  const fs::path exe = fs::read_symlink("/proc/self/exe", error);
  if (!error) {
    const fs::path installed = exe.parent_path().parent_path() / "share" / "flatnav" / relative_path;
    if (fs::exists(installed, error)) return installed.string();
  }
  const fs::path source = fs::path(FLATNAV_SOURCE_DIR) / "config" / relative_path;
  return fs::exists(source, error) ? source.string() : std::string{};
}

void require_seed_has_noise(const std::optional<unsigned>& seed, double imu_noise_deg) {
  if (seed && !(imu_noise_deg > 0.0))
    throw InputError("--seed", "seeds the IMU noise only: give --imu-noise-deg too, or leave --seed out");
}

std::pair<double, double> parse_pair(const std::string& text, const std::string& option) {
  std::istringstream in(text);
  double a = 0.0, b = 0.0;
  char comma = 0;
  in >> a >> comma >> b;
  const bool parsed = !in.fail() && comma == ',' && (in >> std::ws).eof();
  if (!parsed || !std::isfinite(a) || !std::isfinite(b)) {
    throw InputError(option, "expected two finite numbers as A,B, got '" + text + "'");
  }
  return {a, b};
}

void require_plannable_extent(const OccupancyGrid& grid, double resolution_m, const std::string& option) {
  if (const std::string problem = extent_problem(grid, resolution_m); !problem.empty())
    throw InputError(option, problem);
}

void check_out_folder(const std::filesystem::path& dir, const std::string& option_value) {
  std::error_code ec;
  if (std::filesystem::exists(dir, ec)) {
    if (!std::filesystem::is_directory(dir, ec))
      throw InputError("--out-dir", option_value + " exists and is not a folder");
    if (::access(dir.c_str(), W_OK) != 0) throw InputError("--out-dir", option_value + " is not writable");
    return;
  }
  std::filesystem::path parent = std::filesystem::absolute(dir, ec).parent_path();
  while (!parent.empty() && !std::filesystem::exists(parent, ec)) parent = parent.parent_path();
  // The nearest existing ancestor must be a writable folder: below a regular file nothing can be made.
  if (!parent.empty() && !std::filesystem::is_directory(parent, ec))
    throw InputError("--out-dir", option_value + " cannot be created: " + parent.string() + " is not a folder");
  if (parent.empty() || ::access(parent.c_str(), W_OK) != 0)
    throw InputError("--out-dir", option_value + " cannot be created");
}

Push parse_push(const std::string& text) {
  std::istringstream in(text);
  double values[3];
  char commas[2];
  in >> values[0] >> commas[0] >> values[1] >> commas[1] >> values[2];
  const bool parsed = !in.fail() && commas[0] == ',' && commas[1] == ',' && (in >> std::ws).eof();
  if (!parsed || !std::isfinite(values[0]) || !std::isfinite(values[1]) || !std::isfinite(values[2])) {
    throw InputError("--push", "expected T,VX,VY (three finite numbers), got '" + text + "'");
  }
  return {values[0], values[1], values[2]};
}

int setup_threads() {
  // The cores this process may run on (taskset, a container's cpuset), not all the machine's: more
  // threads than those only take turns.
  cpu_set_t allowed;
  CPU_ZERO(&allowed);
  if (sched_getaffinity(0, sizeof allowed, &allowed) == 0) return std::max(1, CPU_COUNT(&allowed));
  return static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
}

}  // namespace flatnav::apps
