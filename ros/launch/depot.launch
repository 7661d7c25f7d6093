<!-- The bundled depot map, the planner and the simulated ballbot on one master (roslaunch starts it).
     ROS_PACKAGE_PATH=build-ros/ros roslaunch build-ros/ros/launch/depot.launch
     then send a goal: rostopic pub -1 /move_base_simple/goal geometry_msgs/PoseStamped
       '{header: {frame_id: map}, pose: {position: {x: 25.0, y: 7.3}, orientation: {w: 1.0}}}' -->
<launch>
  <arg name="map" default="@PROJECT_SOURCE_DIR@/config/maps/depot.yaml"/>
  <arg name="start_x" default="2.5"/>
  <arg name="start_y" default="2.0"/>
  <arg name="rate_factor" default="1.0"/>
  <!-- A plan from a moving state takes over this far ahead (plan-clock s): raise it with rate_factor. -->
  <arg name="search_horizon_s" default="0.2"/>
  <param name="/use_sim_time" value="true"/>
  <node pkg="flatnav" type="flatnav_map_node" name="flatnav_map" output="screen" respawn="true">
    <param name="yaml" value="$(arg map)"/>
  </node>
  <node pkg="flatnav" type="flatnav_planner_node" name="flatnav_planner" output="screen" respawn="true">
    <param name="time_budget_ms" value="2000"/>
    <param name="search_horizon_s" value="$(arg search_horizon_s)"/>
  </node>
  <node pkg="flatnav" type="flatnav_sim_node" name="flatnav_sim" output="screen" respawn="true">
    <param name="start_x" value="$(arg start_x)"/>
    <param name="start_y" value="$(arg start_y)"/>
    <param name="rate_factor" value="$(arg rate_factor)"/>
  </node>
</launch>
