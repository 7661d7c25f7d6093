#pragma once
// ROS 1 bag files (format 2.0), written without ROS: Debian's rosbag C++ library does not build, and
// the core never includes ROS. A bag is the 13-byte version line, a 4,096-byte file header record,
// then uncompressed chunks of connection and message records, each chunk followed by one index record
// per connection in it, then every connection record again and one chunk info record per chunk (the
// file header's index_pos points at these). Every record is a little-endian uint32-sized header of
// `name=value` fields and a uint32-sized data block (http://wiki.ros.org/Bags/Format/2.0).
// Messages are serialized as roscpp does: little-endian, strings and variable arrays with a uint32
// length, fixed arrays without. The message conventions are the ROS nodes' (README, "ROS"): SI units,
// the map frame, the lean as the body's orientation.

#include <array>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "flatnav/maps/occupancy_grid.hpp"
#include "flatnav/primitives/trajectory_sampling.hpp"

namespace flatnav::io {

/// A ROS 1 message type as a bag's connection record names it.
struct RosMessageType {
  std::string_view name;        ///< "package/Type".
  std::string_view md5sum;      ///< As rosmsg md5 gives it.
  std::string_view definition;  ///< The .msg fields with every dependency, as gendeps --cat joins them.
};

/// The types flatnav writes (from the installed message packages, scripts/gen-ros-message-types.py).
namespace ros_types {
extern const RosMessageType kOccupancyGrid, kPath, kOdometry, kVector3Stamped, kVector3, kString;
}

/// A time as ROS keeps it: whole seconds and nanoseconds. Requires 0 <= seconds < 2^32.
struct RosTime {
  std::uint32_t sec = 0, nsec = 0;
  [[nodiscard]] static RosTime from_seconds(double seconds);
};

/// map_server's cell values: 0 free, 100 occupied, -1 unknown.
[[nodiscard]] std::int8_t ros_occupancy(Cell cell);

/// One message's wire bytes, built field by field in declaration order.
class RosMessage {
 public:
  RosMessage& u32(std::uint32_t v);
  RosMessage& i8(std::int8_t v);
  RosMessage& f32(float v);
  RosMessage& f64(double v);
  RosMessage& time(RosTime t);
  RosMessage& str(std::string_view s);
  /// std_msgs/Header; seq counts per topic (a bag's readers ignore it).
  RosMessage& header(std::uint32_t seq, RosTime stamp, std::string_view frame_id);
  /// geometry_msgs/Pose.
  RosMessage& pose(double x_m, double y_m, const std::array<double, 4>& q_xyzw);
  [[nodiscard]] std::vector<std::uint8_t> take() { return std::move(bytes_); }

 private:
  template <class T>
  RosMessage& raw(T v);
  std::vector<std::uint8_t> bytes_;
};

/// nav_msgs/OccupancyGrid of a grid (rows from the bottom, as map_server sends them).
[[nodiscard]] std::vector<std::uint8_t> occupancy_grid_message(const OccupancyGrid& grid, std::string_view frame,
                                                               RosTime stamp);
/// nav_msgs/Path with a pose per sample, each stamped stamp_offset_s + its time; poses carry no
/// orientation (w = 1), as the planner node sends them.
[[nodiscard]] std::vector<std::uint8_t> path_message(const std::vector<TrajectorySample>& samples,
                                                     std::string_view frame, double stamp_offset_s, std::uint32_t seq);
/// nav_msgs/Odometry of a planar state: position and velocity in `frame`, the lean as orientation and
/// its rate as angular velocity; zero covariances.
[[nodiscard]] std::vector<std::uint8_t> odometry_message(const AxisState& x, const AxisState& y, std::string_view frame,
                                                         std::string_view child_frame, RosTime stamp,
                                                         std::uint32_t seq);

/// A bag in memory. Messages may come in any order: the file holds them by time (stable), which
/// readers need within each chunk's index.
class BagWriter {
 public:
  /// A topic (one connection) of one type; latched topics are marked so (a player re-sends them).
  int add_topic(std::string topic, const RosMessageType& type, bool latching = false);
  void add_message(int topic, RosTime stamp, std::vector<std::uint8_t> bytes);
  /// The whole file.
  [[nodiscard]] std::string file_bytes() const;

 private:
  struct Topic {
    std::string name;
    RosMessageType type;
    bool latching;
  };
  struct Message {
    int topic;
    RosTime stamp;
    std::vector<std::uint8_t> bytes;
  };
  std::vector<Topic> topics_;
  std::vector<Message> messages_;
};

}  // namespace flatnav::io
