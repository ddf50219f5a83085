#include "sim/renderer.h"

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include <embree3/rtcore.h>

namespace uav_dqn::sim {

void CameraModel::validate() const {
  if (width < 1 || width > 8192 || height < 1 || height > 8192)
    throw std::invalid_argument("camera: width_px and height_px must be in [1, 8192], got " + std::to_string(width) +
                                " x " + std::to_string(height));
  if (!(hfov_rad > 0.01 && hfov_rad < M_PI - 0.01))
    throw std::invalid_argument("camera: hfov_deg must be in (0.6, 179.4) degrees");
  if (!(max_range_m > 0.0 && std::isfinite(max_range_m)))
    throw std::invalid_argument("camera: max_range_m must be positive and finite");
}

struct Renderer::Impl {
  RTCDevice device = nullptr;
  RTCScene scene = nullptr;
  // Shading by face: index axis*2 + (sign > 0).
  float face_light[6] = {0.80f, 0.92f, 0.74f, 0.86f, 0.62f, 1.00f};
  struct RayTable {
    int width = 0, height = 0;
    float fx = 0, fy = 0;
    std::vector<float> x, y, inv_norm;
  } table;  // cache of the last camera's ray directions

  ~Impl() {
    if (scene) rtcReleaseScene(scene);
    if (device) rtcReleaseDevice(device);
  }
};

Renderer::Renderer(std::shared_ptr<const VoxelMesh> mesh) : mesh_(std::move(mesh)), impl_(std::make_unique<Impl>()) {
  impl_->device = rtcNewDevice("threads=1");
  if (!impl_->device) throw std::runtime_error("renderer: cannot create the Embree device");
  impl_->scene = rtcNewScene(impl_->device);
  rtcSetSceneBuildQuality(impl_->scene, RTC_BUILD_QUALITY_HIGH);
  if (!mesh_->quads.empty()) {
    RTCGeometry geom = rtcNewGeometry(impl_->device, RTC_GEOMETRY_TYPE_QUAD);
    rtcSetSharedGeometryBuffer(geom, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, mesh_->vertices.data(), 0,
                               sizeof(float) * 4, mesh_->vertices.size());
    rtcSetSharedGeometryBuffer(geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT4, mesh_->quads.data(), 0,
                               sizeof(uint32_t) * 4, mesh_->quads.size());
    rtcCommitGeometry(geom);
    rtcAttachGeometry(impl_->scene, geom);
    rtcReleaseGeometry(geom);
  }
  rtcCommitScene(impl_->scene);
  if (rtcGetDeviceError(impl_->device) != RTC_ERROR_NONE)
    throw std::runtime_error("renderer: Embree failed to build the scene");
}

Renderer::~Renderer() = default;

void Renderer::render(const Eigen::Isometry3d& T, const CameraModel& cam, float* depth, uint8_t* rgb,
                      PixelHit* hits) const {
  const int W = cam.width, H = cam.height;
  const float fx = static_cast<float>(cam.fx()), fy = static_cast<float>(cam.fy());
  const float cx = static_cast<float>(cam.cx()), cy = static_cast<float>(cam.cy());
  const Eigen::Matrix3f R = T.linear().cast<float>();
  const Eigen::Vector3f o = T.translation().cast<float>();
  const float max_range = static_cast<float>(cam.max_range_m);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const VoxelMesh& mesh = *mesh_;
  const float origin[3] = {static_cast<float>(mesh.grid.origin.x()), static_cast<float>(mesh.grid.origin.y()),
                           static_cast<float>(mesh.grid.origin.z())};
  const float inv_res = static_cast<float>(1.0 / mesh.grid.resolution);
  static constexpr int kNext[3] = {1, 2, 0};

  // Ray directions in the optical frame (unit z, so that t is the planar depth), per camera.
  Impl::RayTable& table = impl_->table;
  if (table.width != W || table.height != H || table.fx != fx || table.fy != fy) {
    table = Impl::RayTable{W, H, fx, fy, {}, {}, {}};
    for (int y = 0; y < H; ++y)
      for (int x = 0; x < W; ++x) {
        const float u = (x - cx) / fx, v = (y - cy) / fy;
        table.x.push_back(u);
        table.y.push_back(v);
        table.inv_norm.push_back(1.0f / std::sqrt(u * u + v * v + 1.0f));
      }
  }

  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  ctx.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;

  alignas(64) RTCRayHit16 rh;
  alignas(64) int valid[16];
  size_t pix[16];
  for (int i = 0; i < 16; ++i) {
    rh.ray.org_x[i] = o.x(), rh.ray.org_y[i] = o.y(), rh.ray.org_z[i] = o.z();
    rh.ray.tnear[i] = 0.0f;
    rh.ray.time[i] = 0.0f;
    rh.ray.mask[i] = 0xFFFFFFFFu;
    rh.ray.id[i] = static_cast<unsigned>(i);
    rh.ray.flags[i] = 0;
  }
  for (int ty = 0; ty < H; ty += 4)
    for (int tx = 0; tx < W; tx += 4) {
      for (int i = 0; i < 16; ++i) {
        const int x = tx + (i & 3), y = ty + (i >> 2);
        valid[i] = (x < W && y < H) ? -1 : 0;
        if (!valid[i]) continue;
        const size_t idx = static_cast<size_t>(y) * W + x;
        pix[i] = idx;
        const Eigen::Vector3f d = R.col(0) * table.x[idx] + R.col(1) * table.y[idx] + R.col(2);
        rh.ray.dir_x[i] = d.x(), rh.ray.dir_y[i] = d.y(), rh.ray.dir_z[i] = d.z();
        rh.ray.tfar[i] = max_range * table.inv_norm[idx];  // Euclidean range limit
        rh.hit.geomID[i] = RTC_INVALID_GEOMETRY_ID;
        rh.hit.instID[0][i] = RTC_INVALID_GEOMETRY_ID;
      }
      rtcIntersect16(valid, impl_->scene, &ctx, &rh);
      for (int i = 0; i < 16; ++i) {
        if (!valid[i]) continue;
        const size_t idx = pix[i];
        const bool hit = rh.hit.geomID[i] != RTC_INVALID_GEOMETRY_ID;
        const float t = rh.ray.tfar[i];
        if (depth) depth[idx] = hit ? t : nan;
        if (!rgb && !hits) continue;
        if (!hit) {
          if (rgb) rgb[3 * idx] = 18, rgb[3 * idx + 1] = 18, rgb[3 * idx + 2] = 26;
          if (hits) hits[idx] = PixelHit{};
          continue;
        }
        const uint32_t prim = rh.hit.primID[i];
        const FaceRect& r = mesh.rects[prim];
        const float dx = rh.ray.dir_x[i], dy = rh.ray.dir_y[i], dz = rh.ray.dir_z[i];
        const float p[3] = {o.x() + t * dx, o.y() + t * dy, o.z() + t * dz};
        // The voxel behind the face: its in-plane cell, clamped to the rectangle (the point lies
        // inside the grid, so truncation is floor).
        const int ua = kNext[r.axis], va = kNext[ua];
        const int u = std::clamp(static_cast<int>((p[ua] - origin[ua]) * inv_res), r.u0, r.u0 + r.w - 1);
        const int v = std::clamp(static_cast<int>((p[va] - origin[va]) * inv_res), r.v0, r.v0 + r.h - 1);
        const float inv_dn = table.inv_norm[idx];
        const float range = t / inv_dn;
        if (hits) {
          std::array<int, 3> voxel{};
          voxel[r.axis] = r.slice, voxel[ua] = u, voxel[va] = v;
          hits[idx] = PixelHit{true, voxel, range};
        }
        if (rgb) {
          const float incidence = std::abs((r.axis == 0 ? dx : r.axis == 1 ? dy : dz) * inv_dn);
          const float fog = 0.3f + 0.7f / (1.0f + range * (1.0f / 10.0f));
          const float shade = impl_->face_light[r.axis * 2 + (r.sign > 0)] * (0.55f + 0.45f * incidence) * fog;
          const Rgb& c = mesh.colors[r.color_offset + static_cast<size_t>(v - r.v0) * r.w + (u - r.u0)];
          for (int k = 0; k < 3; ++k) rgb[3 * idx + k] = static_cast<uint8_t>(std::min(255.0f, c[k] * shade + 0.5f));
        }
      }
    }
}

}  // namespace uav_dqn::sim
