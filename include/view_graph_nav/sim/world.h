// The Box2D world: static walls and obstacles, and the robot as a dynamic disc driven like a
// differential-drive vehicle. Box2D works in scaled units (kBox2dUnitsPerMetre) because its
// collision slop (5 mm at scale 1) is too coarse for a 55 mm robot; the scale never leaves this
// class. The robot collides with walls and obstacles and never passes through them.
#pragma once

#include <memory>
#include <string>

#include "view_graph_nav/core/geometry.h"
#include "view_graph_nav/motion/diff_drive.h"
#include "view_graph_nav/sim/arena.h"

class b2World;
class b2Body;

namespace vgn {

struct WheelTravel {
  double left_m = 0.0;
  double right_m = 0.0;
};

class ArenaWorld {
 public:
  static constexpr double kBox2dUnitsPerMetre = 10.0;

  // Throws InvalidArgument when step_s is not positive or the geometry is invalid.
  ArenaWorld(const Arena& arena, const DiffDriveGeometry& geometry, double step_s = 0.01);
  ~ArenaWorld();
  ArenaWorld(const ArenaWorld&) = delete;
  ArenaWorld& operator=(const ArenaWorld&) = delete;

  // Commanded body twist; saturated by the wheel speed limit (curvature kept) and approached with
  // the wheel acceleration limit. Throws InvalidArgument on a non-finite value (command unchanged).
  void setCommand(double v_m_per_s, double omega_rad_per_s);
  // One fixed physics step of step_s seconds.
  void step();

  Pose2 pose() const;
  double time_s() const { return time_s_; }
  double step_s() const { return step_s_; }
  // Current wheel speeds after acceleration limiting.
  WheelSpeeds wheelSpeeds() const { return wheels_; }
  // The true travel of each wheel during the last step, from the body's actual motion (so a robot
  // pushing against a wall does not move and its wheels report no travel; sliding sideways along a
  // wall is invisible to the wheels, as on a real robot).
  WheelTravel lastWheelTravel() const { return last_travel_; }
  // Whether the robot touched a wall or an obstacle during the last step.
  bool inContact() const;

  // Teleports the robot (velocities zeroed). Returns false, with the reason in *why, when the
  // robot's disc would overlap a wall or an obstacle; the robot then stays where it was.
  bool setPose(const Pose2& pose, std::string* why);

  const Arena& arena() const { return arena_; }
  const DiffDriveGeometry& geometry() const { return geometry_; }

 private:
  Arena arena_;
  DiffDriveGeometry geometry_;
  double step_s_;
  double time_s_ = 0.0;
  WheelSpeeds target_;
  WheelSpeeds wheels_;
  WheelTravel last_travel_;
  bool in_contact_ = false;
  long steps_ = 0;  // time_s_ = steps_ · step_s_, without accumulated rounding
  std::unique_ptr<b2World> world_;
  b2Body* robot_ = nullptr;
};

}  // namespace vgn
