cmake_minimum_required(VERSION 3.16)
project(view_graph_nav LANGUAGES CXX)

if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo)
endif()
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
# Warnings apply to the project's own targets only (ROS headers are included as system headers).
set(VGN_WARNINGS -Wall -Wextra -Wpedantic)

set(VGN_CATKIN_COMPONENTS
  roscpp std_msgs std_srvs geometry_msgs nav_msgs sensor_msgs visualization_msgs rosgraph_msgs tf2 tf2_ros
  actionlib actionlib_msgs)
find_package(catkin REQUIRED COMPONENTS ${VGN_CATKIN_COMPONENTS} message_generation)
find_package(Eigen3 REQUIRED)
find_package(box2d REQUIRED)
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs)
find_package(yaml-cpp REQUIRED)
find_package(CLI11 REQUIRED)
find_package(Ceres REQUIRED)

add_message_files(FILES
  HeadingMeasurement.msg IrReadings.msg PoseRelation.msg Snapshot.msg TripletMeasurement.msg ViewGraph.msg
  ViewGraphEdge.msg ViewGraphNode.msg WheelEncoders.msg)
add_service_files(FILES
  AddNode.srv AddRelation.srv GetGraph.srv GraphFile.srv Localize.srv MarkEdge.srv Optimize.srv Recalibrate.srv
  SetPose.srv)
add_action_files(FILES Explore.action Home.action Move.action Navigate.action)
generate_messages(DEPENDENCIES std_msgs geometry_msgs actionlib_msgs)

# One library per layer (DESIGN.md, "Layers"), each linked only to the layers before it; Box2D, Ceres and
# OpenCV are linked where they are used, PRIVATE unless a public header needs them.
set(VGN_LAYER_LIBRARIES
  view_graph_nav_core view_graph_nav_robot view_graph_nav_vision view_graph_nav_motion view_graph_nav_graph
  view_graph_nav_exploration view_graph_nav_sim view_graph_nav_experiments)
set(VGN_NODES
  arena_sim panorama_renderer odometry spiral_demo graph_mapper homing reconstruction_driver explorer
  exploration_client)
set(VGN_NODE_LIBRARIES)
foreach(node ${VGN_NODES})
  list(APPEND VGN_NODE_LIBRARIES view_graph_nav_${node}_node)
endforeach()

catkin_package(
  INCLUDE_DIRS include
  LIBRARIES ${VGN_LAYER_LIBRARIES} view_graph_nav_ros ${VGN_NODE_LIBRARIES}
  CATKIN_DEPENDS message_runtime ${VGN_CATKIN_COMPONENTS}
  # What the public headers need; Box2D (sim) and Ceres (graph) are private to the shared libraries.
  DEPENDS EIGEN3 OpenCV YAML_CPP)

# vgn_add_layer(NAME SOURCES… [DEPENDS layer…] [PUBLIC_LIBS …] [PRIVATE_LIBS …])
function(vgn_add_layer name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPENDS;PUBLIC_LIBS;PRIVATE_LIBS" ${ARGN})
  add_library(view_graph_nav_${name} ${ARG_SOURCES})
  target_compile_options(view_graph_nav_${name} PRIVATE ${VGN_WARNINGS})
  foreach(dep ${ARG_DEPENDS})
    target_link_libraries(view_graph_nav_${name} PUBLIC view_graph_nav_${dep})
  endforeach()
  target_link_libraries(view_graph_nav_${name} PUBLIC ${ARG_PUBLIC_LIBS} PRIVATE ${ARG_PRIVATE_LIBS})
endfunction()

# ---------------------------------------------------------------------------------------------------
# The ROS-free core: no ROS include anywhere.
vgn_add_layer(core
  SOURCES
    src/core/atomic_file.cpp src/core/geometry.cpp src/core/number_format.cpp src/core/physical_limits.cpp
    src/core/validation.cpp
    src/core/yaml_params.cpp
  PUBLIC_LIBS yaml-cpp)
target_include_directories(view_graph_nav_core PUBLIC include)
target_include_directories(view_graph_nav_core SYSTEM PUBLIC ${EIGEN3_INCLUDE_DIR})
vgn_add_layer(robot
  SOURCES src/robot/robot_description.cpp
  DEPENDS core)
vgn_add_layer(vision
  SOURCES
    src/vision/snapshot_ops.cpp src/vision/warping.cpp src/vision/warping_kernels_avx2.cpp
    src/vision/warping_kernels_portable.cpp src/vision/warping_tables.cpp
  DEPENDS core)
vgn_add_layer(motion
  SOURCES
    src/motion/combined_homing.cpp src/motion/diff_drive.cpp src/motion/motion_model.cpp
    src/motion/obstacle_avoidance.cpp src/motion/path_integrator.cpp src/motion/polar_move.cpp
    src/motion/encoder_stamps.cpp src/motion/wheel_odometry.cpp
  DEPENDS core robot vision)
vgn_add_layer(graph
  SOURCES
    src/graph/embedding.cpp src/graph/embedding_costs.cpp src/graph/embedding_init.cpp src/graph/graph_mapper.cpp src/graph/mapper_options.cpp
    src/graph/mapper_journal.cpp src/graph/measurements.cpp src/graph/pose_graph.cpp src/graph/pose_graph_io.cpp
    src/graph/relaxation.cpp src/graph/relaxation_loop.cpp src/graph/relaxation_window.cpp src/graph/solve_outcome.cpp
    src/graph/synthetic_graph.cpp src/graph/view_graph.cpp src/graph/view_graph_io.cpp src/graph/view_graph_io_fast.cpp
  DEPENDS core vision
  PRIVATE_LIBS Ceres::ceres)
vgn_add_layer(exploration
  SOURCES
    src/exploration/exploration_options.cpp src/exploration/exploration_planner.cpp src/exploration/heading_fusion.cpp
    src/exploration/exploration_route_following.cpp src/exploration/exploration_legs.cpp src/exploration/exploration_moves.cpp src/exploration/exploration_frontier.cpp src/exploration/open_angle.cpp
    src/exploration/route_follower.cpp src/exploration/route_planner.cpp
  DEPENDS core robot vision motion graph)
vgn_add_layer(sim
  SOURCES
    src/sim/arena.cpp src/sim/arena_generator.cpp src/sim/arena_io.cpp src/sim/consumer_pacing.cpp
    src/sim/panorama_renderer.cpp
    src/sim/ray_caster.cpp src/sim/robot.cpp src/sim/simulation.cpp src/sim/world.cpp
  DEPENDS core robot vision motion
  PRIVATE_LIBS box2d::box2d)
vgn_add_layer(experiments
  SOURCES
    src/experiments/catchment.cpp src/experiments/exploration_results.cpp src/experiments/exploration_run.cpp
    src/experiments/figures.cpp src/experiments/homing_trial.cpp src/experiments/in_process_rig.cpp
    src/experiments/metrics.cpp src/experiments/spiral.cpp src/experiments/spiral_run.cpp
    src/experiments/reconstruction_results.cpp src/experiments/route_results.cpp src/experiments/route_run.cpp
    src/experiments/trajectory_io.cpp
    src/experiments/trajectory_reconstruction.cpp
  DEPENDS core robot vision motion graph exploration sim
  PUBLIC_LIBS opencv_core
  PRIVATE_LIBS ${OpenCV_LIBS})
# Public headers of experiments/ use cv::Mat.
target_include_directories(view_graph_nav_experiments SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})

# ---------------------------------------------------------------------------------------------------
# ROS layer: conversions and parameter loading, then one library per node (its class and its ROS-free
# options parser), linked to the layers that node needs only: the nodes that run on a real robot
# (odometry, homing, graph_mapper, explorer) link no simulator code.
add_library(view_graph_nav_ros src/ros/conversions.cpp src/ros/param_loader.cpp)
target_include_directories(view_graph_nav_ros SYSTEM PUBLIC ${catkin_INCLUDE_DIRS})
target_link_libraries(view_graph_nav_ros PUBLIC view_graph_nav_graph ${catkin_LIBRARIES})
target_compile_options(view_graph_nav_ros PRIVATE ${VGN_WARNINGS})
add_dependencies(view_graph_nav_ros ${PROJECT_NAME}_generate_messages_cpp ${catkin_EXPORTED_TARGETS})

set(VGN_NODE_LAYER_arena_sim sim)
set(VGN_NODE_LAYER_panorama_renderer sim)
set(VGN_NODE_LAYER_odometry motion)
set(VGN_NODE_LAYER_homing motion)
set(VGN_NODE_LAYER_graph_mapper graph)
set(VGN_NODE_LAYER_spiral_demo experiments)
set(VGN_NODE_LAYER_reconstruction_driver experiments)
set(VGN_NODE_LAYER_explorer exploration)
set(VGN_NODE_LAYER_exploration_client experiments)
foreach(node ${VGN_NODES})
  add_library(view_graph_nav_${node}_node src/ros/${node}_node.cpp src/ros/${node}_options.cpp)
  target_link_libraries(view_graph_nav_${node}_node
    PUBLIC view_graph_nav_ros view_graph_nav_${VGN_NODE_LAYER_${node}})
  target_compile_options(view_graph_nav_${node}_node PRIVATE ${VGN_WARNINGS})
  add_executable(${node} src/nodes/${node}_node.cpp)
  target_link_libraries(${node} view_graph_nav_${node}_node)
  target_compile_options(${node} PRIVATE ${VGN_WARNINGS})
endforeach()
# The explorer talks to graph_mapper through the planner's MapperClient interface.
target_sources(view_graph_nav_explorer_node PRIVATE src/ros/ros_mapper_client.cpp src/ros/explorer_navigate.cpp)

add_executable(vgn src/tools/vgn.cpp)
target_link_libraries(vgn view_graph_nav_experiments CLI11::CLI11)
target_compile_options(vgn PRIVATE ${VGN_WARNINGS})
# vgn's default --config is the share folder beside it (<prefix>/share/view_graph_nav/config); in the
# devel space that folder is a link to the source's config/.
file(MAKE_DIRECTORY ${CATKIN_DEVEL_PREFIX}/${CATKIN_PACKAGE_SHARE_DESTINATION})
file(CREATE_LINK ${PROJECT_SOURCE_DIR}/config ${CATKIN_DEVEL_PREFIX}/${CATKIN_PACKAGE_SHARE_DESTINATION}/config
  SYMBOLIC)

catkin_install_python(PROGRAMS scripts/static_frame.py DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
install(TARGETS ${VGN_LAYER_LIBRARIES} view_graph_nav_ros ${VGN_NODE_LIBRARIES} ${VGN_NODES} vgn
  ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
install(DIRECTORY include/${PROJECT_NAME}/ DESTINATION ${CATKIN_PACKAGE_INCLUDE_DESTINATION})
install(DIRECTORY launch config DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})

# ---------------------------------------------------------------------------------------------------
# Tests: unit tests (gtest, no roscore) and integration tests (rostest).
if(CATKIN_ENABLE_TESTING)
  find_package(rostest REQUIRED)
  # Unit tests, each linked to the layer it tests (or the simulator, for closed-loop tests); the
  # layer test reads the source tree.
  set(VGN_UNIT_TESTS_core atomic_file geometry layers number_format yaml_reader)
  set(VGN_UNIT_TESTS_vision snapshot_ops)
  set(VGN_UNIT_TESTS_motion combined_homing diff_drive motion_model path_integrator wheel_odometry)
  set(VGN_UNIT_TESTS_graph
    embedding embedding_costs graph_mapper input_fuzz mapper_journal measurements pose_graph pose_graph_two_hop relaxation
    synthetic_graph
    view_graph view_graph_io)
  set(VGN_UNIT_TESTS_sim
    arena arena_generator obstacle_avoidance panorama_renderer panorama_renderer_paths polar_move ray_caster robot_sensors
    simulation warping world)
  set(VGN_UNIT_TESTS_exploration exploration_planner heading_fusion open_angle route_follower route_planner)
  set(VGN_UNIT_TESTS_experiments
    catchment exploration_run figures homing_trial metrics spiral trajectory_io trajectory_reconstruction)
  set(VGN_UNIT_TESTS_ros configuration_files conversions)
  foreach(layer core vision motion graph exploration sim experiments ros)
    foreach(name ${VGN_UNIT_TESTS_${layer}})
      catkin_add_gtest(test_${name} test/unit/test_${name}.cpp)
      if(layer STREQUAL "ros")
        target_link_libraries(test_${name} ${VGN_NODE_LIBRARIES} view_graph_nav_sim gtest_main)
      else()
        target_link_libraries(test_${name} view_graph_nav_${layer} gtest_main)
      endif()
      target_compile_definitions(test_${name} PRIVATE VGN_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
      target_compile_options(test_${name} PRIVATE ${VGN_WARNINGS})
    endforeach()
  endforeach()
  # These read back the PNG figures they write.
  target_link_libraries(test_catchment ${OpenCV_LIBS})
  target_link_libraries(test_figures ${OpenCV_LIBS})

  add_rostest_gtest(test_sim_integration test/integration/sim.test test/integration/sim_checker.cpp)
  target_link_libraries(test_sim_integration view_graph_nav_ros ${catkin_LIBRARIES})
  target_compile_options(test_sim_integration PRIVATE ${VGN_WARNINGS})
  add_dependencies(test_sim_integration ${VGN_NODES})
  add_rostest(test/integration/malformed_arena.test DEPENDENCIES arena_sim)
  add_rostest(test/integration/mapper.test DEPENDENCIES graph_mapper)
  add_rostest(test/integration/mapper_fuzz.test DEPENDENCIES graph_mapper)
  add_rostest(test/integration/homing.test DEPENDENCIES arena_sim panorama_renderer odometry homing)
  add_rostest(test/integration/reconstruction.test
    DEPENDENCIES arena_sim panorama_renderer odometry homing graph_mapper reconstruction_driver)
  add_rostest(test/integration/exploration.test
    DEPENDENCIES arena_sim panorama_renderer odometry homing graph_mapper explorer)
  add_rostest(test/integration/navigate.test
    DEPENDENCIES arena_sim panorama_renderer odometry homing graph_mapper explorer vgn)
endif()

# ---------------------------------------------------------------------------------------------------
# Benchmarks (Google Benchmark), built by `make bench`, not part of the test suite.
option(VGN_BUILD_BENCHMARKS "Build the benchmarks under bench/" OFF)
if(VGN_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  foreach(name exploration graph renderer simulation warping)
    add_executable(bench_${name} bench/bench_${name}.cpp)
    target_link_libraries(bench_${name} view_graph_nav_experiments benchmark::benchmark)
    target_compile_definitions(bench_${name} PRIVATE VGN_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
    target_compile_options(bench_${name} PRIVATE ${VGN_WARNINGS})
  endforeach()
endif()
