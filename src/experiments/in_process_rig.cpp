#include "view_graph_nav/experiments/in_process_rig.h"

namespace vgn {

namespace {

SimulationOptions seeded(SimulationOptions options, Random* rng) {
  options.seed = rng->childSeed();
  return options;
}

}  // namespace

InProcessRig::InProcessRig(const Arena& arena, const RobotDescription& robot, const ExplorationRunOptions& run_options,
                           Random* rng)
    : options(run_options),
      ir_sensor_count(robot.ir.sensors.size()),
      sim_options(seeded(run_options.simulation, rng)),
      sim(arena, robot, sim_options),
      renderer(arena, robot.camera),
      image_noise(rng->childSeed()),
      odometry(robot.drive, run_options.odometry),
      method(makeSnapshotHoming(run_options.method, robot.camera.pixels, run_options.warping)),
      homing(robot.ir.sensors, method, run_options.homing, rng->childSeed()),
      move(IrSectors(robot.ir.sensors, run_options.homing.avoidance.front_half_width_rad,
                     run_options.homing.avoidance.rear_half_width_rad),
           run_options.homing.move),
      mapper(run_options.mapper) {}

}  // namespace vgn
