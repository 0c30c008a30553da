<?xml version="1.0"?>
<!-- Base launch: the simulated robot in an arena (arena_sim, panorama_renderer, odometry), on sim time.
     Demo and experiment launch files include this one. -->
<launch>
  <arg name="arena" default="$(find view_graph_nav)/config/arenas/cluttered_300x300.yaml" doc="arena YAML file"/>
  <arg name="robot" default="$(find view_graph_nav)/config/robot.yaml" doc="robot description YAML file"/>
  <arg name="seed" default="1" doc="seed of the simulation (encoder and IR noise); the renderer uses seed + 1"/>
  <arg name="rate" default="1.0" doc="real-time factor: 1 = real time, N = N times faster, 0 = as fast as possible"/>
  <arg name="rviz" default="false" doc="start rviz with rviz_config"/>
  <arg name="rviz_config" default="$(find view_graph_nav)/config/rviz/sim.rviz"/>
  <arg name="map_to_odom" default="true" doc="publish an identity map → odom while no graph_mapper runs"/>
  <arg name="required" default="true" doc="shut the launch down when arena_sim exits"/>
  <arg name="renderer" default="true" doc="start panorama_renderer"/>
  <arg name="odometry" default="true" doc="start odometry"/>

  <param name="/use_sim_time" value="true"/>

  <node pkg="view_graph_nav" type="arena_sim" name="arena_sim" output="screen" required="$(arg required)">
    <rosparam file="$(find view_graph_nav)/config/arena_sim.yaml" command="load"/>
    <param name="arena_file" value="$(arg arena)"/>
    <param name="robot_file" value="$(arg robot)"/>
    <param name="seed" value="$(arg seed)"/>
    <param name="real_time_factor" value="$(arg rate)"/>
  </node>

  <node if="$(arg renderer)" pkg="view_graph_nav" type="panorama_renderer" name="panorama_renderer" output="screen">
    <rosparam file="$(find view_graph_nav)/config/panorama_renderer.yaml" command="load"/>
    <param name="arena_file" value="$(arg arena)"/>
    <param name="robot_file" value="$(arg robot)"/>
    <param name="seed" value="$(eval int(arg('seed')) + 1)"/>
  </node>

  <node if="$(arg odometry)" pkg="view_graph_nav" type="odometry" name="odometry" output="screen">
    <rosparam file="$(find view_graph_nav)/config/odometry.yaml" command="load"/>
    <param name="robot_file" value="$(arg robot)"/>
  </node>

  <node if="$(arg map_to_odom)" pkg="view_graph_nav" type="static_frame.py" name="map_to_odom"
        args="0 0 0 map odom"/>

  <node if="$(arg rviz)" pkg="rviz" type="rviz" name="rviz" args="-d $(arg rviz_config)"/>
</launch>
