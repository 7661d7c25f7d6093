# ros: flatnav on a ROS 1 master (Debian 12's roscpp 1.15), optional and thin. The nodes are C++17
# (ROS 1's message headers do not compile as C++20) and see flatnav only through bridge.hpp, a C++17
# header over plain structs; bridge.cpp is C++20 and drives the same NavigationWorld, Navigator and
# Simulation as `flatnav run`. flatnav_planner_node plans and answers each control step,
# flatnav_sim_node is the simulated ballbot, flatnav_map_node publishes a map_server YAML map.
# Builds on nav, sim and io; nothing below includes ROS.
#
# Two ways in: the plain build (-DFLATNAV_BUILD_ROS=ON at the top level), where <build>/ros is the
# package folder for ROS_PACKAGE_PATH; or this folder as a catkin package (catkin_make with the
# repository in a workspace's src/), where it builds flatnav's libraries from the folder above first.
set(FLATNAV_REPO_DIR ${CMAKE_CURRENT_SOURCE_DIR}/..)
if(NOT TARGET flatnav::nav)
  cmake_minimum_required(VERSION 3.25)
  project(flatnav LANGUAGES CXX)
  set(FLATNAV_BUILD_TESTS OFF CACHE BOOL "" FORCE)
  set(FLATNAV_BUILD_BENCHMARKS OFF CACHE BOOL "" FORCE)
  set(FLATNAV_HEADER_CHECK OFF CACHE BOOL "" FORCE)
  set(FLATNAV_BUILD_ROS OFF CACHE BOOL "" FORCE)  # this folder is the ROS part: not again from the top
  set(FLATNAV_BUILD_CLI OFF CACHE BOOL "" FORCE)  # the nodes need the libraries only
  set(FLATNAV_BUILD_PYTHON OFF CACHE BOOL "" FORCE)
  add_subdirectory(${FLATNAV_REPO_DIR} ${CMAKE_CURRENT_BINARY_DIR}/flatnav)
  find_package(PkgConfig REQUIRED)
  pkg_check_modules(FLATNAV_ROS REQUIRED IMPORTED_TARGET roscpp nav_msgs geometry_msgs std_msgs rosgraph_msgs
                    tf2_ros actionlib move_base_msgs diagnostic_msgs sensor_msgs trajectory_msgs)
endif()
if(CATKIN_DEVEL_PREFIX)
  find_package(catkin REQUIRED)
  catkin_package()
  set(FLATNAV_NODE_DIR ${CATKIN_DEVEL_PREFIX}/${CATKIN_PACKAGE_BIN_DESTINATION})
  set(FLATNAV_NODE_INSTALL_DIR ${CATKIN_PACKAGE_BIN_DESTINATION})
  set(FLATNAV_SHARE_INSTALL_DIR ${CATKIN_PACKAGE_SHARE_DESTINATION})
else()
  set(FLATNAV_NODE_DIR ${CMAKE_CURRENT_BINARY_DIR})
  set(FLATNAV_NODE_INSTALL_DIR lib/flatnav)
  set(FLATNAV_SHARE_INSTALL_DIR share/flatnav)
endif()

add_library(flatnav_ros_bridge STATIC src/bridge.cpp src/laser.cpp)
target_include_directories(flatnav_ros_bridge PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(flatnav_ros_bridge PRIVATE flatnav::nav flatnav::sim flatnav::io)

foreach(node planner sim map)
  add_executable(flatnav_${node}_node src/${node}_node.cpp)
  set_target_properties(flatnav_${node}_node PROPERTIES CXX_STANDARD 17 RUNTIME_OUTPUT_DIRECTORY ${FLATNAV_NODE_DIR})
  # ROS's headers are not -Wpedantic clean; they are system headers here.
  target_link_libraries(flatnav_${node}_node PRIVATE flatnav_ros_bridge PkgConfig::FLATNAV_ROS)
endforeach()
# Its lock is nav's priority-inheriting mutex (a header of C++17; linking nav would make the node C++20,
# which ROS 1's headers are not).
target_include_directories(flatnav_planner_node PRIVATE ${FLATNAV_REPO_DIR}/nav/include)

# The package folder of the plain build: package.xml, the launch files and the maps beside the nodes.
if(NOT CATKIN_DEVEL_PREFIX)
  configure_file(package.xml ${CMAKE_CURRENT_BINARY_DIR}/package.xml COPYONLY)
  foreach(launch sim robot)
    configure_file(launch/${launch}.launch ${CMAKE_CURRENT_BINARY_DIR}/launch/${launch}.launch COPYONLY)
  endforeach()
  configure_file(rviz/flatnav.rviz ${CMAKE_CURRENT_BINARY_DIR}/rviz/flatnav.rviz COPYONLY)
  file(CREATE_LINK ${FLATNAV_REPO_DIR}/config/maps ${CMAKE_CURRENT_BINARY_DIR}/maps SYMBOLIC)
endif()

# The install space: the nodes in lib/flatnav, the launch files, RViz configuration and maps in
# share/flatnav (the top level installs config/, the maps among it, there too).
install(TARGETS flatnav_planner_node flatnav_sim_node flatnav_map_node RUNTIME DESTINATION ${FLATNAV_NODE_INSTALL_DIR})
install(FILES launch/sim.launch launch/robot.launch DESTINATION ${FLATNAV_SHARE_INSTALL_DIR}/launch)
install(FILES rviz/flatnav.rviz DESTINATION ${FLATNAV_SHARE_INSTALL_DIR}/rviz)
if(NOT CATKIN_DEVEL_PREFIX)
  install(FILES package.xml DESTINATION ${FLATNAV_SHARE_INSTALL_DIR})  # catkin_package installs its own
  # roslaunch finds lib/flatnav's nodes in the prefixes of CMAKE_PREFIX_PATH that hold a .catkin
  # marker (and in /usr): an empty one, as catkin's own install space has.
  file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/catkin_marker "")
  install(FILES ${CMAKE_CURRENT_BINARY_DIR}/catkin_marker DESTINATION . RENAME .catkin)
endif()

if(CATKIN_DEVEL_PREFIX)
  return()  # the tests below run on the plain build (scripts/ros-test.sh)
endif()
# The end-to-end tests on a private master (label `ros`; scripts/ros-test.sh runs it).
add_test(NAME RosNodesEndToEnd
         COMMAND /usr/bin/python3 ${FLATNAV_REPO_DIR}/tests/ros/test_ros_nodes.py ${CMAKE_CURRENT_BINARY_DIR}
                 ${FLATNAV_REPO_DIR}/config/maps/depot.yaml)
set_tests_properties(RosNodesEndToEnd PROPERTIES LABELS ros TIMEOUT 120)

# The nodes as a real robot runs them: the wall clock, the move_base action, health.
add_test(NAME RosRealRobot
         COMMAND /usr/bin/python3 ${FLATNAV_REPO_DIR}/tests/ros/test_ros_real_robot.py ${CMAKE_CURRENT_BINARY_DIR}
                 ${FLATNAV_REPO_DIR}/config/maps/depot.yaml)
set_tests_properties(RosRealRobot PROPERTIES LABELS ros TIMEOUT 150)

# The package in a catkin workspace, built and installed there, its launch file started (label
# `catkin`: it builds flatnav's libraries again, about 4 minutes).
add_test(NAME RosCatkinWorkspace COMMAND bash ${FLATNAV_REPO_DIR}/tests/ros/test_catkin_workspace.sh ${FLATNAV_REPO_DIR})
set_tests_properties(RosCatkinWorkspace PROPERTIES LABELS catkin TIMEOUT 900)

# `flatnav run --bag` read back by rosbag (info and the Python API).
add_test(NAME RosTripBagReadsBack
         COMMAND /usr/bin/python3 ${FLATNAV_REPO_DIR}/tests/ros/test_trip_bag.py $<TARGET_FILE:flatnav>
                 ${FLATNAV_REPO_DIR}/config/maps/depot.yaml)
set_tests_properties(RosTripBagReadsBack PROPERTIES LABELS ros TIMEOUT 60)
