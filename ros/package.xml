<?xml version="1.0"?>
<!-- Lets roslaunch find the nodes: ROS_PACKAGE_PATH=<build>/ros (see README, "ROS"). -->
<package format="2">
  <name>flatnav</name>
  <version>0.1.0</version>
  <description>flatnav's planner, simulated-ballbot and map nodes</description>
  <maintainer email="flatnav@example.org">flatnav</maintainer>
  <license>BSD</license>
  <buildtool_depend>cmake</buildtool_depend>
  <depend>roscpp</depend>
  <depend>nav_msgs</depend>
  <depend>geometry_msgs</depend>
  <depend>std_msgs</depend>
  <depend>tf2_ros</depend>
</package>
