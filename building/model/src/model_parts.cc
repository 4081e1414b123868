// SPDX-License-Identifier: BSD-3-Clause
#include "mbfuse/model/model_parts.h"

#include <cmath>
#include <limits>
#include <stdexcept>

namespace mbfuse {
namespace {

// A band's end in centimetres, unbounded ends as the extremes.
long Centimetres(double z) {
  if (!std::isfinite(z))
    return z > 0 ? std::numeric_limits<long>::max() : std::numeric_limits<long>::min();
  return std::lround(z * 100.0);
}

}  // namespace

VerticalBand StoreyAround(const ModelSurface& surface, const Eigen::Vector3d& point) {
  constexpr double kSlabMarginM = 0.05;
  VerticalBand band;
  const RayHit up = surface.index().Intersect(point, Eigen::Vector3d::UnitZ());
  const RayHit down = surface.index().Intersect(point, -Eigen::Vector3d::UnitZ());
  if (up.hit)
    band.z_high = point.z() + up.distance + kSlabMarginM;
  if (down.hit)
    band.z_low = point.z() - down.distance - kSlabMarginM;
  return band;
}

ModelParts::ModelParts(const PolygonModel& model,
                       const ModelSurface& surface,
                       double radius_m,
                       double cell_m,
                       int max_parts)
    : model_(model),
      surface_(surface),
      radius_m_(radius_m),
      cell_m_(cell_m),
      max_parts_(max_parts),
      cuts_(static_cast<int>(model.faces.size()) > kMinFaces),
      whole_(std::shared_ptr<void>(), &model) {  // Not owned: the caller keeps the model.
  if (!(radius_m > 0.0) || !(cell_m > 0.0) || max_parts < 1)
    throw std::invalid_argument("ModelParts: the radius and the cell must be positive");
}

std::shared_ptr<const PolygonModel> ModelParts::Around(const Eigen::Vector3d& position) const {
  if (!cuts_)
    return whole_;
  const VerticalBand storey = StoreyAround(surface_, position);
  const long column = std::lround(std::floor(position.x() / cell_m_));
  const long row = std::lround(std::floor(position.y() / cell_m_));
  const Key key{column, row, Centimetres(storey.z_low), Centimetres(storey.z_high)};
  std::lock_guard<std::mutex> lock(mutex_);
  const auto found = parts_.find(key);
  if (found != parts_.end())
    return found->second;
  // Every face within radius_m of any position in the cell: of its centre, half a diagonal more.
  const Eigen::Vector3d center((column + 0.5) * cell_m_, (row + 0.5) * cell_m_, position.z());
  auto part = std::make_shared<const PolygonModel>(
      PartNear(model_, center, radius_m_ + cell_m_ * std::sqrt(0.5), storey));
  if (static_cast<int>(parts_.size()) >= max_parts_) {
    parts_.erase(order_.front());
    order_.pop_front();
  }
  parts_.emplace(key, part);
  order_.push_back(key);
  return part;
}

}  // namespace mbfuse
