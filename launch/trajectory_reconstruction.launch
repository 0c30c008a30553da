<?xml version="1.0"?>
<!-- The trajectory-reconstruction experiment of section 5.1 (Figs 6-7) through the nodes: sim, renderer,
     odometry, homing and graph_mapper in the 140 x 120 cm arena, and reconstruction_driver, which drives
     the spiral with the move action, feeds the mapper, writes the result folder and ends the launch. -->
<launch>
  <arg name="arena" default="$(find view_graph_nav)/config/arenas/toyhouses_140x120.yaml"/>
  <arg name="seed" default="1"/>
  <arg name="rate" default="10.0" doc="real-time factor"/>
  <arg name="rviz" default="false"/>
  <arg name="output_dir" default="$(env PWD)/results/trajectory_reconstruction"/>
  <arg name="required" default="true" doc="end the launch when the driver is done"/>

  <include file="$(find view_graph_nav)/launch/navigation.launch">
    <arg name="arena" value="$(arg arena)"/>
    <arg name="seed" value="$(arg seed)"/>
    <arg name="rate" value="$(arg rate)"/>
    <arg name="rviz" value="$(arg rviz)"/>
    <arg name="mapper" value="true"/>
  </include>

  <node pkg="view_graph_nav" type="reconstruction_driver" name="reconstruction_driver" output="screen"
        required="$(arg required)">
    <rosparam file="$(find view_graph_nav)/config/reconstruction_driver.yaml" command="load"/>
    <rosparam file="$(find view_graph_nav)/config/odometry.yaml" command="load" ns="motion_model"/>
    <param name="arena_file" value="$(arg arena)"/>
    <param name="robot_file" value="$(find view_graph_nav)/config/robot.yaml"/>
    <param name="output_dir" value="$(arg output_dir)"/>
    <param name="seed" value="$(arg seed)"/>
  </node>
</launch>
