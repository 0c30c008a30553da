// The arena generator: deterministic per seed, arenas that respect the options and parse back, and
// inconsistent options or impossible placements refused with a message.
#include "view_graph_nav/sim/arena.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "view_graph_nav/core/errors.h"
#include "view_graph_nav/core/geometry.h"

namespace vgn {
namespace {

#define EXPECT_CONTAINS(haystack, needle) \
  EXPECT_NE(std::string(haystack).find(needle), std::string::npos) << "message: " << (haystack)

TEST(ArenaGenerator, SameSeedSameArenaOtherSeedOtherArena) {
  const ArenaGeneratorOptions options;
  const Arena a = generateArena(options, 42);
  const Arena b = generateArena(options, 42);
  EXPECT_EQ(a, b);
  EXPECT_EQ(arenaToYaml(a), arenaToYaml(b));
  const Arena c = generateArena(options, 43);
  EXPECT_NE(a, c);
  EXPECT_EQ(parseArena(arenaToYaml(a), "generated"), a);
}

TEST(ArenaGenerator, ArenasRespectTheOptions) {
  ArenaGeneratorOptions options;
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    const Arena a = generateArena(options, seed);
    EXPECT_NO_THROW(validateArena(a, "generated"));
    const int n = static_cast<int>(a.obstacles.size());
    EXPECT_GE(n, options.min_obstacles);
    EXPECT_LE(n, options.max_obstacles);
    int patterned = 0;
    for (int i = 0; i < n; ++i) {
      const Obstacle& o = a.obstacles[i];
      patterned += o.surface.patterned();
      EXPECT_GE(o.height_m, options.min_height_m);
      EXPECT_LE(o.height_m, options.max_height_m);
      const std::vector<double> values = o.surface.patterned() ? o.surface.stripes
                                                               : std::vector<double>{o.surface.reflectance};
      for (double r : values) {
        EXPECT_GE(r, options.min_reflectance);
        EXPECT_LE(r, options.max_reflectance);
      }
      switch (o.shape) {
        case ObstacleShape::kCircle:
          EXPECT_GE(2 * o.radius_m, options.min_size_m);
          EXPECT_LE(2 * o.radius_m, options.max_size_m);
          break;
        case ObstacleShape::kBox:
          for (int k = 0; k < 2; ++k) {
            EXPECT_GE(o.size_m[k], options.min_size_m);
            EXPECT_LE(o.size_m[k], options.max_size_m);
          }
          break;
        case ObstacleShape::kPolygon: {
          EXPECT_GE(o.vertices_m.size(), 5u);
          EXPECT_LE(o.vertices_m.size(), 8u);
          double diameter = 0.0;
          for (const auto& p : o.vertices_m) {
            for (const auto& q : o.vertices_m) diameter = std::max(diameter, (p - q).norm());
          }
          EXPECT_GE(diameter, options.min_size_m);
          EXPECT_LE(diameter, options.max_size_m);
          break;
        }
      }
      // Clearance to the walls.
      const double hw = 0.5 * a.width_m - options.min_clearance_m + 1e-12;
      const double hh = 0.5 * a.height_m - options.min_clearance_m + 1e-12;
      std::vector<Eigen::Vector2d> outline = o.vertices_m;
      if (o.shape == ObstacleShape::kCircle) {
        for (int k = 0; k < 64; ++k) {
          const double angle = k * kTwoPi / 64;
          outline.push_back(o.center_m + o.radius_m * Eigen::Vector2d(std::cos(angle), std::sin(angle)));
        }
      }
      for (const auto& p : outline) {
        EXPECT_LE(std::abs(p.x()), hw);
        EXPECT_LE(std::abs(p.y()), hh);
        // Clearance to every other obstacle, checked at outline points (a necessary condition).
        for (int j = 0; j < n; ++j) {
          if (j == i) continue;
          EXPECT_FALSE(a.obstacles[j].overlapsDisc(p, options.min_clearance_m - 1e-9))
              << "seed " << seed << ", obstacles " << i << " and " << j;
        }
      }
    }
    EXPECT_EQ(patterned, static_cast<int>(std::lround(options.patterned_fraction * n)));
    EXPECT_TRUE(a.discIsFree(options.start.position(), options.start_free_radius_m));
  }
}

TEST(ArenaGenerator, OffCentreStartAndSmallArena) {
  ArenaGeneratorOptions options;
  options.width_m = 1.4;
  options.height_m = 1.2;
  options.min_obstacles = options.max_obstacles = 8;
  options.max_size_m = 0.12;
  options.start = {0.3, -0.2, 1.0};
  options.start_free_radius_m = 0.15;
  const Arena a = generateArena(options, 7);
  EXPECT_EQ(a.obstacles.size(), 8u);
  EXPECT_TRUE(a.discIsFree({0.3, -0.2}, 0.15));
  EXPECT_DOUBLE_EQ(a.start.theta, 1.0);
}

TEST(ArenaGenerator, RefusesInconsistentOptionsAndImpossiblePlacements) {
  ArenaGeneratorOptions bad;
  bad.min_size_m = 0.4;  // > max_size_m
  EXPECT_THROW(generateArena(bad, 1), InvalidArgument);
  bad = ArenaGeneratorOptions();
  bad.min_obstacles = 30;  // > max_obstacles
  EXPECT_THROW(generateArena(bad, 1), InvalidArgument);
  bad = ArenaGeneratorOptions();
  bad.max_reflectance = 1.2;
  EXPECT_THROW(generateArena(bad, 1), InvalidArgument);
  bad = ArenaGeneratorOptions();
  bad.start.x = 1.4;  // the free disc reaches through the wall
  EXPECT_THROW(generateArena(bad, 1), InvalidArgument);
  bad = ArenaGeneratorOptions();
  bad.width_m = 0.3;  // the largest obstacle with its clearance does not fit
  EXPECT_THROW(generateArena(bad, 1), InvalidArgument);
  bad = ArenaGeneratorOptions();
  bad.width_m = bad.height_m = 1.0;
  bad.min_obstacles = bad.max_obstacles = 200;
  try {
    generateArena(bad, 1);
    FAIL() << "placed 200 obstacles in 1 m²";
  } catch (const InvalidArgument& e) {
    EXPECT_CONTAINS(e.what(), "could not place obstacle");
  }
  // Zero obstacles is allowed.
  bad.min_obstacles = bad.max_obstacles = 0;
  EXPECT_TRUE(generateArena(bad, 1).obstacles.empty());
}

}  // namespace
}  // namespace vgn
