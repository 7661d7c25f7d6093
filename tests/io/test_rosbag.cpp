// The bag writer's container, walked record by record as a reader does (the wiki's format 2.0):
// tests/ros/test_trip_bag.py reads a trip back with ROS's own rosbag; these run without ROS.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <map>
#include <string>

#include "flatnav/io/rosbag.hpp"

namespace flatnav {
namespace {

using io::BagWriter;
using io::RosMessage;
using io::RosTime;

template <class T>
T read_le(const std::string& s, std::size_t at) {
  T v;
  std::memcpy(&v, s.data() + at, sizeof(T));
  return v;
}

struct Record {
  std::map<std::string, std::string> fields;
  std::string data;
  std::size_t end = 0;
  [[nodiscard]] int op() const { return static_cast<unsigned char>(fields.at("op")[0]); }
  template <class T>
  [[nodiscard]] T field(const std::string& name) const {
    EXPECT_EQ(fields.at(name).size(), sizeof(T)) << name;
    return read_le<T>(fields.at(name), 0);
  }
};

std::map<std::string, std::string> parse_fields(const std::string& header) {
  std::map<std::string, std::string> fields;
  for (std::size_t at = 0; at < header.size();) {
    const auto n = read_le<std::uint32_t>(header, at);
    const std::string field = header.substr(at + 4, n);
    const std::size_t eq = field.find('=');
    fields[field.substr(0, eq)] = field.substr(eq + 1);
    at += 4 + n;
  }
  return fields;
}

Record read_record(const std::string& file, std::size_t at) {
  Record r;
  const auto header_len = read_le<std::uint32_t>(file, at);
  r.fields = parse_fields(file.substr(at + 4, header_len));
  const auto data_len = read_le<std::uint32_t>(file, at + 4 + header_len);
  r.data = file.substr(at + 8 + header_len, data_len);
  r.end = at + 8 + header_len + data_len;
  EXPECT_LE(r.end, file.size());
  return r;
}

/// A bag of two topics whose messages come out of time order, big enough for several chunks.
BagWriter two_topic_bag(int messages) {
  BagWriter bag;
  const int a = bag.add_topic("/a", io::ros_types::kString, true);
  const int b = bag.add_topic("/b", io::ros_types::kVector3);
  for (int i = messages - 1; i >= 0; --i) {
    const RosTime t = RosTime::from_seconds(100.0 + 0.01 * i);
    if (i % 3 == 0) bag.add_message(a, t, RosMessage().str(std::string(1000, 'a')).take());
    bag.add_message(b, t, RosMessage().f64(i).f64(0).f64(0).take());
  }
  return bag;
}

TEST(RosBag, EveryIndexPointsAtItsMessageAndTheSummaryCountsThemAll) {
  constexpr int kMessages = 3000;  // ~1.1 MB of /a: more than one 768 KB chunk
  const BagWriter bag = two_topic_bag(kMessages);
  const std::string file = bag.file_bytes();
  ASSERT_EQ(file.substr(0, 13), "#ROSBAG V2.0\n");
  const Record header = read_record(file, 13);
  ASSERT_EQ(header.op(), 0x03);
  EXPECT_EQ(header.end, 13u + 4096u + 8u);  // padded as rosbag pads it
  const auto index_pos = header.field<std::uint64_t>("index_pos");
  const auto chunk_count = header.field<std::uint32_t>("chunk_count");
  EXPECT_EQ(header.field<std::uint32_t>("conn_count"), 2u);
  EXPECT_GE(chunk_count, 2u);

  // The chunks and their index records, up to index_pos.
  std::map<std::uint32_t, long> indexed;
  std::vector<std::size_t> chunk_positions;
  double last_time = -1.0;
  std::size_t at = header.end;
  while (at < index_pos) {
    const Record chunk = read_record(file, at);
    ASSERT_EQ(chunk.op(), 0x05);
    EXPECT_EQ(chunk.fields.at("compression"), "none");
    EXPECT_EQ(chunk.field<std::uint32_t>("size"), chunk.data.size());
    chunk_positions.push_back(at);
    at = chunk.end;
    while (at < index_pos && read_record(file, at).op() == 0x04) {
      const Record index = read_record(file, at);
      const auto conn = index.field<std::uint32_t>("conn");
      const auto count = index.field<std::uint32_t>("count");
      ASSERT_EQ(index.data.size(), count * 12u);
      for (std::uint32_t i = 0; i < count; ++i) {
        const RosTime t{read_le<std::uint32_t>(index.data, 12 * i), read_le<std::uint32_t>(index.data, 12 * i + 4)};
        const Record message = read_record(chunk.data, read_le<std::uint32_t>(index.data, 12 * i + 8));
        ASSERT_EQ(message.op(), 0x02);
        EXPECT_EQ(message.field<std::uint32_t>("conn"), conn);
        EXPECT_EQ(message.field<std::uint64_t>("time"), (std::uint64_t{t.nsec} << 32) | t.sec);
        const double seconds = t.sec + 1e-9 * t.nsec;
        if (conn == 1) {
          EXPECT_GE(seconds, last_time);  // one connection's entries in time order
          last_time = seconds;
          EXPECT_NEAR(read_le<double>(message.data, 0), std::round((seconds - 100.0) / 0.01), 1e-9);
        }
      }
      indexed[conn] += count;
      at = index.end;
    }
  }
  ASSERT_EQ(at, index_pos);
  EXPECT_EQ(chunk_positions.size(), chunk_count);
  EXPECT_EQ(indexed[0], kMessages / 3);
  EXPECT_EQ(indexed[1], kMessages);

  // Then every connection record, then one chunk info per chunk whose counts add up.
  for (std::uint32_t id = 0; id < 2; ++id) {
    const Record c = read_record(file, at);
    ASSERT_EQ(c.op(), 0x07);
    EXPECT_EQ(c.field<std::uint32_t>("conn"), id);
    const auto data = parse_fields(c.data);
    EXPECT_EQ(data.at("topic"), id == 0 ? "/a" : "/b");
    EXPECT_EQ(data.at("type"), id == 0 ? "std_msgs/String" : "geometry_msgs/Vector3");
    EXPECT_EQ(data.at("md5sum").size(), 32u);
    EXPECT_EQ(data.count("latching"), id == 0 ? 1u : 0u);
    at = c.end;
  }
  std::map<std::uint32_t, long> summarized;
  for (std::size_t position : chunk_positions) {
    const Record info = read_record(file, at);
    ASSERT_EQ(info.op(), 0x06);
    EXPECT_EQ(info.field<std::uint64_t>("chunk_pos"), position);
    const auto count = info.field<std::uint32_t>("count");
    for (std::uint32_t i = 0; i < count; ++i)
      summarized[read_le<std::uint32_t>(info.data, 8 * i)] += read_le<std::uint32_t>(info.data, 8 * i + 4);
    EXPECT_LE(info.field<std::uint64_t>("start_time"), info.field<std::uint64_t>("end_time"));
    at = info.end;
  }
  EXPECT_EQ(at, file.size());
  EXPECT_EQ(summarized, indexed);
}

TEST(RosBag, TimesRoundToTheNearestNanosecondAndCarryIntoSeconds) {
  EXPECT_EQ(RosTime::from_seconds(1.5).sec, 1u);
  EXPECT_EQ(RosTime::from_seconds(1.5).nsec, 500000000u);
  const RosTime carried = RosTime::from_seconds(2.9999999999);
  EXPECT_EQ(carried.sec, 3u);
  EXPECT_EQ(carried.nsec, 0u);
}

TEST(RosBag, OdometryHasTheWireLayoutOfItsDefinition) {
  // Header (seq, stamp, "map"), child "base_link", pose 7 float64 + 36 covariance, twist 6 + 36.
  const std::vector<std::uint8_t> odom =
      io::odometry_message({1, 2, 0.03, 0.4, 0}, {5, 6, -0.07, 0.8, 0}, "map", "base_link", RosTime{7, 8}, 9);
  ASSERT_EQ(odom.size(), 4u + 8u + (4u + 3u) + (4u + 9u) + 8u * (7 + 36) + 8u * (6 + 36));
  const std::string bytes(odom.begin(), odom.end());
  EXPECT_EQ(read_le<std::uint32_t>(bytes, 0), 9u);
  EXPECT_EQ(read_le<std::uint32_t>(bytes, 4), 7u);
  const std::size_t pose_at = 4 + 8 + 7 + 13;
  EXPECT_EQ(read_le<double>(bytes, pose_at), 1.0);
  EXPECT_EQ(read_le<double>(bytes, pose_at + 8), 5.0);
  double norm = 0.0;
  for (int i = 0; i < 4; ++i) norm += std::pow(read_le<double>(bytes, pose_at + 24 + 8 * i), 2);
  EXPECT_NEAR(norm, 1.0, 1e-15);
  const std::size_t twist_at = pose_at + 8 * (7 + 36);
  EXPECT_EQ(read_le<double>(bytes, twist_at), 2.0);        // vx
  EXPECT_EQ(read_le<double>(bytes, twist_at + 8), 6.0);    // vy
  EXPECT_EQ(read_le<double>(bytes, twist_at + 24), -0.8);  // about x: -lean_rate_y
  EXPECT_EQ(read_le<double>(bytes, twist_at + 32), 0.4);   // about y: lean_rate_x
}

}  // namespace
}  // namespace flatnav
