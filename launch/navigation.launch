<?xml version="1.0"?>
<!-- The simulated robot with the navigation nodes: homing (the only cmd_vel publisher, actions
     `home` and `move`) and, optionally, graph_mapper (which then owns map → odom). -->
<launch>
  <arg name="arena" default="$(find view_graph_nav)/config/arenas/cluttered_300x300.yaml"/>
  <arg name="robot" default="$(find view_graph_nav)/config/robot.yaml"/>
  <arg name="seed" default="1"/>
  <arg name="rate" default="1.0"/>
  <arg name="rviz" default="false"/>
  <arg name="rviz_config" default="$(find view_graph_nav)/config/rviz/sim.rviz"/>
  <arg name="mapper" default="true" doc="start graph_mapper (it publishes map → odom)"/>
  <arg name="graph_file" default="" doc="view-graph file graph_mapper loads at start-up (empty: none)"/>
  <arg name="journal" default="$(optenv ROS_HOME /tmp)/view_graph_nav/$(anon graph_mapper).journal"
       doc="graph_mapper's crash-safe journal: one file per launch, replayed when it is respawned"/>

  <include file="$(find view_graph_nav)/launch/sim.launch">
    <arg name="arena" value="$(arg arena)"/>
    <arg name="robot" value="$(arg robot)"/>
    <arg name="seed" value="$(arg seed)"/>
    <arg name="rate" value="$(arg rate)"/>
    <arg name="rviz" value="$(arg rviz)"/>
    <arg name="rviz_config" value="$(arg rviz_config)"/>
    <arg name="map_to_odom" value="$(eval not arg('mapper'))"/>
  </include>

  <node pkg="view_graph_nav" type="homing" name="homing" output="screen">
    <rosparam file="$(find view_graph_nav)/config/homing.yaml" command="load"/>
    <rosparam file="$(find view_graph_nav)/config/odometry.yaml" command="load" ns="motion_model"/>
    <param name="robot_file" value="$(arg robot)"/>
    <param name="seed" value="$(eval int(arg('seed')) + 2)"/>
  </node>

  <!-- respawn: after a crash the mapper comes back with its graph from the journal; its clients wait. -->
  <node if="$(arg mapper)" pkg="view_graph_nav" type="graph_mapper" name="graph_mapper" output="screen"
        respawn="true" respawn_delay="1">
    <rosparam file="$(find view_graph_nav)/config/graph_mapper.yaml" command="load"/>
    <param name="graph_file" value="$(arg graph_file)"/>
    <param name="journal" value="$(arg journal)"/>
  </node>
</launch>
