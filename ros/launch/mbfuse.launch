<?xml version="1.0"?>
<!-- mbfuse_node (docs/ros.md). Every parameter the node reads is here, with its default.
     Images input:       roslaunch mbfuse.launch model:=/path/building.cao
     Measurements input: roslaunch mbfuse.launch input:=measurements odom0:=/wheel/odom pose0:=/visp/pose
-->
<launch>
  <arg name="input" default="images"/>            <!-- images | measurements -->
  <arg name="model" default=""/>                  <!-- images: the building's .cao (or .wrl) -->
  <arg name="config" default=""/>                 <!-- a pipeline.yaml (config/pipeline.yaml's keys); any
                                                      other option as a param "section/key" (docs/ros.md) -->
  <arg name="camera" default="camera"/>           <!-- openni2_launch's namespace -->
  <arg name="odom0" default="odom0"/>             <!-- measurements: nav_msgs/Odometry topic -->
  <arg name="pose0" default="pose0"/>             <!-- measurements: PoseWithCovarianceStamped topic -->
  <arg name="imu0" default=""/>                   <!-- measurements: sensor_msgs/Imu topic; empty: no IMU -->
  <arg name="imu0_calibration" default=""/>       <!-- with imu0: Kalibr's imu.yaml (noise, T_cam_imu, timeshift) -->

  <node pkg="mbfuse" type="mbfuse_node" name="mbfuse_node" output="screen">
    <param name="input" value="$(arg input)"/>
    <param name="config" value="$(arg config)"/>
    <!-- Fusion: mode and window_size, when set, override the config file's (defaults: smoothing, 90 states).
    <param name="mode" value="smoothing"/>           model | odometry | reset | reset_gated | ekf | smoothing | batch
    <param name="window_size" value="90"/>           states in the smoother's window -->
    <!-- robot_localization's names. -->
    <param name="map_frame" value="map"/>
    <param name="odom_frame" value="odom"/>       <!-- map->odom is published once someone publishes odom->base_link -->
    <param name="base_link_frame" value="base_link"/>
    <param name="publish_tf" value="true"/>
    <param name="transform_time_offset" value="0.0"/>  <!-- s added to the published TF's stamp -->
    <param name="transform_timeout" value="0.0"/>      <!-- s to wait for odom->base_link -->
    <param name="smooth_lagged_data" value="true"/>    <!-- false: poses older than the latest odometry are dropped -->
    <!-- history_length (s): how far back lagged poses are fused; unset: the window's 90 states.
    <param name="history_length" value="3.0"/> -->
    <!-- pose0_rejection_threshold: Mahalanobis distance; unset: the config's chi-squared gate (0.999).
    <param name="pose0_rejection_threshold" value="4.0"/> -->
    <param name="odom0" value="$(arg odom0)"/>
    <param name="odom0_differential" value="true"/>    <!-- only true: odometry is relative motion -->
    <param name="pose0" value="$(arg pose0)"/>
    <param name="imu0" value="$(arg imu0)"/>
    <param name="imu0_calibration" value="$(arg imu0_calibration)"/>
    <param name="imu0_frame" value=""/>                <!-- the only frame_id taken from imu0; empty: any -->
    <!-- The camera: its frame (images' frame_id; pose0 in this frame is visp_tracker's map-in-camera pose)
         and its pose in base_link [x y z qx qy qz qw]. -->
    <param name="camera_frame" value="$(arg camera)_rgb_optical_frame"/>
    <rosparam param="base_link_to_camera">[0, 0, 0, 0, 0, 0, 1]</rosparam>
    <!-- Images input. -->
    <param name="model" value="$(arg model)"/>
    <param name="init" value="points"/>            <!-- points (init_file + clicks_file) | pose (initial_pose) -->
    <!-- init_file, clicks_file: default door.init and door.2d.txt beside the model.
    <param name="init_file" value=""/> <param name="clicks_file" value=""/>
    <rosparam param="initial_pose">[0, 0, 0, 0, 0, 0, 1]</rosparam> -->
    <param name="queue_size" value="2"/>           <!-- frames waiting; beyond, the oldest is dropped and counted -->
    <param name="diagnostics_period" value="1.0"/> <!-- seconds between two /diagnostics messages -->
    <remap from="rgb/image_rect_color" to="$(arg camera)/rgb/image_rect_color"/>
    <remap from="depth_registered/image_raw" to="$(arg camera)/depth_registered/image_raw"/>
    <remap from="rgb/camera_info" to="$(arg camera)/rgb/camera_info"/>
  </node>
</launch>
