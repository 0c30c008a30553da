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
add_action_files(FILES Explore.action Home.action Move.action)
generate_messages(DEPENDENCIES std_msgs geometry_msgs actionlib_msgs)

catkin_package(
  INCLUDE_DIRS include
  LIBRARIES view_graph_nav_core view_graph_nav_ros
  CATKIN_DEPENDS message_runtime ${VGN_CATKIN_COMPONENTS}
  DEPENDS EIGEN3 OpenCV)

# ---------------------------------------------------------------------------------------------------
# Core library: everything the paper computes, no ROS include anywhere.
add_library(view_graph_nav_core
  src/core/atomic_file.cpp
  src/core/geometry.cpp
  src/core/validation.cpp
  src/core/yaml_params.cpp
  src/sim/arena.cpp
  src/sim/ray_caster.cpp
  src/sim/robot.cpp
  src/sim/robot_description.cpp
  src/sim/simulation.cpp
  src/sim/world.cpp
  src/vision/panorama_renderer.cpp
  src/vision/snapshot_ops.cpp
  src/vision/warping.cpp
  src/motion/combined_homing.cpp
  src/motion/diff_drive.cpp
  src/motion/motion_model.cpp
  src/motion/obstacle_avoidance.cpp
  src/motion/path_integrator.cpp
  src/motion/polar_move.cpp
  src/motion/wheel_odometry.cpp
  src/graph/embedding.cpp
  src/graph/embedding_costs.cpp
  src/graph/graph_mapper.cpp
  src/graph/pose_graph.cpp
  src/graph/relaxation.cpp
  src/graph/synthetic_graph.cpp
  src/graph/view_graph.cpp
  src/graph/view_graph_io.cpp
  src/exploration/exploration_options.cpp
  src/exploration/exploration_planner.cpp
  src/exploration/open_angle.cpp
  src/experiments/catchment.cpp
  src/experiments/exploration_results.cpp
  src/experiments/exploration_run.cpp
  src/experiments/figures.cpp
  src/experiments/homing_trial.cpp
  src/experiments/metrics.cpp
  src/experiments/spiral.cpp
  src/experiments/spiral_run.cpp
  src/experiments/trajectory_io.cpp
  src/experiments/trajectory_reconstruction.cpp
  # The nodes' option parsers read YAML only (no ROS include), so vgn and the unit tests share them.
  src/ros/node_options.cpp)
target_include_directories(view_graph_nav_core PUBLIC include)
target_include_directories(view_graph_nav_core SYSTEM PUBLIC ${EIGEN3_INCLUDE_DIR} ${OpenCV_INCLUDE_DIRS})
target_link_libraries(view_graph_nav_core PUBLIC box2d::box2d yaml-cpp ${OpenCV_LIBS} Ceres::ceres)
target_compile_options(view_graph_nav_core PRIVATE ${VGN_WARNINGS})

# ---------------------------------------------------------------------------------------------------
# ROS layer: one class per node, conversions and parameter loading.
add_library(view_graph_nav_ros
  src/ros/arena_sim_node.cpp
  src/ros/conversions.cpp
  src/ros/exploration_client_node.cpp
  src/ros/explorer_node.cpp
  src/ros/graph_mapper_node.cpp
  src/ros/homing_node.cpp
  src/ros/odometry_node.cpp
  src/ros/panorama_renderer_node.cpp
  src/ros/param_loader.cpp
  src/ros/reconstruction_driver_node.cpp
  src/ros/ros_mapper_client.cpp
  src/ros/spiral_demo_node.cpp)
target_include_directories(view_graph_nav_ros SYSTEM PUBLIC ${catkin_INCLUDE_DIRS})
target_link_libraries(view_graph_nav_ros PUBLIC view_graph_nav_core ${catkin_LIBRARIES})
target_compile_options(view_graph_nav_ros PRIVATE ${VGN_WARNINGS})
add_dependencies(view_graph_nav_ros ${PROJECT_NAME}_generate_messages_cpp ${catkin_EXPORTED_TARGETS})

set(VGN_NODES
  arena_sim panorama_renderer odometry spiral_demo graph_mapper homing reconstruction_driver explorer
  exploration_client)
foreach(node ${VGN_NODES})
  add_executable(${node} src/nodes/${node}_node.cpp)
  target_link_libraries(${node} view_graph_nav_ros)
  target_compile_options(${node} PRIVATE ${VGN_WARNINGS})
endforeach()

add_executable(vgn src/tools/vgn.cpp)
target_link_libraries(vgn view_graph_nav_core CLI11::CLI11)
# Default config folder for subcommands that read the shipped node configs (overridable with --config).
target_compile_definitions(vgn PRIVATE VGN_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_compile_options(vgn PRIVATE ${VGN_WARNINGS})

catkin_install_python(PROGRAMS scripts/static_frame.py DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
install(TARGETS view_graph_nav_core view_graph_nav_ros ${VGN_NODES} vgn
  ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
install(DIRECTORY include/${PROJECT_NAME}/ DESTINATION ${CATKIN_PACKAGE_INCLUDE_DESTINATION})
install(DIRECTORY launch config DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})

# ---------------------------------------------------------------------------------------------------
# Tests: unit tests (gtest, no roscore) and integration tests (rostest).
if(CATKIN_ENABLE_TESTING)
  find_package(rostest REQUIRED)
  set(VGN_UNIT_TESTS
    atomic_file
    catchment
    combined_homing
    configuration_files
    diff_drive
    embedding
    embedding_costs
    exploration_planner
    exploration_run
    open_angle
    figures
    geometry
    graph_mapper
    homing_trial
    metrics
    motion_model
    obstacle_avoidance
    panorama_renderer
    path_integrator
    polar_move
    pose_graph
    ray_caster
    relaxation
    robot_sensors
    simulation
    snapshot_ops
    spiral
    synthetic_graph
    arena
    trajectory_io
    trajectory_reconstruction
    view_graph
    view_graph_io
    warping
    wheel_odometry
    world)
  foreach(name ${VGN_UNIT_TESTS})
    catkin_add_gtest(test_${name} test/unit/test_${name}.cpp)
    target_link_libraries(test_${name} view_graph_nav_core gtest_main)
    target_compile_definitions(test_${name} PRIVATE VGN_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
    target_compile_options(test_${name} PRIVATE ${VGN_WARNINGS})
  endforeach()
  target_link_libraries(test_configuration_files view_graph_nav_ros)

  add_rostest_gtest(test_sim_integration test/integration/sim.test test/integration/sim_checker.cpp)
  target_link_libraries(test_sim_integration view_graph_nav_ros ${catkin_LIBRARIES})
  target_compile_options(test_sim_integration PRIVATE ${VGN_WARNINGS})
  add_dependencies(test_sim_integration ${VGN_NODES})
  add_rostest(test/integration/malformed_arena.test DEPENDENCIES arena_sim)
  add_rostest(test/integration/mapper.test DEPENDENCIES graph_mapper)
  add_rostest(test/integration/homing.test DEPENDENCIES arena_sim panorama_renderer odometry homing)
  add_rostest(test/integration/reconstruction.test
    DEPENDENCIES arena_sim panorama_renderer odometry homing graph_mapper reconstruction_driver)
  add_rostest(test/integration/exploration.test
    DEPENDENCIES arena_sim panorama_renderer odometry homing graph_mapper explorer)
endif()

# ---------------------------------------------------------------------------------------------------
# Benchmarks (Google Benchmark), built by `make bench`, not part of the test suite.
option(VGN_BUILD_BENCHMARKS "Build the benchmarks under bench/" OFF)
if(VGN_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  foreach(name graph renderer simulation warping)
    add_executable(bench_${name} bench/bench_${name}.cpp)
    target_link_libraries(bench_${name} view_graph_nav_core benchmark::benchmark)
    target_compile_definitions(bench_${name} PRIVATE VGN_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
    target_compile_options(bench_${name} PRIVATE ${VGN_WARNINGS})
  endforeach()
endif()
