<?xml version="1.0"?>
<!-- Route following on a learned view graph (section 5.2, Figs 10c and 11) through the nodes: sim,
     renderer, odometry, homing and graph_mapper (navigation.launch) with the graph file loaded at
     start-up, and the explorer behind its `navigate` action (and `explore`). Send goals with
       rostopic pub /navigate/goal view_graph_nav/NavigateActionGoal '{goal: {node_id: 12, start_node: 0}}'
     The robot starts at the arena's start pose, where `vgn explore` recorded node 0 (start_node: 0 says so;
     -1 makes the explorer re-localise first). The planned route is on /route, the current replanned one on
     /route_replanned (green in rviz). -->
<launch>
  <arg name="arena" default="$(find view_graph_nav)/config/arenas/cluttered_300x300.yaml"/>
  <arg name="graph_file" doc="graph.yaml saved by vgn explore or save_graph in the same arena"/>
  <arg name="seed" default="1"/>
  <arg name="rate" default="1.0" doc="real-time factor"/>
  <arg name="rviz" default="false"/>

  <include file="$(find view_graph_nav)/launch/navigation.launch">
    <arg name="arena" value="$(arg arena)"/>
    <arg name="seed" value="$(arg seed)"/>
    <arg name="rate" value="$(arg rate)"/>
    <arg name="rviz" value="$(arg rviz)"/>
    <arg name="rviz_config" value="$(find view_graph_nav)/config/rviz/exploration.rviz"/>
    <arg name="mapper" value="true"/>
    <arg name="graph_file" value="$(arg graph_file)"/>
  </include>

  <node pkg="view_graph_nav" type="explorer" name="explorer" output="screen">
    <rosparam file="$(find view_graph_nav)/config/explorer.yaml" command="load"/>
    <param name="robot_file" value="$(find view_graph_nav)/config/robot.yaml"/>
    <rosparam file="$(find view_graph_nav)/config/odometry.yaml" command="load" ns="motion_model"/>
    <param name="seed" value="$(eval int(arg('seed')) + 3)"/>
  </node>
</launch>
