// Seeded random numbers. Every random draw in the project goes through this class so that the same
// seed gives the same run; nothing is ever seeded from the clock.
#pragma once

#include <cstdint>
#include <random>

namespace vgn {

class Random {
 public:
  explicit Random(std::uint64_t seed) : engine_(seed) {}

  // Uniform in [lo, hi).
  double uniform(double lo, double hi) { return std::uniform_real_distribution<double>(lo, hi)(engine_); }
  // Uniform integer in [lo, hi].
  int uniformInt(int lo, int hi) { return std::uniform_int_distribution<int>(lo, hi)(engine_); }
  // Zero-mean normal with the given standard deviation (0 gives exactly 0).
  double gaussian(double stddev) {
    if (stddev <= 0.0) return 0.0;
    return std::normal_distribution<double>(0.0, stddev)(engine_);
  }
  // A seed for a child generator, so that components get independent, reproducible streams.
  std::uint64_t childSeed() { return engine_(); }

  std::mt19937_64& engine() { return engine_; }

 private:
  std::mt19937_64 engine_;
};

}  // namespace vgn
