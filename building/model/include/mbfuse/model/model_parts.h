// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <deque>
#include <map>
#include <memory>
#include <mutex>
#include <tuple>

#include <Eigen/Core>

#include "mbfuse/model/model_surface.h"
#include "mbfuse/model/polygon_model.h"

namespace mbfuse {

/// The storey a point is on: the heights between the slabs straight above and below it (one ray
/// up, one down, into the model's surface), each widened by 5 cm so that the slabs themselves are
/// in. Under an open stairwell a ray meets the next slab it reaches. No slab: unbounded that way.
VerticalBand StoreyAround(const ModelSurface& surface, const Eigen::Vector3d& point);

/// A big model's faces near camera positions, for work whose cost grows with the faces it
/// projects (edges seen from a pose). Each part holds the faces within `radius_m` of a cell of
/// `cell_m` square around the position and on its storey (StoreyAround), is cut the first time a
/// position in that cell asks for it, and is kept (at most `max_parts`, then the oldest go). A
/// model of `min_faces` faces or fewer is its own part. Safe to call from several threads.
class ModelParts {
 public:
  static constexpr int kMinFaces = 200;

  /// Both must outlive this.
  ModelParts(const PolygonModel& model,
             const ModelSurface& surface,
             double radius_m,
             double cell_m = 4.0,
             int max_parts = 256);

  /// Whether Around() cuts parts (the model has more than kMinFaces faces).
  bool cuts() const { return cuts_; }
  /// The faces near `position` (the whole model where it is small).
  std::shared_ptr<const PolygonModel> Around(const Eigen::Vector3d& position) const;

 private:
  // Cell column, cell row, storey band (centimetres).
  using Key = std::tuple<long, long, long, long>;
  const PolygonModel& model_;
  const ModelSurface& surface_;
  double radius_m_, cell_m_;
  int max_parts_;
  bool cuts_;
  std::shared_ptr<const PolygonModel> whole_;
  mutable std::mutex mutex_;
  mutable std::map<Key, std::shared_ptr<const PolygonModel>> parts_;
  mutable std::deque<Key> order_;  // In the order they were cut, to drop the oldest.
};

}  // namespace mbfuse
