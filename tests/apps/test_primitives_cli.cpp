// `flatnav primitives` through the real executable.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "cli_support.hpp"
#include "flatnav/io/primitive_library_yaml.hpp"

namespace flatnav {
namespace {

using namespace flatnav::cli_test;

TEST(PrimitivesCli, WritesALibraryThatReadsBack) {
  const fs::path lib = work_dir() / "lib.yaml", svg = work_dir() / "lib.svg";
  const fs::path lattice = write("lattice.yaml", "resolution_m: 0.2\nspeeds_mps: [0, 0.4, 0.8]\ndirections: 8\n");
  const CliRun r =
      flatnav("primitives --out " + lib.string() + " --lattice " + lattice.string() + " --svg " + svg.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const LibraryFile file = read_library_yaml(lib.string());
  EXPECT_EQ(json_number(r.out, "count"), static_cast<double>(file.library.primitives.size()));
  EXPECT_EQ(json_number(r.out, "start_velocities"), 1 + 2 * 8);
  EXPECT_EQ(file.library.lattice.resolution_m, 0.2);
  EXPECT_GE(json_number(r.out, "generation_time_ms"), 0.0);
  EXPECT_NE(slurp(svg).find("polyline"), std::string::npos);
}

TEST(PrimitivesCli, BadLatticeIsBadInput) {
  const fs::path lib = work_dir() / "bad_lib.yaml";
  fs::remove(lib);
  const fs::path lattice = write("bad_lattice.yaml", "resolution_m: -1\n");
  const CliRun r = flatnav("primitives --out " + lib.string() + " --lattice " + lattice.string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_NE(r.err.find("resolution_m"), std::string::npos);
  EXPECT_FALSE(fs::exists(lib));
}

}  // namespace
}  // namespace flatnav
