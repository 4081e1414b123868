// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <string>

#include <Eigen/Geometry>

namespace mbfuse::internal {

/// A .cao header line that includes a sub-model, as ViSP 3.5 reads it:
/// `load("part.cao", t=[x;y;z], tu=[a;b;c])`, the placement optional and in either order, the
/// translation in the model's units, the rotation a theta-u vector in radians unless a value ends
/// in `deg` (or `rad`). The sub-model's points p are placed at R(tu) p + t.
struct CaoLoad {
  std::string path;  ///< As written: relative to the including file's folder unless absolute.
  Eigen::Isometry3d placement = Eigen::Isometry3d::Identity();
};

/// Throws std::invalid_argument saying what is wrong with the line.
CaoLoad ParseCaoLoad(const std::string& line);

}  // namespace mbfuse::internal
