# ros: flatnav on a ROS 1 master (Debian 12's roscpp 1.15), optional and thin. The nodes are C++17
# (ROS 1's message headers do not compile as C++20) and see flatnav only through bridge.hpp, a C++17
# header over plain structs; bridge.cpp is C++20 and drives the same NavigationWorld, Navigator and
# Simulation as `flatnav run`. flatnav_planner_node plans and answers each control step,
# flatnav_sim_node is the simulated ballbot, flatnav_map_node publishes a map_server YAML map.
# Builds on nav, sim and io; nothing below includes ROS.
add_library(flatnav_ros_bridge STATIC src/bridge.cpp)
target_include_directories(flatnav_ros_bridge PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(flatnav_ros_bridge PRIVATE flatnav::nav flatnav::sim flatnav::io)

foreach(node planner sim map)
  add_executable(flatnav_${node}_node src/${node}_node.cpp)
  set_target_properties(flatnav_${node}_node PROPERTIES CXX_STANDARD 17 RUNTIME_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
  # ROS's headers are not -Wpedantic clean; they are system headers here.
  target_link_libraries(flatnav_${node}_node PRIVATE flatnav_ros_bridge PkgConfig::FLATNAV_ROS)
endforeach()

# roslaunch finds the nodes through a package: this folder of the build, with its package.xml.
configure_file(package.xml ${CMAKE_CURRENT_BINARY_DIR}/package.xml COPYONLY)
configure_file(launch/depot.launch ${CMAKE_CURRENT_BINARY_DIR}/launch/depot.launch @ONLY)

# The end-to-end test on a private master (label `ros`; scripts/ros-test.sh runs it).
add_test(NAME RosNodesEndToEnd
         COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/tests/ros/test_ros_nodes.py ${CMAKE_CURRENT_BINARY_DIR}
                 ${PROJECT_SOURCE_DIR}/config/maps/depot.yaml)
set_tests_properties(RosNodesEndToEnd PROPERTIES LABELS ros TIMEOUT 120)

# `flatnav run --bag` read back by rosbag (info and the Python API).
add_test(NAME RosTripBagReadsBack
         COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/tests/ros/test_trip_bag.py $<TARGET_FILE:flatnav>
                 ${PROJECT_SOURCE_DIR}/config/maps/depot.yaml)
set_tests_properties(RosTripBagReadsBack PROPERTIES LABELS ros TIMEOUT 60)
