<?xml version="1.0"?>
<!-- The main job of `make demo`: the robot drives the spiral of Fig. 6 (right) in the default arena,
     recording snapshots; spiral_demo writes the result folder and ends the launch. -->
<launch>
  <arg name="arena" default="$(find view_graph_nav)/config/arenas/cluttered_300x300.yaml"/>
  <arg name="seed" default="1"/>
  <arg name="rate" default="10.0" doc="real-time factor (the demo runs 10 times faster than real time)"/>
  <arg name="rviz" default="false"/>
  <arg name="output_dir" default="$(env PWD)/results/demo"/>

  <include file="$(find view_graph_nav)/launch/sim.launch">
    <arg name="arena" value="$(arg arena)"/>
    <arg name="seed" value="$(arg seed)"/>
    <arg name="rate" value="$(arg rate)"/>
    <arg name="rviz" value="$(arg rviz)"/>
  </include>

  <node pkg="view_graph_nav" type="spiral_demo" name="spiral_demo" output="screen" required="true">
    <rosparam file="$(find view_graph_nav)/config/spiral_demo.yaml" command="load"/>
    <param name="arena_file" value="$(arg arena)"/>
    <param name="output_dir" value="$(arg output_dir)"/>
  </node>
</launch>
