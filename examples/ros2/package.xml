<?xml version="1.0"?>
<package format="3">
  <name>omnisynth_ros2</name>
  <version>0.1.0</version>
  <description>Drive a three-omniwheel (kiwi) robot along omnisynth's exact time-optimal motions (cmd_vel)</description>
  <maintainer email="omnisynth@example.invalid">omnisynth</maintainer>
  <license>MIT OR Apache-2.0</license>
  <buildtool_depend>ament_cmake</buildtool_depend>
  <depend>rclcpp</depend>
  <depend>geometry_msgs</depend>
  <depend>nav_msgs</depend>
  <depend>tf2</depend>
  <export>
    <build_type>ament_cmake</build_type>
  </export>
</package>
