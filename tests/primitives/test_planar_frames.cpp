// A state seen from a turned and moved frame, and a quaternion's yaw and lean.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <array>
#include <cmath>

#include "flatnav/primitives/planar_frames.hpp"

namespace flatnav {
namespace {

TEST(PlanarFrames, AQuarterTurnMovesPositionsAndTurnsTheVectors) {
  // The child frame sits at (1, 2), turned a quarter to the left: its +x is the parent's +y.
  const PlanarState in_child{AxisState{0.5, 0.3, 0.02, 0.1, 0.4}, AxisState{0.0, -0.2, -0.01, 0.05, 0.0}};
  const PlanarState p = in_parent_frame(in_child, {1.0, 2.0, M_PI / 2});
  EXPECT_NEAR(p.x.x_m, 1.0, 1e-15);    // 1 - 0
  EXPECT_NEAR(p.y.x_m, 2.5, 1e-15);    // 2 + 0.5
  EXPECT_NEAR(p.x.v_mps, 0.2, 1e-15);  // -(-0.2)
  EXPECT_NEAR(p.y.v_mps, 0.3, 1e-15);
  EXPECT_NEAR(p.x.lean_rad, 0.01, 1e-15);
  EXPECT_NEAR(p.y.lean_rad, 0.02, 1e-15);
  EXPECT_NEAR(p.x.lean_rate_radps, -0.05, 1e-15);
  EXPECT_NEAR(p.y.lean_accel_radps2, 0.4, 1e-15);
}

TEST(PlanarFrames, TheInverseTransformGivesTheStateBack) {
  const PlanarState s{AxisState{3.0, 0.7, 0.05, -0.1, 0.2}, AxisState{-1.0, 0.4, -0.03, 0.2, -0.1}};
  const PlanarPose pose{0.4, -2.5, 0.7};
  const double c = std::cos(pose.yaw_rad), n = std::sin(pose.yaw_rad);
  const PlanarPose inverse{-(c * pose.x_m + n * pose.y_m), n * pose.x_m - c * pose.y_m, -pose.yaw_rad};
  const PlanarState back = in_parent_frame(in_parent_frame(s, pose), inverse);
  for (int axis = 0; axis < 2; ++axis) {
    EXPECT_NEAR(back[axis].x_m, s[axis].x_m, 1e-14);
    EXPECT_NEAR(back[axis].v_mps, s[axis].v_mps, 1e-14);
    EXPECT_NEAR(back[axis].lean_rad, s[axis].lean_rad, 1e-15);
    EXPECT_NEAR(back[axis].lean_rate_radps, s[axis].lean_rate_radps, 1e-15);
  }
  // Lengths do not change: a turn.
  EXPECT_NEAR(std::hypot(in_parent_frame(s, pose).x.v_mps, in_parent_frame(s, pose).y.v_mps), std::hypot(0.7, 0.4),
              1e-15);
}

TEST(PlanarFrames, TheYawOfAQuaternionAboutZAndWithTiltLeftOut) {
  for (double yaw : {0.0, 0.3, -2.0, 3.0}) {
    EXPECT_NEAR(yaw_of_quaternion(std::cos(yaw / 2), 0.0, 0.0, std::sin(yaw / 2)), yaw, 1e-12) << yaw;
  }
  // A yaw of 0.5 then a small roll about the fixed x axis: q = q_x(0.1) q_z(0.5).
  const double cr = std::cos(0.05), sr = std::sin(0.05), cy = std::cos(0.25), sy = std::sin(0.25);
  EXPECT_NEAR(yaw_of_quaternion(cr * cy, sr * cy, -sr * sy, cr * sy), 0.5, 0.01);
}

TEST(PlanarFrames, TheLeanQuaternionTurnsTheBodyTowardTheLean) {
  // Leaning toward +x (lean_x > 0) tips the body's up axis toward +x; toward +y tips it toward +y.
  const auto up = [](const std::array<double, 4>& q) {
    const double x = q[0], y = q[1], z = q[2], w = q[3];
    return std::array<double, 3>{2 * (x * z + w * y), 2 * (y * z - w * x), 1 - 2 * (x * x + y * y)};
  };
  const auto ux = up(lean_quaternion_xyzw(0.1, 0.0)), uy = up(lean_quaternion_xyzw(0.0, 0.1));
  EXPECT_NEAR(ux[0], std::sin(0.1), 1e-15);
  EXPECT_NEAR(ux[1], 0.0, 1e-15);
  EXPECT_NEAR(uy[1], std::sin(0.1), 1e-15);
  EXPECT_NEAR(uy[0], 0.0, 1e-15);
  // Both at once: roll -lean_y about x, then pitch lean_x about the fixed y.
  const double lx = 0.07, ly = -0.05;
  const auto both = up(lean_quaternion_xyzw(lx, ly));
  EXPECT_NEAR(both[0], std::sin(lx) * std::cos(ly), 1e-15);
  EXPECT_NEAR(both[1], std::sin(ly), 1e-15);
  EXPECT_NEAR(both[2], std::cos(lx) * std::cos(ly), 1e-15);
  // And back.
  const auto [qx, qy, qz, qw] = lean_quaternion_xyzw(lx, ly);
  const PlanarLean back = lean_of_quaternion(qw, qx, qy, qz);
  EXPECT_NEAR(back.x_rad, lx, 1e-15);
  EXPECT_NEAR(back.y_rad, ly, 1e-15);
}

TEST(PlanarFrames, TheLeanOfAnOrientationIsItsUpAxisWhateverTheHeading) {
  for (const auto& [lean_x, lean_y] : {std::pair{0.05, -0.02}, std::pair{-0.12, 0.08}, std::pair{0.3, 0.25}}) {
    // No yaw: the convention itself, roll -lean_y then pitch lean_x, read back exactly.
    const Eigen::Matrix3d tilt =
        (Eigen::AngleAxisd(lean_x, Eigen::Vector3d::UnitY()) * Eigen::AngleAxisd(-lean_y, Eigen::Vector3d::UnitX()))
            .toRotationMatrix();
    const Eigen::Quaterniond upright_heading(tilt);
    const PlanarLean plain =
        lean_of_quaternion(upright_heading.w(), upright_heading.x(), upright_heading.y(), upright_heading.z());
    EXPECT_NEAR(plain.x_rad, lean_x, 1e-14);
    EXPECT_NEAR(plain.y_rad, lean_y, 1e-14);
    for (double heading : {0.4, M_PI / 2, -2.5, M_PI}) {
      // The same body turned about the vertical: its up axis turns with it, so the lean does too.
      const Eigen::Matrix3d r = Eigen::AngleAxisd(heading, Eigen::Vector3d::UnitZ()).toRotationMatrix() * tilt;
      const Eigen::Vector3d up = r.col(2);
      const Eigen::Quaterniond q(r);
      const PlanarLean lean = lean_of_quaternion(q.w(), q.x(), q.y(), q.z());
      EXPECT_NEAR(std::sin(lean.x_rad) * std::cos(lean.y_rad), up.x(), 1e-14) << heading;
      EXPECT_NEAR(std::sin(lean.y_rad), up.y(), 1e-14) << heading;
      EXPECT_NEAR(std::cos(lean.x_rad) * std::cos(lean.y_rad), up.z(), 1e-14) << heading;
      EXPECT_NEAR(std::remainder(yaw_of_quaternion(q.w(), q.x(), q.y(), q.z()) - heading, 2 * M_PI), 0.0, 1e-12)
          << heading;
      // How far it leans does not depend on the heading.
      EXPECT_NEAR(std::acos(std::cos(lean.x_rad) * std::cos(lean.y_rad)),
                  std::acos(std::cos(lean_x) * std::cos(lean_y)), 1e-12);
    }
  }
}

}  // namespace
}  // namespace flatnav
