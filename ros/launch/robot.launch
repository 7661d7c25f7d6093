<!-- A real ballbot: the map and the planner, no simulation. The robot's driver publishes odometry on
     /odom (in odom_frame, which tf ties to map_frame) and follows /flatnav/command (or cmd_vel, or
     /flatnav/joint_trajectory); goals come on the move_base action or /move_base_simple/goal.
       roslaunch flatnav robot.launch map:=/path/to/map.yaml robot:=/path/to/robot.yaml -->
<launch>
  <arg name="map" default="$(find flatnav)/maps/depot.yaml" doc="map_server YAML map"/>
  <arg name="robot" default="" doc="robot parameter YAML (empty: the built-in CMU ballbot)"/>
  <arg name="primitives" default="" doc="primitive library YAML (empty: generated for the robot)"/>
  <arg name="map_frame" default="map"/>
  <arg name="odom_frame" default="odom"/>
  <arg name="base_frame" default="base_link"/>
  <arg name="time_budget_ms" default="2000" doc="planning budget per search, ms"/>
  <arg name="use_sim_time" default="false"/>
  <arg name="search_horizon_s" default="0.2"/>
  <arg name="set_sim_time" default="true" doc="set /use_sim_time here (sim.launch sets it itself)"/>
  <!-- Unused here, accepted so that sim.launch can pass all its arguments. -->
  <arg name="real_time" default="auto"/>
  <arg name="rate_factor" default="1.0"/>
  <arg name="start_x" default="0.0"/>
  <arg name="start_y" default="0.0"/>
  <arg name="laser" default="false"/>
  <arg name="obstacles" default="[]"/>
  <param if="$(arg set_sim_time)" name="/use_sim_time" value="$(arg use_sim_time)"/>
  <node pkg="flatnav" type="flatnav_map_node" name="flatnav_map" output="screen" respawn="true">
    <param name="yaml" value="$(arg map)"/>
    <param name="frame_id" value="$(arg map_frame)"/>
  </node>
  <node pkg="flatnav" type="flatnav_planner_node" name="flatnav_planner" output="screen" respawn="true">
    <param name="robot" value="$(arg robot)"/>
    <param name="primitives" value="$(arg primitives)"/>
    <param name="frame_id" value="$(arg map_frame)"/>
    <param name="time_budget_ms" value="$(arg time_budget_ms)"/>
    <param name="search_horizon_s" value="$(arg search_horizon_s)"/>
  </node>
</launch>
