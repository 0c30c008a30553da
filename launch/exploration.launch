<?xml version="1.0"?>
<!-- Autonomous exploration (section 4, Figs 8-10a) through the nodes: sim, renderer, odometry, homing
     and graph_mapper (navigation.launch), the explorer behind its `explore` action, and
     exploration_client, which sends one explore goal with the budgets below, records the true and
     estimated trajectories, saves the graph and writes the result folder of `vgn explore`, then ends
     the launch. -->
<launch>
  <arg name="arena" default="$(find view_graph_nav)/config/arenas/cluttered_300x300.yaml"/>
  <arg name="seed" default="1"/>
  <arg name="rate" default="10.0" doc="real-time factor"/>
  <arg name="rviz" default="false"/>
  <arg name="max_nodes" default="0" doc="node budget of the explore goal (0 = none)"/>
  <arg name="max_time_s" default="0" doc="sim-time budget of the explore goal (0 = none)"/>
  <arg name="output_dir" default="$(env PWD)/results/exploration"/>
  <arg name="client" default="true" doc="start exploration_client (tests send their own goals)"/>
  <arg name="required" default="true" doc="end the launch when the client is done"/>

  <include file="$(find view_graph_nav)/launch/navigation.launch">
    <arg name="arena" value="$(arg arena)"/>
    <arg name="seed" value="$(arg seed)"/>
    <arg name="rate" value="$(arg rate)"/>
    <arg name="rviz" value="$(arg rviz)"/>
    <arg name="rviz_config" value="$(find view_graph_nav)/config/rviz/exploration.rviz"/>
    <arg name="mapper" value="true"/>
  </include>

  <node pkg="view_graph_nav" type="explorer" name="explorer" output="screen">
    <rosparam file="$(find view_graph_nav)/config/explorer.yaml" command="load"/>
    <param name="robot_file" value="$(find view_graph_nav)/config/robot.yaml"/>
    <rosparam file="$(find view_graph_nav)/config/odometry.yaml" command="load" ns="motion_model"/>
    <param name="seed" value="$(eval int(arg('seed')) + 3)"/>
  </node>

  <node if="$(arg client)" pkg="view_graph_nav" type="exploration_client" name="exploration_client"
        output="screen" required="$(arg required)">
    <rosparam file="$(find view_graph_nav)/config/exploration_client.yaml" command="load"/>
    <param name="arena_file" value="$(arg arena)"/>
    <param name="robot_file" value="$(find view_graph_nav)/config/robot.yaml"/>
    <param name="output_dir" value="$(arg output_dir)"/>
    <param name="max_nodes" value="$(arg max_nodes)"/>
    <param name="max_time_s" value="$(eval float(arg('max_time_s')))"/>
    <param name="seed" value="$(arg seed)"/>
  </node>
</launch>
