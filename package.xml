<?xml version="1.0"?>
<package format="3">
  <name>view_graph_nav</name>
  <version>0.1.0</version>
  <description>
    View-graph navigation with a 72-pixel panoramic camera, IR proximity sensors and noisy odometry:
    a Box2D arena simulator, a panoramic snapshot renderer, odometry, scene-based homing, and the metric
    embedding of view graphs of Hübner &amp; Mallot (2007), "Metric embedding of view-graphs".
  </description>
  <maintainer email="maintainers@users.noreply.viewgraphnav.example">view_graph_nav maintainers</maintainer>
  <license>BSD-3-Clause</license>

  <buildtool_depend>catkin</buildtool_depend>

  <depend>roscpp</depend>
  <depend>std_msgs</depend>
  <depend>std_srvs</depend>
  <depend>geometry_msgs</depend>
  <depend>nav_msgs</depend>
  <depend>sensor_msgs</depend>
  <depend>visualization_msgs</depend>
  <depend>rosgraph_msgs</depend>
  <depend>tf2</depend>
  <depend>tf2_ros</depend>
  <depend>actionlib</depend>
  <depend>actionlib_msgs</depend>
  <depend>eigen</depend>
  <depend>box2d</depend>
  <depend>libopencv-dev</depend>
  <depend>yaml-cpp</depend>
  <depend>libceres-dev</depend>
  <depend>suitesparse</depend>

  <build_depend>message_generation</build_depend>
  <build_depend>libcli11-dev</build_depend>
  <exec_depend>message_runtime</exec_depend>
  <exec_depend>rospy</exec_depend>
  <exec_depend>roslaunch</exec_depend>
  <exec_depend>rviz</exec_depend>

  <test_depend>rostest</test_depend>
  <test_depend>rosunit</test_depend>
  <test_depend>gtest</test_depend>
  <test_depend>google-mock</test_depend>
  <test_depend>benchmark</test_depend>
</package>
