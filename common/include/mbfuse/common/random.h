// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <cmath>
#include <cstdint>

namespace mbfuse {

/// SplitMix64 mixing of a 64-bit value: a good integer hash, used for procedural textures.
inline uint64_t MixBits(uint64_t z) {
  z += 0x9E3779B97F4A7C15ull;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

/// A small deterministic generator (SplitMix64) with its own uniform and Gaussian draws, so a seed
/// gives the same sequence with every standard library (std::normal_distribution does not).
class SplitMix64 {
 public:
  explicit SplitMix64(uint64_t seed) : state_(seed) {}
  uint64_t Next() {
    state_ += 0x9E3779B97F4A7C15ull;
    return MixBits(state_ - 0x9E3779B97F4A7C15ull);
  }
  /// Uniform in [0, 1).
  double Uniform() { return static_cast<double>(Next() >> 11) * 0x1.0p-53; }
  /// Approximately standard normal, cheaply: the sum of four 16-bit uniforms (Irwin-Hall), scaled
  /// to unit variance. Tails end at +-3.5 sigma; good enough for image noise, which needs millions
  /// of draws per frame.
  double FastGaussian() {
    const uint64_t bits = Next();
    const double sum = static_cast<double>((bits & 0xFFFF) + ((bits >> 16) & 0xFFFF) +
                                           ((bits >> 32) & 0xFFFF) + (bits >> 48)) /
                       65536.0;
    return (sum - 2.0) * 1.7320508075688772;  // Var of the sum of 4 U(0,1) is 1/3.
  }
  /// Standard normal (Box-Muller; one of the pair is kept for the next call).
  double Gaussian() {
    if (has_spare_) {
      has_spare_ = false;
      return spare_;
    }
    const double u1 = 1.0 - Uniform();  // (0, 1], so the log is finite.
    const double u2 = Uniform();
    const double r = std::sqrt(-2.0 * std::log(u1));
    spare_ = r * std::sin(2.0 * M_PI * u2);
    has_spare_ = true;
    return r * std::cos(2.0 * M_PI * u2);
  }

 private:
  uint64_t state_;
  double spare_ = 0.0;
  bool has_spare_ = false;
};

}  // namespace mbfuse
