#include "flatnav/io/rosbag.hpp"

#include <algorithm>
#include <bit>
#include <cassert>
#include <cmath>
#include <cstring>
#include <map>

#include "flatnav/primitives/planar_frames.hpp"

namespace flatnav::io {

namespace ros_types {
#include "ros_message_types.inc"
}  // namespace ros_types

static_assert(std::endian::native == std::endian::little, "bags are little-endian; this writer copies native bytes");

RosTime RosTime::from_seconds(double seconds) {
  assert(seconds >= 0.0 && seconds < 4294967296.0);
  const double whole = std::floor(seconds);
  auto nsec = static_cast<std::uint32_t>(std::llround((seconds - whole) * 1e9));
  auto sec = static_cast<std::uint32_t>(whole);
  if (nsec >= 1000000000u) ++sec, nsec -= 1000000000u;
  return {sec, nsec};
}

std::int8_t ros_occupancy(Cell cell) { return cell == Cell::kFree ? 0 : cell == Cell::kOccupied ? 100 : -1; }

template <class T>
RosMessage& RosMessage::raw(T v) {
  const auto* p = reinterpret_cast<const std::uint8_t*>(&v);
  bytes_.insert(bytes_.end(), p, p + sizeof(T));
  return *this;
}

RosMessage& RosMessage::u32(std::uint32_t v) { return raw(v); }
RosMessage& RosMessage::i8(std::int8_t v) { return raw(v); }
RosMessage& RosMessage::f32(float v) { return raw(v); }
RosMessage& RosMessage::f64(double v) { return raw(v); }
RosMessage& RosMessage::time(RosTime t) { return u32(t.sec).u32(t.nsec); }

RosMessage& RosMessage::str(std::string_view s) {
  u32(static_cast<std::uint32_t>(s.size()));
  bytes_.insert(bytes_.end(), s.begin(), s.end());
  return *this;
}

RosMessage& RosMessage::header(std::uint32_t seq, RosTime stamp, std::string_view frame_id) {
  return u32(seq).time(stamp).str(frame_id);
}

RosMessage& RosMessage::pose(double x_m, double y_m, const std::array<double, 4>& q_xyzw) {
  f64(x_m).f64(y_m).f64(0.0);
  for (double q : q_xyzw) f64(q);
  return *this;
}

std::vector<std::uint8_t> occupancy_grid_message(const OccupancyGrid& grid, std::string_view frame, RosTime stamp) {
  RosMessage m;
  m.header(0, stamp, frame).time(stamp).f32(static_cast<float>(grid.resolution_m));
  m.u32(static_cast<std::uint32_t>(grid.width)).u32(static_cast<std::uint32_t>(grid.height));
  m.pose(grid.origin_x_m, grid.origin_y_m, {0.0, 0.0, 0.0, 1.0});
  m.u32(static_cast<std::uint32_t>(grid.cells.size()));
  for (Cell c : grid.cells) m.i8(ros_occupancy(c));
  return m.take();
}

std::vector<std::uint8_t> path_message(const std::vector<TrajectorySample>& samples, std::string_view frame,
                                       double stamp_offset_s, std::uint32_t seq) {
  const auto stamp = [&](double t_s) { return RosTime::from_seconds(std::max(0.0, stamp_offset_s + t_s)); };
  RosMessage m;
  m.header(seq, stamp(samples.empty() ? 0.0 : samples.front().t_s), frame);
  m.u32(static_cast<std::uint32_t>(samples.size()));
  for (std::uint32_t i = 0; i < samples.size(); ++i) {
    m.header(i, stamp(samples[i].t_s), frame).pose(samples[i].x.x_m, samples[i].y.x_m, {0.0, 0.0, 0.0, 1.0});
  }
  return m.take();
}

std::vector<std::uint8_t> odometry_message(const AxisState& x, const AxisState& y, std::string_view frame,
                                           std::string_view child_frame, RosTime stamp, std::uint32_t seq) {
  constexpr int kCovariance = 36;
  RosMessage m;
  m.header(seq, stamp, frame).str(child_frame);
  m.pose(x.x_m, y.x_m, lean_quaternion_xyzw(x.lean_rad, y.lean_rad));
  for (int i = 0; i < kCovariance; ++i) m.f64(0.0);
  // Twist: linear (vx, vy, 0), angular (-lean_rate_y, lean_rate_x, 0), as the orientation turns.
  m.f64(x.v_mps).f64(y.v_mps).f64(0.0).f64(-y.lean_rate_radps).f64(x.lean_rate_radps).f64(0.0);
  for (int i = 0; i < kCovariance; ++i) m.f64(0.0);
  return m.take();
}

int BagWriter::add_topic(std::string topic, const RosMessageType& type, bool latching) {
  topics_.push_back({std::move(topic), type, latching});
  return static_cast<int>(topics_.size()) - 1;
}

void BagWriter::add_message(int topic, RosTime stamp, std::vector<std::uint8_t> bytes) {
  assert(topic >= 0 && topic < static_cast<int>(topics_.size()));
  messages_.push_back({topic, stamp, std::move(bytes)});
}

namespace {

constexpr std::string_view kVersionLine = "#ROSBAG V2.0\n";
constexpr std::size_t kFileHeaderLength = 4096;      // the header record's header and padding, as rosbag pads it
constexpr std::size_t kChunkThreshold = 768 * 1024;  // rosbag's default chunk size
enum Op : std::uint8_t {
  kMessageData = 0x02,
  kFileHeader = 0x03,
  kIndexData = 0x04,
  kChunk = 0x05,
  kChunkInfo = 0x06,
  kConnection = 0x07
};

bool operator<(RosTime a, RosTime b) { return a.sec != b.sec ? a.sec < b.sec : a.nsec < b.nsec; }

/// Bytes of fixed-size little-endian values.
template <class T>
std::string le(T v) {
  std::string s(sizeof(T), '\0');
  std::memcpy(s.data(), &v, sizeof(T));
  return s;
}
std::string le_time(RosTime t) { return le(t.sec) + le(t.nsec); }

/// A record header: `name=value` fields, each with its uint32 length.
class Fields {
 public:
  Fields& add(std::string_view name, std::string_view value) {
    text_ += le(static_cast<std::uint32_t>(name.size() + 1 + value.size()));
    text_.append(name).append("=").append(value);
    return *this;
  }
  Fields& op(Op op) { return add("op", std::string(1, static_cast<char>(op))); }
  [[nodiscard]] const std::string& text() const { return text_; }

 private:
  std::string text_;
};

void append_record(std::string& out, const Fields& header, std::string_view data) {
  out += le(static_cast<std::uint32_t>(header.text().size()));
  out += header.text();
  out += le(static_cast<std::uint32_t>(data.size()));
  out.append(data);
}

struct Connection {
  const std::string& topic;
  const RosMessageType& type;
  bool latching;
};

void append_connection(std::string& out, std::uint32_t id, const Connection& c) {
  Fields data;
  data.add("topic", c.topic)
      .add("type", c.type.name)
      .add("md5sum", c.type.md5sum)
      .add("message_definition", c.type.definition);
  if (c.latching) data.add("latching", "1");
  append_record(out, Fields().op(kConnection).add("conn", le(id)).add("topic", c.topic), data.text());
}

struct ChunkSummary {
  std::uint64_t position = 0;
  RosTime start, end;
  std::map<std::uint32_t, std::uint32_t> counts;  // connection -> messages, in connection order
};

}  // namespace

std::string BagWriter::file_bytes() const {
  std::vector<const Message*> order;
  for (const Message& m : messages_) order.push_back(&m);
  std::stable_sort(order.begin(), order.end(), [](const Message* a, const Message* b) { return a->stamp < b->stamp; });

  std::string file(kVersionLine);
  const std::size_t header_at = file.size();
  std::vector<ChunkSummary> chunks;
  std::vector<bool> announced(topics_.size(), false);
  std::string file_body;
  const auto connection = [&](std::size_t id) {
    return Connection{topics_[id].name, topics_[id].type, topics_[id].latching};
  };
  for (std::size_t next = 0; next < order.size();) {
    // One chunk: records up to the threshold, each connection announced before its first message.
    ChunkSummary chunk;
    chunk.start = order[next]->stamp;
    std::string data;
    std::map<std::uint32_t, std::string> index;  // connection -> (time, offset) entries
    for (; next < order.size() && (data.empty() || data.size() < kChunkThreshold); ++next) {
      const Message& m = *order[next];
      const auto id = static_cast<std::uint32_t>(m.topic);
      if (!announced[id]) append_connection(data, id, connection(id)), announced[id] = true;
      index[id] += le_time(m.stamp) + le(static_cast<std::uint32_t>(data.size()));
      ++chunk.counts[id];
      chunk.end = m.stamp;
      append_record(data, Fields().op(kMessageData).add("conn", le(id)).add("time", le_time(m.stamp)),
                    std::string_view(reinterpret_cast<const char*>(m.bytes.data()), m.bytes.size()));
    }
    chunk.position = kFileHeaderLength + 8 + header_at + file_body.size();
    append_record(
        file_body,
        Fields().op(kChunk).add("compression", "none").add("size", le(static_cast<std::uint32_t>(data.size()))), data);
    for (const auto& [id, entries] : index) {
      append_record(file_body,
                    Fields()
                        .op(kIndexData)
                        .add("ver", le(std::uint32_t{1}))
                        .add("conn", le(id))
                        .add("count", le(chunk.counts[id])),
                    entries);
    }
    chunks.push_back(std::move(chunk));
  }
  const std::uint64_t index_position = kFileHeaderLength + 8 + header_at + file_body.size();
  for (std::size_t id = 0; id < topics_.size(); ++id)
    append_connection(file_body, static_cast<std::uint32_t>(id), connection(id));
  for (const ChunkSummary& c : chunks) {
    std::string counts;
    for (const auto& [id, n] : c.counts) counts += le(id) + le(n);
    append_record(file_body,
                  Fields()
                      .op(kChunkInfo)
                      .add("ver", le(std::uint32_t{1}))
                      .add("chunk_pos", le(c.position))
                      .add("start_time", le_time(c.start))
                      .add("end_time", le_time(c.end))
                      .add("count", le(static_cast<std::uint32_t>(c.counts.size()))),
                  counts);
  }
  Fields header;
  header.op(kFileHeader)
      .add("index_pos", le(index_position))
      .add("conn_count", le(static_cast<std::uint32_t>(topics_.size())))
      .add("chunk_count", le(static_cast<std::uint32_t>(chunks.size())));
  assert(header.text().size() < kFileHeaderLength);
  append_record(file, header, std::string(kFileHeaderLength - header.text().size(), ' '));
  return file + file_body;
}

}  // namespace flatnav::io
