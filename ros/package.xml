<?xml version="1.0"?>
<!-- flatnav's ROS 1 package. A catkin workspace with this repository in src/ builds it with
     catkin_make (ros/CMakeLists.txt builds flatnav's libraries first); the plain CMake build with
     -DFLATNAV_BUILD_ROS=ON makes <build>/ros the package folder (ROS_PACKAGE_PATH=<build>/ros). -->
<package format="2">
  <name>flatnav</name>
  <version>0.1.0</version>
  <description>flatnav's planner, simulated-ballbot and map nodes: dynamically feasible plans for a ballbot</description>
  <maintainer email="flatnav@example.org">flatnav</maintainer>
  <license>BSD</license>
  <buildtool_depend>catkin</buildtool_depend>
  <depend>roscpp</depend>
  <depend>actionlib</depend>
  <depend>move_base_msgs</depend>
  <depend>diagnostic_msgs</depend>
  <depend>nav_msgs</depend>
  <depend>geometry_msgs</depend>
  <depend>sensor_msgs</depend>
  <depend>std_msgs</depend>
  <depend>trajectory_msgs</depend>
  <depend>rosgraph_msgs</depend>
  <depend>tf2_ros</depend>
  <exec_depend>roslaunch</exec_depend>
</package>
