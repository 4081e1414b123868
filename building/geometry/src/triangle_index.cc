// SPDX-License-Identifier: BSD-3-Clause
#include "mbfuse/geometry/triangle_index.h"

#include <stdexcept>
#include <string>

#include <embree3/rtcore.h>

namespace mbfuse {

Eigen::Vector3d ClosestPointOnTriangle(const Eigen::Vector3d& p,
                                       const Eigen::Vector3d& a,
                                       const Eigen::Vector3d& b,
                                       const Eigen::Vector3d& c) {
  const Eigen::Vector3d ab = b - a;
  const Eigen::Vector3d ac = c - a;
  const Eigen::Vector3d ap = p - a;
  const double d1 = ab.dot(ap);
  const double d2 = ac.dot(ap);
  if (d1 <= 0.0 && d2 <= 0.0)
    return a;  // Vertex region a.
  const Eigen::Vector3d bp = p - b;
  const double d3 = ab.dot(bp);
  const double d4 = ac.dot(bp);
  if (d3 >= 0.0 && d4 <= d3)
    return b;  // Vertex region b.
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0)
    return a + (d1 / (d1 - d3)) * ab;  // Edge ab.
  const Eigen::Vector3d cp = p - c;
  const double d5 = ab.dot(cp);
  const double d6 = ac.dot(cp);
  if (d6 >= 0.0 && d5 <= d6)
    return c;  // Vertex region c.
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0)
    return a + (d2 / (d2 - d6)) * ac;  // Edge ac.
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0) {  // Edge bc.
    return b + ((d4 - d3) / ((d4 - d3) + (d5 - d6))) * (c - b);
  }
  const double denominator = va + vb + vc;
  if (!(denominator > 0.0))
    return a;  // Degenerate triangle: any vertex is as good.
  return a + ab * (vb / denominator) + ac * (vc / denominator);
}

struct TriangleIndex::Impl {
  TriangleMesh mesh;
  RTCDevice device = nullptr;
  RTCScene scene = nullptr;
};

namespace {

struct ClosestQuery {
  const TriangleMesh* mesh;
  Eigen::Vector3d p;
  ClosestPoint best;
};

// Embree calls this for every triangle whose bounds intersect the query sphere; shrinking the
// radius prunes the rest of the traversal.
bool ClosestPointCallback(RTCPointQueryFunctionArguments* args) {
  auto* query = static_cast<ClosestQuery*>(args->userPtr);
  const auto& t = query->mesh->triangles[args->primID];
  const auto& v = query->mesh->vertices;
  const Eigen::Vector3d q = ClosestPointOnTriangle(query->p, v[t[0]], v[t[1]], v[t[2]]);
  const double d = (q - query->p).norm();
  if (d < query->best.distance) {
    query->best = {true, d, static_cast<int>(args->primID), q};
    // Single precision bounds: pad the radius a little so no closer triangle is pruned.
    args->query->radius = static_cast<float>(d * (1.0 + 1e-6) + 1e-7);
    return true;
  }
  return false;
}

}  // namespace

TriangleIndex::TriangleIndex(const TriangleMesh& mesh) : impl_(std::make_unique<Impl>()) {
  ValidateMesh(mesh, "TriangleIndex");
  impl_->mesh = mesh;
  // One build thread: scenes are small and the queries carry the parallelism where it is wanted.
  impl_->device = rtcNewDevice("threads=1");
  if (impl_->device == nullptr)
    throw std::runtime_error("Embree: cannot create a device");
  impl_->scene = rtcNewScene(impl_->device);
  rtcSetSceneBuildQuality(impl_->scene, RTC_BUILD_QUALITY_HIGH);
  RTCGeometry geometry = rtcNewGeometry(impl_->device, RTC_GEOMETRY_TYPE_TRIANGLE);
  auto* vertices = static_cast<float*>(rtcSetNewGeometryBuffer(geometry,
                                                               RTC_BUFFER_TYPE_VERTEX,
                                                               0,
                                                               RTC_FORMAT_FLOAT3,
                                                               3 * sizeof(float),
                                                               mesh.vertices.size()));
  for (size_t i = 0; i < mesh.vertices.size(); ++i) {
    for (int k = 0; k < 3; ++k) vertices[3 * i + k] = static_cast<float>(mesh.vertices[i][k]);
  }
  auto* indices = static_cast<unsigned*>(rtcSetNewGeometryBuffer(geometry,
                                                                 RTC_BUFFER_TYPE_INDEX,
                                                                 0,
                                                                 RTC_FORMAT_UINT3,
                                                                 3 * sizeof(unsigned),
                                                                 mesh.triangles.size()));
  for (size_t i = 0; i < mesh.triangles.size(); ++i) {
    for (int k = 0; k < 3; ++k) indices[3 * i + k] = static_cast<unsigned>(mesh.triangles[i][k]);
  }
  rtcSetGeometryPointQueryFunction(geometry, ClosestPointCallback);
  rtcCommitGeometry(geometry);
  rtcAttachGeometry(impl_->scene, geometry);
  rtcReleaseGeometry(geometry);
  rtcCommitScene(impl_->scene);
  if (rtcGetDeviceError(impl_->device) != RTC_ERROR_NONE) {
    throw std::runtime_error("Embree: building the triangle index failed");
  }
}

TriangleIndex::~TriangleIndex() {
  if (impl_->scene != nullptr)
    rtcReleaseScene(impl_->scene);
  if (impl_->device != nullptr)
    rtcReleaseDevice(impl_->device);
}

const TriangleMesh& TriangleIndex::mesh() const { return impl_->mesh; }

RayHit TriangleIndex::Intersect(const Eigen::Vector3d& origin,
                                const Eigen::Vector3d& direction,
                                double max_distance) const {
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  RTCRayHit ray;
  ray.ray.org_x = static_cast<float>(origin.x());
  ray.ray.org_y = static_cast<float>(origin.y());
  ray.ray.org_z = static_cast<float>(origin.z());
  ray.ray.dir_x = static_cast<float>(direction.x());
  ray.ray.dir_y = static_cast<float>(direction.y());
  ray.ray.dir_z = static_cast<float>(direction.z());
  ray.ray.tnear = 0.0f;
  ray.ray.tfar = static_cast<float>(std::min<double>(max_distance, 3.0e38));
  ray.ray.mask = 0xFFFFFFFFu;
  ray.ray.flags = 0;
  ray.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  rtcIntersect1(impl_->scene, &context, &ray);
  RayHit hit;
  if (ray.hit.geomID == RTC_INVALID_GEOMETRY_ID)
    return hit;
  hit.hit = true;
  hit.distance = ray.ray.tfar;
  hit.triangle = static_cast<int>(ray.hit.primID);
  hit.u = ray.hit.u;
  hit.v = ray.hit.v;
  return hit;
}

void TriangleIndex::Intersect8(const Eigen::Vector3d& origin,
                               const Eigen::Matrix<double, 3, 8>& directions,
                               int count,
                               double max_distance,
                               RayHit hits[8]) const {
  alignas(32) int valid[8];
  alignas(32) RTCRayHit8 rays;
  const float t_far = static_cast<float>(std::min<double>(max_distance, 3.0e38));
  for (int i = 0; i < 8; ++i) {
    valid[i] = i < count ? -1 : 0;
    rays.ray.org_x[i] = static_cast<float>(origin.x());
    rays.ray.org_y[i] = static_cast<float>(origin.y());
    rays.ray.org_z[i] = static_cast<float>(origin.z());
    rays.ray.dir_x[i] = static_cast<float>(directions(0, i));
    rays.ray.dir_y[i] = static_cast<float>(directions(1, i));
    rays.ray.dir_z[i] = static_cast<float>(directions(2, i));
    rays.ray.tnear[i] = 0.0f;
    rays.ray.tfar[i] = t_far;
    rays.ray.mask[i] = 0xFFFFFFFFu;
    rays.ray.flags[i] = 0;
    rays.hit.geomID[i] = RTC_INVALID_GEOMETRY_ID;
  }
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  context.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
  rtcIntersect8(valid, impl_->scene, &context, &rays);
  for (int i = 0; i < count; ++i) {
    RayHit& hit = hits[i];
    hit = RayHit{};
    if (rays.hit.geomID[i] == RTC_INVALID_GEOMETRY_ID)
      continue;
    hit.hit = true;
    hit.distance = rays.ray.tfar[i];
    hit.triangle = static_cast<int>(rays.hit.primID[i]);
    hit.u = rays.hit.u[i];
    hit.v = rays.hit.v[i];
  }
}

ClosestPoint TriangleIndex::Closest(const Eigen::Vector3d& p, double max_distance) const {
  ClosestQuery query{&impl_->mesh, p, ClosestPoint{}};
  query.best.distance = max_distance;
  RTCPointQuery point_query;
  point_query.x = static_cast<float>(p.x());
  point_query.y = static_cast<float>(p.y());
  point_query.z = static_cast<float>(p.z());
  point_query.time = 0.0f;
  point_query.radius = static_cast<float>(std::min<double>(max_distance, 3.0e38));
  RTCPointQueryContext context;
  rtcInitPointQueryContext(&context);
  rtcPointQuery(impl_->scene, &point_query, &context, nullptr, &query);
  if (!query.best.found)
    query.best.distance = std::numeric_limits<double>::infinity();
  return query.best;
}

}  // namespace mbfuse
