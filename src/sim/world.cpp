// The Box2D world of the simulated arena (DESIGN.md "sim/"; robot parameters: notes §7).
#include "view_graph_nav/sim/world.h"

#include <box2d/box2d.h>

#include <algorithm>
#include <cmath>
#include <sstream>
#include <vector>

#include "view_graph_nav/core/errors.h"

namespace vgn {
namespace {

constexpr double kScale = ArenaWorld::kBox2dUnitsPerMetre;
// Thickness of the wall boxes outside the arena; far more than anything can travel in a step.
constexpr double kWallThickness_m = 0.5;
// Box2D lets touching shapes overlap by up to b2_linearSlop and only sees a contact once the shapes
// overlap, so a disc may sink by up to one step of travel before it is stopped. The robot's
// collision disc is therefore enlarged by this margin (b2_polygonRadius, 1 mm at our scale), which
// keeps the true disc out of walls and polygons and within a fraction of a millimetre of circles.
constexpr double kCollisionMargin_m = b2_polygonRadius / kScale;
constexpr int kVelocityIterations = 8;
constexpr int kPositionIterations = 3;

b2Vec2 toB2(const Eigen::Vector2d& p_m) {
  return b2Vec2(static_cast<float>(p_m.x() * kScale), static_cast<float>(p_m.y() * kScale));
}

// sin(x) / x, continuous at 0.
double sinc(double x) {
  if (std::abs(x) < 1e-6) return 1.0 - x * x / 6.0;
  return std::sin(x) / x;
}

bool isFinitePose(const Pose2& p) {
  return std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.theta);
}

// Twice the signed area of a polygon (positive when counter-clockwise).
double twiceSignedArea(const std::vector<Eigen::Vector2d>& v) {
  double a = 0.0;
  for (std::size_t i = 0; i < v.size(); ++i) {
    const Eigen::Vector2d& p = v[i];
    const Eigen::Vector2d& q = v[(i + 1) % v.size()];
    a += p.x() * q.y() - q.x() * p.y();
  }
  return a;
}

void addObstacle(b2Body* ground, const Obstacle& o, std::size_t index) {
  b2FixtureDef fixture;
  fixture.friction = 0.0f;
  fixture.restitution = 0.0f;
  const std::string where = "ArenaWorld: obstacles[" + std::to_string(index) + "]";
  switch (o.shape) {
    case ObstacleShape::kCircle: {
      if (!(o.radius_m > 0.0) || !std::isfinite(o.radius_m) || !o.center_m.allFinite()) {
        throw InvalidArgument(where + ": expected a circle with a positive finite radius");
      }
      b2CircleShape circle;
      circle.m_p = toB2(o.center_m);
      circle.m_radius = static_cast<float>(o.radius_m * kScale);
      fixture.shape = &circle;
      ground->CreateFixture(&fixture);
      return;
    }
    case ObstacleShape::kBox: {
      if (!(o.size_m.x() > 0.0) || !(o.size_m.y() > 0.0) || !o.size_m.allFinite() ||
          !o.center_m.allFinite() || !std::isfinite(o.yaw_rad)) {
        throw InvalidArgument(where + ": expected a box with a positive finite size");
      }
      b2PolygonShape box;
      box.SetAsBox(static_cast<float>(0.5 * o.size_m.x() * kScale),
                   static_cast<float>(0.5 * o.size_m.y() * kScale), toB2(o.center_m),
                   static_cast<float>(o.yaw_rad));
      fixture.shape = &box;
      ground->CreateFixture(&fixture);
      return;
    }
    case ObstacleShape::kPolygon: {
      const std::size_t n = o.vertices_m.size();
      if (n < 3 || n > static_cast<std::size_t>(b2_maxPolygonVertices)) {
        throw InvalidArgument(where + ": expected 3 to " + std::to_string(b2_maxPolygonVertices) +
                              " vertices, got " + std::to_string(n));
      }
      std::vector<b2Vec2> points;
      for (const Eigen::Vector2d& v : o.vertices_m) {
        if (!v.allFinite()) throw InvalidArgument(where + ": vertices_m: expected finite coordinates");
        points.push_back(toB2(v));
      }
      // Box2D welds vertices closer than half a slop and silently replaces degenerate hulls by a
      // unit box, so refuse slivers here.
      const double min_area_m2 = 1e-8;  // 0.1 mm x 0.1 mm
      if (std::abs(0.5 * twiceSignedArea(o.vertices_m)) < min_area_m2) {
        throw InvalidArgument(where + ": expected a polygon with a non-zero area");
      }
      b2PolygonShape polygon;
      polygon.Set(points.data(), static_cast<int32>(points.size()));
      if (polygon.m_count < 3) {
        throw InvalidArgument(where + ": polygon is degenerate after welding vertices");
      }
      fixture.shape = &polygon;
      ground->CreateFixture(&fixture);
      return;
    }
  }
  throw InvalidArgument(where + ": unknown obstacle shape");
}

void addWalls(b2Body* ground, const Arena& arena) {
  const double hw = 0.5 * arena.width_m;
  const double hh = 0.5 * arena.height_m;
  const double t = kWallThickness_m;
  struct WallBox {
    double cx, cy, half_x, half_y;
  };
  // The boxes' inner faces lie on the arena boundary; the corners are covered twice.
  const WallBox boxes[4] = {
      {hw + 0.5 * t, 0.0, 0.5 * t, hh + t},   // east
      {-hw - 0.5 * t, 0.0, 0.5 * t, hh + t},  // west
      {0.0, hh + 0.5 * t, hw + t, 0.5 * t},   // north
      {0.0, -hh - 0.5 * t, hw + t, 0.5 * t},  // south
  };
  for (const WallBox& b : boxes) {
    b2PolygonShape shape;
    shape.SetAsBox(static_cast<float>(b.half_x * kScale), static_cast<float>(b.half_y * kScale),
                   toB2(Eigen::Vector2d(b.cx, b.cy)), 0.0f);
    b2FixtureDef fixture;
    fixture.shape = &shape;
    fixture.friction = 0.0f;
    fixture.restitution = 0.0f;
    ground->CreateFixture(&fixture);
  }
}

std::string describePose(const Pose2& p) {
  std::ostringstream s;
  s << "(" << p.x << ", " << p.y << ", " << p.theta << ")";
  return s.str();
}

}  // namespace

ArenaWorld::ArenaWorld(const Arena& arena, const DiffDriveGeometry& geometry, double step_s)
    : arena_(arena), geometry_(geometry), step_s_(step_s) {
  geometry_.validate();
  if (!(step_s > 0.0) || !std::isfinite(step_s)) {
    throw InvalidArgument("ArenaWorld: step_s: expected a positive finite number, got " +
                          std::to_string(step_s));
  }
  // Box2D clamps a body's motion per step (b2_maxTranslation, b2_maxRotation); refuse steps so long
  // that the robot at top speed would hit those clamps.
  const double max_travel_m = geometry_.max_wheel_speed_m_per_s * step_s;
  const double max_turn_rad = 2.0 * geometry_.max_wheel_speed_m_per_s / geometry_.wheel_base_m * step_s;
  if (max_travel_m * kScale >= 0.5 * b2_maxTranslation || max_turn_rad >= 0.5 * b2_maxRotation) {
    throw InvalidArgument("ArenaWorld: step_s: " + std::to_string(step_s) +
                          " s is too long for Box2D at the robot's top speed");
  }
  if (!(arena.width_m > 0.0) || !(arena.height_m > 0.0) || !std::isfinite(arena.width_m) ||
      !std::isfinite(arena.height_m)) {
    throw InvalidArgument("ArenaWorld: arena size: expected positive finite width and height");
  }
  if (!isFinitePose(arena.start) || !arena.discIsFree(arena.start.position(), geometry_.body_radius_m)) {
    throw InvalidArgument("ArenaWorld: arena start pose " + describePose(arena.start) +
                          ": the robot's disc overlaps a wall or an obstacle");
  }

  world_ = std::make_unique<b2World>(b2Vec2(0.0f, 0.0f));
  world_->SetAllowSleeping(false);
  world_->SetContinuousPhysics(true);

  b2BodyDef ground_def;
  ground_def.type = b2_staticBody;
  b2Body* ground = world_->CreateBody(&ground_def);
  addWalls(ground, arena_);
  for (std::size_t i = 0; i < arena_.obstacles.size(); ++i) addObstacle(ground, arena_.obstacles[i], i);

  b2BodyDef robot_def;
  robot_def.type = b2_dynamicBody;
  robot_def.position = toB2(arena_.start.position());
  robot_def.angle = static_cast<float>(wrapAngle(arena_.start.theta));
  robot_def.bullet = true;  // continuous collision (static bodies are continuous anyway)
  robot_def.allowSleep = false;
  robot_ = world_->CreateBody(&robot_def);
  b2CircleShape disc;
  disc.m_radius = static_cast<float>((geometry_.body_radius_m + kCollisionMargin_m) * kScale);
  b2FixtureDef robot_fixture;
  robot_fixture.shape = &disc;
  robot_fixture.density = 1.0f;
  robot_fixture.friction = 0.0f;  // contacts push the disc, they do not turn it
  robot_fixture.restitution = 0.0f;
  robot_->CreateFixture(&robot_fixture);
}

ArenaWorld::~ArenaWorld() = default;

void ArenaWorld::setCommand(double v_m_per_s, double omega_rad_per_s) {
  if (!std::isfinite(v_m_per_s) || !std::isfinite(omega_rad_per_s)) {
    std::ostringstream s;
    s << "ArenaWorld::setCommand: expected a finite twist, got v=" << v_m_per_s
      << " omega=" << omega_rad_per_s;
    throw InvalidArgument(s.str());
  }
  target_ = wheelSpeedsFromTwist(v_m_per_s, omega_rad_per_s, geometry_);
}

void ArenaWorld::step() {
  // Wheel acceleration limit; both wheels are slowed together so the path's curvature is kept.
  const double dl = target_.left_m_per_s - wheels_.left_m_per_s;
  const double dr = target_.right_m_per_s - wheels_.right_m_per_s;
  const double max_change = geometry_.max_wheel_accel_m_per_s2 * step_s_;
  const double largest = std::max(std::abs(dl), std::abs(dr));
  const double k = largest > max_change ? max_change / largest : 1.0;
  wheels_.left_m_per_s += k * dl;
  wheels_.right_m_per_s += k * dr;
  if (k == 1.0) wheels_ = target_;

  // Body twist of the wheel speeds (notes §7: ds = (l + r)/2, dtheta = (r - l)/b).
  const BodyIncrement twist =
      bodyIncrementFromWheels(wheels_.left_m_per_s, wheels_.right_m_per_s, geometry_.wheel_base_m);
  const double v = twist.ds_m;
  const double omega = twist.dtheta_rad;

  // Box2D moves the body in a straight line at constant velocity while it turns. Aiming that line
  // along the chord of the arc (heading + dtheta/2, length ds·sinc(dtheta/2)) makes the free motion
  // the exact circular arc of integrateArc; there is no velocity across the chord (non-holonomic).
  const b2Vec2 p0 = robot_->GetPosition();
  const double theta0 = robot_->GetAngle();
  const double half_turn = 0.5 * omega * step_s_;
  const double chord_speed = v * sinc(half_turn);
  const double chord_dir = theta0 + half_turn;
  robot_->SetLinearVelocity(b2Vec2(static_cast<float>(chord_speed * std::cos(chord_dir) * kScale),
                                   static_cast<float>(chord_speed * std::sin(chord_dir) * kScale)));
  robot_->SetAngularVelocity(static_cast<float>(omega));
  world_->Step(static_cast<float>(step_s_), kVelocityIterations, kPositionIterations);
  ++steps_;
  time_s_ = static_cast<double>(steps_) * step_s_;

  // Contact during the step: Box2D's manifolds were computed at the start of the step; evaluate
  // them again at the end so that a contact made during this step counts too.
  in_contact_ = false;
  for (b2ContactEdge* edge = robot_->GetContactList(); edge != nullptr; edge = edge->next) {
    b2Contact* c = edge->contact;
    if (c->IsTouching()) {
      in_contact_ = true;
      break;
    }
    b2Manifold manifold;
    c->Evaluate(&manifold, c->GetFixtureA()->GetBody()->GetTransform(),
                c->GetFixtureB()->GetBody()->GetTransform());
    if (manifold.pointCount > 0) {
      in_contact_ = true;
      break;
    }
  }

  // The wheels' true travel from the body's actual motion: the turn, and the arc length whose chord
  // is the displacement's component along the chord direction (the sideways part is sliding).
  const b2Vec2 p1 = robot_->GetPosition();
  const double theta1 = robot_->GetAngle();
  const double dtheta = theta1 - theta0;
  const double dx = (static_cast<double>(p1.x) - p0.x) / kScale;
  const double dy = (static_cast<double>(p1.y) - p0.y) / kScale;
  const double dir = theta0 + 0.5 * dtheta;
  const double chord = dx * std::cos(dir) + dy * std::sin(dir);
  BodyIncrement actual;
  actual.ds_m = chord / sinc(0.5 * dtheta);
  actual.dtheta_rad = dtheta;
  wheelsFromBodyIncrement(actual, geometry_.wheel_base_m, &last_travel_.left_m, &last_travel_.right_m);

  // Keep Box2D's float angle small so it does not lose precision over long runs.
  if (std::abs(theta1) > kTwoPi) {
    robot_->SetTransform(p1, static_cast<float>(wrapAngle(theta1)));
  }
}

Pose2 ArenaWorld::pose() const {
  const b2Vec2 p = robot_->GetPosition();
  return Pose2{p.x / kScale, p.y / kScale, wrapAngle(robot_->GetAngle())};
}

bool ArenaWorld::inContact() const { return in_contact_; }

bool ArenaWorld::setPose(const Pose2& pose, std::string* why) {
  if (!isFinitePose(pose)) {
    if (why != nullptr) *why = "ArenaWorld::setPose: pose " + describePose(pose) + " is not finite";
    return false;
  }
  if (!arena_.discIsFree(pose.position(), geometry_.body_radius_m)) {
    if (why != nullptr) {
      *why = "ArenaWorld::setPose: the robot's disc at " + describePose(pose) +
             " overlaps a wall or an obstacle";
    }
    return false;
  }
  robot_->SetTransform(toB2(pose.position()), static_cast<float>(wrapAngle(pose.theta)));
  robot_->SetLinearVelocity(b2Vec2(0.0f, 0.0f));
  robot_->SetAngularVelocity(0.0f);
  // A teleported robot stands still until it is commanded again.
  wheels_ = WheelSpeeds{};
  target_ = WheelSpeeds{};
  last_travel_ = WheelTravel{};
  in_contact_ = false;
  if (why != nullptr) why->clear();
  return true;
}

}  // namespace vgn
