#pragma once
// A message serialized where it is made, away from roscpp's publishing lock (C++17). roscpp
// serializes every message while it holds one lock that each publish in the process takes, so a
// trajectory of thousands of samples, sent by the publishing thread, held the control step's own
// small messages for milliseconds. Published on M's topic, a Serialized<M> is M to every
// subscriber; under the lock its bytes are only copied.

#include <ros/message_traits.h>
#include <ros/serialization.h>

#include <boost/shared_array.hpp>
#include <cstdint>
#include <cstring>

namespace flatnav::ros_msgs {

template <class M>
struct Serialized {
  boost::shared_array<std::uint8_t> bytes;
  std::uint32_t size = 0;
};

/// `message` serialized now, on the caller's thread.
template <class M>
Serialized<M> serialized(const M& message) {
  Serialized<M> out;
  out.size = ros::serialization::serializationLength(message);
  out.bytes.reset(new std::uint8_t[out.size]);
  ros::serialization::OStream stream(out.bytes.get(), out.size);
  ros::serialization::serialize(stream, message);
  return out;
}

}  // namespace flatnav::ros_msgs

namespace ros::message_traits {

template <class M>
struct MD5Sum<flatnav::ros_msgs::Serialized<M>> {
  static const char* value() { return MD5Sum<M>::value(); }
  static const char* value(const flatnav::ros_msgs::Serialized<M>& /*m*/) { return value(); }
};

template <class M>
struct DataType<flatnav::ros_msgs::Serialized<M>> {
  static const char* value() { return DataType<M>::value(); }
  static const char* value(const flatnav::ros_msgs::Serialized<M>& /*m*/) { return value(); }
};

template <class M>
struct Definition<flatnav::ros_msgs::Serialized<M>> {
  static const char* value() { return Definition<M>::value(); }
  static const char* value(const flatnav::ros_msgs::Serialized<M>& /*m*/) { return value(); }
};

}  // namespace ros::message_traits

namespace ros::serialization {

template <class M>
struct Serializer<flatnav::ros_msgs::Serialized<M>> {
  template <typename Stream>
  static void write(Stream& stream, const flatnav::ros_msgs::Serialized<M>& m) {
    std::memcpy(stream.advance(m.size), m.bytes.get(), m.size);
  }
  static std::uint32_t serializedLength(const flatnav::ros_msgs::Serialized<M>& m) { return m.size; }
};

}  // namespace ros::serialization
