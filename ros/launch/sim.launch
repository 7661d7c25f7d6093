<!-- The simulated ballbot: the map, the planner and the simulated robot on one master.
       ROS_PACKAGE_PATH=build-ros/ros roslaunch flatnav sim.launch     (the build tree)
       roslaunch flatnav sim.launch                                     (a catkin or install space)
     then send a goal (the move_base action, or):
       rostopic pub -1 /move_base_simple/goal geometry_msgs/PoseStamped
         '{header: {frame_id: map}, pose: {position: {x: 25.0, y: 7.3}, orientation: {w: 1.0}}}'
     On simulated time (the default) the simulation drives /clock and runs in lockstep with the
     planner, rate_factor times real time; with use_sim_time:=false it runs on the wall clock in real
     time. -->
<launch>
  <arg name="map" default="$(find flatnav)/maps/depot.yaml" doc="map_server YAML map"/>
  <arg name="robot" default="" doc="robot parameter YAML (empty: the built-in CMU ballbot)"/>
  <arg name="primitives" default="" doc="primitive library YAML (empty: generated for the robot)"/>
  <arg name="map_frame" default="map"/>
  <arg name="odom_frame" default="odom"/>
  <arg name="base_frame" default="base_link"/>
  <arg name="time_budget_ms" default="2000" doc="planning budget per search, ms"/>
  <arg name="use_sim_time" default="true"/>
  <arg name="real_time" default="auto" doc="true: never wait for the planner; false: lockstep; auto: real time on the wall clock only"/>
  <arg name="rate_factor" default="1.0" doc="simulated time over wall time (simulated time only)"/>
  <arg name="laser" default="true" doc="simulate a planar laser on scan (the planner adds what it sees to its map)"/>
  <arg name="obstacles" default="[]" doc="round obstacles of the sim's world beyond the map: [x, y, radius, ...] (m)"/>
  <arg name="start_x" default="2.5"/>
  <arg name="start_y" default="2.0"/>
  <!-- A plan from a moving state takes over this far ahead (plan-clock s): raise it with rate_factor. -->
  <arg name="search_horizon_s" default="0.2"/>
  <param name="/use_sim_time" value="$(arg use_sim_time)"/>
  <include file="$(dirname)/robot.launch" pass_all_args="true">
    <arg name="set_sim_time" value="false"/>
  </include>
  <node pkg="flatnav" type="flatnav_sim_node" name="flatnav_sim" output="screen" respawn="true">
    <param name="robot" value="$(arg robot)"/>
    <param name="start_x" value="$(arg start_x)"/>
    <param name="start_y" value="$(arg start_y)"/>
    <param name="rate_factor" value="$(arg rate_factor)"/>
    <param name="real_time" value="$(arg real_time)"/>
    <param name="laser" value="$(arg laser)"/>
    <rosparam param="obstacles" subst_value="true">$(arg obstacles)</rosparam>
    <param name="map_frame" value="$(arg map_frame)"/>
    <param name="odom_frame" value="$(arg odom_frame)"/>
    <param name="base_frame" value="$(arg base_frame)"/>
  </node>
</launch>
