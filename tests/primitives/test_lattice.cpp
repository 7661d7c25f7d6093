#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "../test_support.hpp"
#include "flatnav/io/primitive_library_yaml.hpp"
#include "flatnav/primitives/planar_extrema.hpp"

namespace flatnav {
namespace {

const RobotModel kRobot;
const FlatConstants kCmu = flat_constants(kRobot);

const PrimitiveLibrary& default_library() {
  static const PrimitiveLibrary library = generate_library(kCmu, default_lattice(kRobot));
  return library;
}

TEST(Lattice, VelocitiesAreRestThenSpeedsTimesDirections) {
  const LatticeConfig c = default_lattice(kRobot);
  const auto v = lattice_velocities(c);
  ASSERT_EQ(v.size(), 1 + (c.speeds_mps.size() - 1) * c.directions);
  EXPECT_EQ(v[0], (std::array<double, 2>{0.0, 0.0}));
  EXPECT_NEAR(std::hypot(v[1][0], v[1][1]), c.speeds_mps[1], 1e-12);
  EXPECT_NEAR(std::atan2(v[2][1], v[2][0]), 2 * M_PI / c.directions, 1e-12);
}

TEST(Lattice, EveryPrimitiveMeetsItsEndConditionsAndTheLimits) {
  const PrimitiveLibrary& library = default_library();
  ASSERT_GT(library.primitives.size(), 300u);
  const LatticeConfig& c = library.lattice;
  for (const Primitive& p : library.primitives) {
    const double t = p.duration_s;
    const AxisState x0 = from_flat(kCmu, p.segment.x.jet(0.0)), y0 = from_flat(kCmu, p.segment.y.jet(0.0));
    const AxisState x1 = from_flat(kCmu, p.segment.x.jet(t)), y1 = from_flat(kCmu, p.segment.y.jet(t));
    ASSERT_NEAR(p.segment.x.coefficients[0], 0.0, 1e-12) << p.id;  // S_x(0) = 0
    ASSERT_NEAR(x0.x_m, 0.0, 1e-9);
    ASSERT_NEAR(x0.v_mps, p.start_velocity_mps[0], 1e-9);
    ASSERT_NEAR(y0.v_mps, p.start_velocity_mps[1], 1e-9);
    ASSERT_NEAR(x1.x_m, p.displacement_m[0], 1e-9) << p.id;
    ASSERT_NEAR(y1.x_m, p.displacement_m[1], 1e-9) << p.id;
    ASSERT_NEAR(x1.v_mps, p.end_velocity_mps[0], 1e-9);
    ASSERT_NEAR(y1.v_mps, p.end_velocity_mps[1], 1e-9);
    for (const AxisState* s : {&x0, &y0, &x1, &y1}) {
      ASSERT_NEAR(s->lean_rad, 0.0, 1e-12);
      ASSERT_NEAR(s->lean_rate_radps, 0.0, 1e-10);
      ASSERT_NEAR(s->lean_accel_radps2, 0.0, 1e-8);
    }
    // Displacements sit on the grid.
    for (double d : p.displacement_m) ASSERT_NEAR(d / c.resolution_m, std::round(d / c.resolution_m), 1e-9);
    // Limits, by dense sampling independent of the library's own maximum search.
    for (int i = 0; i <= 400; ++i) {
      const double ti = t * i / 400.0;
      const AxisState xs = from_flat(kCmu, p.segment.x.jet(ti)), ys = from_flat(kCmu, p.segment.y.jet(ti));
      ASSERT_LE(std::hypot(xs.lean_rad, ys.lean_rad), c.lean_limit_rad * (1 + 1e-6)) << p.id;
      ASSERT_LE(std::hypot(xs.v_mps, ys.v_mps), c.speed_limit_mps * (1 + 1e-5)) << p.id;
    }
    EXPECT_EQ(p.cost, p.duration_s);
  }
}

TEST(Lattice, PrimitivesSatisfyTheInternalDynamics) {
  const PrimitiveLibrary& library = default_library();
  for (std::size_t i = 0; i < library.primitives.size(); i += 37) {
    const Primitive& p = library.primitives[i];
    auto state_at = [&](double t) { return from_flat(kCmu, p.segment.x.jet(t)); };
    EXPECT_LT(test::internal_dynamics_residual(kCmu, state_at, 0.01, p.duration_s - 0.01, 0.05, 2e-3), 1e-7);
  }
}

TEST(Lattice, EveryStartVelocityCanStopAndRestCanStartEverywhere) {
  const PrimitiveLibrary& library = default_library();
  const auto velocities = lattice_velocities(library.lattice);
  for (const auto& v : velocities) {
    bool stops = false, starts = false;
    for (const Primitive& p : library.primitives) {
      stops |= p.start_velocity_mps == v && p.end_velocity_mps == std::array<double, 2>{0.0, 0.0};
      starts |= p.end_velocity_mps == v && p.start_velocity_mps == std::array<double, 2>{0.0, 0.0};
    }
    EXPECT_TRUE(stops) << v[0] << "," << v[1];
    if (v != std::array<double, 2>{0.0, 0.0} && std::hypot(v[0], v[1]) < 0.31) {
      EXPECT_TRUE(starts) << v[0] << "," << v[1];
    }
  }
}

TEST(Lattice, FileRoundTripIsExactAndMalformedFilesAreRejected) {
  const PrimitiveLibrary& library = default_library();
  const std::string text = library_to_yaml(kRobot, library);
  const LibraryFile back = parse_library_yaml(text, "lib.yaml");
  ASSERT_EQ(back.library.primitives.size(), library.primitives.size());
  EXPECT_EQ(back.robot.body_mass_kg, kRobot.body_mass_kg);
  EXPECT_EQ(back.library.lattice.directions, library.lattice.directions);
  for (std::size_t i = 0; i < library.primitives.size(); ++i) {
    const Primitive &a = library.primitives[i], &b = back.library.primitives[i];
    ASSERT_EQ(a.duration_s, b.duration_s);
    ASSERT_EQ(a.displacement_m, b.displacement_m);
    ASSERT_EQ(a.segment.x.coefficients, b.segment.x.coefficients);
    ASSERT_EQ(a.segment.y.coefficients, b.segment.y.coefficients);
  }
  auto error = [](const std::string& t) {
    return test::input_error_of([&] { (void)parse_library_yaml(t, "lib.yaml"); });
  };
  EXPECT_NE(error("format: something-else/1\n").find("not a primitive library"), std::string::npos);
  EXPECT_NE(error(text.substr(0, text.size() / 2)).size(), 0u);  // cut in the middle of a primitive
  std::string bad = text;
  bad.replace(bad.find("duration_s: "), 12, "duration_s: -");
  EXPECT_NE(error(bad).find("duration_s"), std::string::npos);
  for (const char* cost : {"0", "-2"}) {  // a cost of 0 came from scripts/fuzz.sh
    std::string bad_cost = text;
    bad_cost.replace(bad_cost.find("cost: "), 6, std::string("cost: ") + cost + " #");
    EXPECT_NE(error(bad_cost).find("cost must be positive"), std::string::npos) << cost;
  }
  for (const char* id : {"3e+86", "-1", "2.5", "1e10"}) {  // 3e+86 came from scripts/fuzz.sh
    std::string bad_id = text;
    bad_id.replace(bad_id.find("id: 0"), 5, std::string("id: ") + id);
    EXPECT_NE(error(bad_id).find("id must be a whole number"), std::string::npos) << id;
  }
  EXPECT_NE(
      error("format: flatnav-primitives/1\nrobot: {}\nlattice: {directions: 0}\nprimitives: []\n").find("directions"),
      std::string::npos);
}

TEST(Lattice, RegenerationFromAMeasuredStateMeetsTheTargetAndLimits) {
  const AxisState x{0.03, 0.55, 0.02, 0.05, 0.1}, y{-0.02, 0.1, -0.01, 0.0, 0.0};
  const Regenerated r =
      regenerate_primitive(kCmu, PlanarState{x, y}, {1.2, 0.3}, {0.6, 0.0}, kRobot.lean_limit_rad, 1.0, 1.0);
  ASSERT_EQ(r.status, SolveStatus::kOk);
  const AxisState x0 = from_flat(kCmu, r.segment.x.jet(0.0));
  EXPECT_NEAR(x0.lean_accel_radps2, 0.1, 1e-9);
  const AxisState x1 = from_flat(kCmu, r.segment.x.jet(r.segment.duration_s()));
  EXPECT_NEAR(x1.x_m, 1.2, 1e-9);
  EXPECT_NEAR(x1.v_mps, 0.6, 1e-9);
  EXPECT_LE(max_combined_lean_rad(r.segment, kCmu.gravity_mps2), kRobot.lean_limit_rad * (1 + 1e-9));
  EXPECT_GE(r.segment.duration_s(), 1.0);  // stretched, never shortened
}

TEST(Lattice, LatticeFilesAreValidated) {
  auto error = [](const std::string& t) {
    return test::input_error_of([&] { (void)parse_lattice_yaml(t, "lattice.yaml", kRobot); });
  };
  EXPECT_TRUE(error("resolution_m: 0.2\ndirections: 8\n").empty());
  EXPECT_NE(error("resolution_m: -0.1\n").find("resolution_m"), std::string::npos);
  EXPECT_NE(error("speeds_mps: [0.5, 0.2]\n").find("speeds_mps"), std::string::npos);
  EXPECT_NE(error("speeds_mps: [0, 2.0]\n").find("speed limit"), std::string::npos);
  EXPECT_NE(error("directions: 2.5\n").find("whole"), std::string::npos);
  EXPECT_NE(error("colour: red\n").find("unknown key"), std::string::npos);
}

}  // namespace
}  // namespace flatnav

namespace flatnav {
namespace {

TEST(Lattice, LibraryFuzzFindingsAreInputErrors) {
  // From scripts/fuzz.sh: a library without its `lattice` key made yaml-cpp throw InvalidNode (not an
  // InputError) out of the reader. Missing sections are now reported, and any yaml-cpp exception
  // left becomes an InputError naming the file.
  for (const auto& entry : std::filesystem::directory_iterator(FLATNAV_SOURCE_DIR "/tests/fuzz/regressions")) {
    if (entry.path().filename().string().rfind("library", 0) != 0) continue;
    SCOPED_TRACE(entry.path().string());
    EXPECT_THROW((void)read_library_yaml(entry.path().string()), InputError);
  }
  const std::string no_lattice = "format: flatnav-primitives/1\nrobot: {}\nprimitives: []\n";
  try {
    (void)parse_library_yaml(no_lattice, "lib.yaml");
    ADD_FAILURE() << "accepted a library without a lattice";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("lattice"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("lib.yaml"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace flatnav
