// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <Eigen/Core>

#include "mbfuse/sim/building.h"

namespace mbfuse {

/// Procedural surface colour of the synthetic building: multi-octave value noise plus sharp-edged
/// blobs (corners for feature detectors), on every surface a different pattern (seeded by the
/// surface's plane), never a short repeating tile. Octaves finer than the pixel footprint are faded
/// out, so distant walls do not alias.
class SurfaceTexture {
 public:
  explicit SurfaceTexture(uint64_t seed = 0) : seed_(seed) {}

  /// Linear RGB albedo in [0, 1] at point p_M of an axis-aligned surface with normal n_M, for a
  /// pixel footprint of `footprint_m` metres on the surface.
  Eigen::Vector3f Albedo(Material material,
                         const Eigen::Vector3d& p_M,
                         const Eigen::Vector3d& n_M,
                         double footprint_m) const;

 private:
  uint64_t seed_;
};

/// Simple shading: albedo x (ambient + diffuse |n . l|) with one fixed light direction, so that
/// walls of different orientation (and door jambs against their wall) differ in brightness.
float Shade(const Eigen::Vector3d& n_M);

}  // namespace mbfuse
