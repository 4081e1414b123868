// SPDX-License-Identifier: BSD-3-Clause
#include "mbfuse/sim/texture.h"

#include <algorithm>
#include <cmath>

#include <Eigen/Geometry>

#include "mbfuse/common/random.h"

namespace mbfuse {
namespace {

// Value noise in [0, 1]: hashed values on the integer lattice, smoothly interpolated.
float LatticeValue(int64_t i, int64_t j, uint64_t seed) {
  const uint64_t h = MixBits(seed ^ (static_cast<uint64_t>(i) * 0x8CB92BA72F3D8DD7ull) ^
                             (static_cast<uint64_t>(j) * 0xD6E8FEB86659FD93ull));
  return static_cast<float>(h >> 40) * (1.0f / 16777216.0f);
}

float ValueNoise(double a, double b, uint64_t seed) {
  const double fa = std::floor(a);
  const double fb = std::floor(b);
  const auto i = static_cast<int64_t>(fa);
  const auto j = static_cast<int64_t>(fb);
  auto smooth = [](double t) { return static_cast<float>(t * t * (3.0 - 2.0 * t)); };
  const float sa = smooth(a - fa);
  const float sb = smooth(b - fb);
  const float v00 = LatticeValue(i, j, seed);
  const float v10 = LatticeValue(i + 1, j, seed);
  const float v01 = LatticeValue(i, j + 1, seed);
  const float v11 = LatticeValue(i + 1, j + 1, seed);
  return (v00 + sa * (v10 - v00)) + sb * ((v01 + sa * (v11 - v01)) - (v00 + sa * (v10 - v00)));
}

struct Look {
  Eigen::Vector3f color;
  float contrast;         // Amplitude of the fractal noise.
  float blob_amount;      // How much the blobs darken.
  double base_frequency;  // Cycles per metre of the coarsest octave.
  int octaves;
};

Look LookOf(Material material) {
  switch (material) {
    case Material::kWall:
      return {{0.86f, 0.82f, 0.74f}, 0.4f, 0.2f, 2.0, 7};
    case Material::kFloor:
      return {{0.58f, 0.47f, 0.36f}, 0.5f, 0.25f, 2.0, 7};
    case Material::kCeiling:
      return {{0.92f, 0.92f, 0.90f}, 0.5f, 0.3f, 1.0, 6};
    case Material::kDoorLeaf:
      return {{0.50f, 0.31f, 0.17f}, 0.8f, 0.4f, 3.0, 6};
    case Material::kDoorFrame:
      return {{0.30f, 0.31f, 0.36f}, 0.3f, 0.0f, 4.0, 4};
    case Material::kSill:
      return {{0.16f, 0.16f, 0.16f}, 0.2f, 0.0f, 4.0, 3};
    case Material::kPlainWall:
      return {{0.80f, 0.80f, 0.78f}, 0.03f, 0.0f, 0.5, 2};
    case Material::kPlainFloor:
      return {{0.50f, 0.50f, 0.50f}, 0.03f, 0.0f, 0.5, 2};
    case Material::kPlainCeiling:
      return {{0.90f, 0.90f, 0.90f}, 0.03f, 0.0f, 0.5, 2};
    case Material::kClutter:
      return {{0.35f, 0.45f, 0.55f}, 0.6f, 0.3f, 3.0, 6};
    case Material::kPerson:  // Clothes: darker than the walls, patterned.
      return {{0.30f, 0.24f, 0.34f}, 0.7f, 0.35f, 4.0, 6};
  }
  return {{0.5f, 0.5f, 0.5f}, 0.0f, 0.0f, 1.0, 1};
}

float SmoothStep(float edge0, float edge1, float x) {
  const float t = std::clamp((x - edge0) / (edge1 - edge0), 0.0f, 1.0f);
  return t * t * (3.0f - 2.0f * t);
}

}  // namespace

Eigen::Vector3f SurfaceTexture::Albedo(Material material,
                                       const Eigen::Vector3d& p,
                                       const Eigen::Vector3d& n,
                                       double footprint_m) const {
  // Surface coordinates: drop the normal's dominant axis (every surface here is axis-aligned).
  int axis = 0;
  n.cwiseAbs().maxCoeff(&axis);
  const double a = p[(axis + 1) % 3];
  const double b = p[(axis + 2) % 3];
  // Each plane gets its own pattern: seed from the material, the axis and the plane's offset.
  const auto offset = static_cast<int64_t>(std::llround(p[axis] * 100.0));
  const uint64_t surface_seed =
      MixBits(seed_ ^ MixBits(static_cast<uint64_t>(material) * 131 + static_cast<uint64_t>(axis)) ^
              static_cast<uint64_t>(offset));
  const Look look = LookOf(material);

  // Fractal noise; an octave fades out as its wavelength approaches two pixel footprints.
  const double nyquist = 0.5 / std::max(footprint_m, 1e-6);
  float sum = 0.0f;
  float weight_sum = 0.0f;
  double frequency = look.base_frequency;
  float amplitude = 1.0f;
  for (int k = 0; k < look.octaves; ++k, frequency *= 2.0, amplitude *= 0.7f) {
    const float fade = static_cast<float>(std::clamp((nyquist - frequency) / frequency, 0.0, 1.0));
    weight_sum += amplitude;
    if (fade <= 0.0f) {
      sum += amplitude * 0.5f;  // Converges to the mean instead of aliasing.
      continue;
    }
    const float value = ValueNoise(a * frequency, b * frequency, surface_seed + k);
    sum += amplitude * (0.5f + fade * (value - 0.5f));
  }
  const float fractal = sum / weight_sum;  // Around 0.5.
  float shade = 1.0f + 2.0f * look.contrast * (fractal - 0.5f);

  if (look.blob_amount > 0.0f) {
    // Blobs: a thresholded noise field at ~8 cm scale, edge width anti-aliased to the footprint.
    constexpr double kBlobFrequency = 12.0;
    const float field =
        0.65f * ValueNoise(a * kBlobFrequency, b * kBlobFrequency, surface_seed ^ 0xB10B) +
        0.35f *
            ValueNoise(a * 2.3 * kBlobFrequency, b * 2.3 * kBlobFrequency, surface_seed ^ 0xB10C);
    const float width = std::max(0.02f, static_cast<float>(footprint_m * kBlobFrequency));
    shade *= 1.0f - look.blob_amount * SmoothStep(0.66f - width, 0.66f + width, field);
  }
  return (look.color * std::clamp(shade, 0.05f, 1.3f)).cwiseMin(1.0f);
}

float Shade(const Eigen::Vector3d& n_M) {
  static const Eigen::Vector3d kLight = Eigen::Vector3d(0.35, 0.55, 0.76).normalized();
  return static_cast<float>(0.35 + 0.65 * std::abs(n_M.dot(kLight)));
}

}  // namespace mbfuse
