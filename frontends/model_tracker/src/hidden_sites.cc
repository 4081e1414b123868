// SPDX-License-Identifier: BSD-3-Clause
#include "hidden_sites.h"

#include <list>

#include <visp3/mbt/vpMbGenericTracker.h>
#include <visp3/mbt/vpMbtDistanceLine.h>

#include "model_edges.h"

namespace mbfuse::internal {
namespace {

Eigen::Vector3d ObjectPoint(const vpPoint& p) { return {p.get_oX(), p.get_oY(), p.get_oZ()}; }

}  // namespace

HiddenSites DropHiddenSites(vpMbGenericTracker& tracker,
                            const std::string& camera_name,
                            const ModelSurface& surface,
                            const PinholeCamera& camera,
                            const Pose3& T_M_C,
                            double margin_m) {
  HiddenSites counts;
  std::list<vpMbtDistanceLine*> lines;
  tracker.getLline(camera_name, lines, 0);
  const Pose3 T_C_M = T_M_C.Inverse();
  const Eigen::Vector3d c_M = T_M_C.translation();
  const Eigen::Matrix3d R_M_C = T_M_C.rotation().toRotationMatrix();
  for (vpMbtDistanceLine* line : lines) {
    if (!line->isVisible() || !line->isTracked() || line->p1 == nullptr || line->p2 == nullptr)
      continue;
    // ViSP's object frame is M.
    const Eigen::Vector3d a_C = T_C_M * ObjectPoint(*line->p1);
    const Eigen::Vector3d b_C = T_C_M * ObjectPoint(*line->p2);
    auto hidden = [&](const vpMeSite& site) {
      const Eigen::Vector3d p_C =
          EdgePointNearestRay(a_C, b_C, camera.Ray(site.get_jfloat(), site.get_ifloat()));
      const double distance = p_C.norm();
      if (p_C.z() <= 1e-3 || distance <= margin_m)
        return false;
      const RayHit hit =
          surface.index().Intersect(c_M, R_M_C * (p_C / distance), distance - margin_m);
      return hit.hit;
    };
    unsigned int total = 0;
    for (size_t k = 0; k < line->meline.size(); ++k) {
      if (line->meline[k] == nullptr)
        continue;
      std::list<vpMeSite>& sites = line->meline[k]->getMeList();
      const size_t before = sites.size();
      sites.remove_if(hidden);
      counts.dropped += static_cast<int>(before - sites.size());
      counts.kept += static_cast<int>(sites.size());
      if (k < line->nbFeature.size())
        line->nbFeature[k] = static_cast<unsigned int>(sites.size());
      total += static_cast<unsigned int>(sites.size());
    }
    line->nbFeatureTotal = total;
    if (total == 0 && !line->meline.empty()) {
      // No site left to search from: ViSP would throw on the empty list and drop the line; say
      // so first, so that the line's rows stay out of the pose.
      line->setVisible(false);
    }
  }
  return counts;
}

}  // namespace mbfuse::internal
