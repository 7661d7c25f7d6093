// flatnav_map_node: publishes a map_server YAML map on /map, latched, as map_server does (Debian
// ships no map_server).
#include <ros/ros.h>

#include <nav_msgs/OccupancyGrid.h>

#include <string>

#include "flatnav/ros/bridge.hpp"
#include "master_watch.hpp"
#include "ros_messages.hpp"

int main(int argc, char** argv) {
  ros::init(argc, argv, "flatnav_map");
  ros::NodeHandle nh, pnh("~");
  std::string path, frame;
  pnh.param<std::string>("yaml", path, "");
  pnh.param<std::string>("frame_id", frame, "map");
  if (path.empty()) {
    ROS_FATAL("flatnav_map: set the ~yaml parameter to a map_server YAML map");
    return 2;
  }
  flatnav::ros_bridge::GridData grid;
  try {
    grid = flatnav::ros_bridge::read_map_yaml(path);
  } catch (const std::exception& e) {
    ROS_FATAL("flatnav_map: %s", e.what());
    return 2;
  }
  ros::Publisher pub = nh.advertise<nav_msgs::OccupancyGrid>("map", 1, true);
  nav_msgs::OccupancyGrid msg = flatnav::ros_msgs::grid_message(grid, frame);
  msg.header.stamp = ros::Time::now();
  msg.info.map_load_time = msg.header.stamp;
  pub.publish(msg);
  ROS_INFO("flatnav_map: %s, %d x %d cells at %.3f m, on /map", path.c_str(), grid.width, grid.height,
           grid.resolution_m);
  const flatnav::ros_nodes::MasterWatch master;
  ros::spin();
  return master.exit_code();
}
