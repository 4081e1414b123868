<?xml version="1.0"?>
<!-- Makes mbfuse a ROS package for roslaunch and rosrun: with ROS_PACKAGE_PATH=<prefix>/share
     (installed) or build/ros/package (a build tree), "roslaunch mbfuse mbfuse.launch" finds
     the launch file and the node (docs/ros.md). It is not built by catkin. -->
<package format="2">
  <name>mbfuse</name>
  <version>0.1.0</version>
  <description>Model-based RGB-D localisation: the mbfuse fuser behind ROS 1 topics and TF.</description>
  <maintainer email="mbfuse@example.org">mbfuse</maintainer>
  <license>BSD-3-Clause</license>
  <depend>roscpp</depend>
  <depend>rosbag</depend>
  <depend>tf2_ros</depend>
  <depend>message_filters</depend>
  <depend>nav_msgs</depend>
  <depend>geometry_msgs</depend>
  <depend>sensor_msgs</depend>
  <depend>diagnostic_msgs</depend>
  <depend>std_srvs</depend>
</package>
