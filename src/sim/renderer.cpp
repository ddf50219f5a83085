#include "sim/renderer.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include <embree3/rtcore.h>

namespace uav_dqn::sim {

void CameraModel::validate() const {
  if (width < 1 || width > kMaxPixels || height < 1 || height > kMaxPixels)
    throw std::invalid_argument("camera: width_px and height_px must be in [1, " + std::to_string(kMaxPixels) + "], got " + std::to_string(width) +
                                " x " + std::to_string(height));
  if (!(hfov_rad > 0.01 && hfov_rad < M_PI - 0.01))
    throw std::invalid_argument("camera: hfov_deg must be in (0.6, 179.4) degrees");
  if (!(max_range_m > 0.0 && std::isfinite(max_range_m)))
    throw std::invalid_argument("camera: max_range_m must be positive and finite");
  if (supersample != 1 && supersample != 2)
    throw std::invalid_argument("camera: supersample must be 1 or 2, got " + std::to_string(supersample));
}

struct Renderer::Impl {
  RTCDevice device = nullptr;
  RTCScene scene = nullptr;
  // The current look: light per face orientation (index axis*2 + (sign > 0)), gains, and the
  // exposure and gamma curve from linear [0, 1] to 8 bits.
  std::array<float, 6> face_light{};
  std::vector<std::array<float, 3>> material_gain;
  std::array<float, 3> tint{1, 1, 1};
  float exposure = 1.0f;
  bool texture_at_hit = true;
  static constexpr int kCurve = 4096;
  std::vector<uint8_t> curve;        // kCurve + 1 entries over linear [0, 1]
  std::vector<float> linear;         // scratch: width*height*3 accumulated linear RGB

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
  // Watertight intersection: without it a ray exactly along a quad's diagonal (the seam of its two
  // triangles) can pass through the face and hit what lies behind it.
  rtcSetSceneFlags(impl_->scene, RTC_SCENE_FLAG_ROBUST);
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
  setAppearance(Appearance{});
}

Renderer::~Renderer() = default;

void Renderer::setAppearance(const Appearance& look) {
  look.validate();
  impl_->face_light = look.faceLight();
  impl_->material_gain = look.material_gain;
  impl_->tint = look.tint;
  impl_->exposure = static_cast<float>(look.exposure);
  impl_->curve.resize(Impl::kCurve + 1);
  for (int i = 0; i <= Impl::kCurve; ++i)
    impl_->curve[i] = static_cast<uint8_t>(std::lround(255.0 * std::pow(i / double(Impl::kCurve), 1.0 / look.gamma)));
}

void Renderer::setTextureAtHitPoint(bool on) { impl_->texture_at_hit = on; }

void Renderer::render(const Eigen::Isometry3d& T, const CameraModel& cam, float* depth, uint8_t* rgb,
                      PixelHit* hits) const {
  const int W = cam.width, H = cam.height;
  const float fx = static_cast<float>(cam.fx()), fy = static_cast<float>(cam.fy());
  const float cx = static_cast<float>(cam.cx()), cy = static_cast<float>(cam.cy());
  const Eigen::Matrix3f R = T.linear().cast<float>();
  const Eigen::Vector3f o = T.translation().cast<float>();
  const float max_range = static_cast<float>(cam.max_range_m);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const float inf = std::numeric_limits<float>::infinity();
  const VoxelMesh& mesh = *mesh_;
  Impl& im = *impl_;
  const float origin[3] = {static_cast<float>(mesh.grid.origin.x()), static_cast<float>(mesh.grid.origin.y()),
                           static_cast<float>(mesh.grid.origin.z())};
  const float res = static_cast<float>(mesh.grid.resolution), inv_res = 1.0f / res;
  static constexpr int kNext[3] = {1, 2, 0};
  static constexpr float kSky[3] = {18 / 255.0f, 18 / 255.0f, 26 / 255.0f};  // where a ray leaves a scan

  // Linear colour of a hit (prim, planar t along a direction with unit optical z).
  auto shade = [&](uint32_t prim, float t, float dx, float dy, float dz, float* out) {
    const FaceRect& r = mesh.rects[prim];
    float p[3] = {o.x() + t * dx, o.y() + t * dy, o.z() + t * dz};
    // The cell behind the face: its in-plane cell, clamped to the rectangle (the point lies inside
    // the grid, so truncation is floor).
    const int ua = kNext[r.axis], va = kNext[ua];
    const int u = std::clamp(static_cast<int>((p[ua] - origin[ua]) * inv_res), r.u0, r.u0 + r.w - 1);
    const int v = std::clamp(static_cast<int>((p[va] - origin[va]) * inv_res), r.v0, r.v0 + r.h - 1);
    const size_t cell = r.color_offset + static_cast<size_t>(v - r.v0) * r.w + (u - r.u0);
    const uint16_t m = mesh.material.empty() ? VoxelMesh::kNoMaterial : mesh.material[cell];
    Rgb c;
    const float* gain = im.tint.data();
    if (m != VoxelMesh::kNoMaterial && im.texture_at_hit) {
      // The texture at the hit point, moved half a voxel into the solid so that patterns aligned
      // with voxel boundaries do not flicker between the two voxels of the face.
      // (Written per component: storing p[r.axis] and then reading p whole stalled the CPU's
      // store forwarding, ~10 % of this function, measured.)
      const float in_solid = p[r.axis] - r.sign * 0.5f * res;
      c = materialTexture(mesh.materials[m], Eigen::Vector3d(r.axis == 0 ? in_solid : p[0], r.axis == 1 ? in_solid : p[1],
                                                             r.axis == 2 ? in_solid : p[2]));
      if (m < im.material_gain.size()) gain = im.material_gain[m].data();
    } else {
      c = mesh.colors[cell];
      if (m != VoxelMesh::kNoMaterial && m < im.material_gain.size()) gain = im.material_gain[m].data();
    }
    const float light = im.face_light[r.axis * 2 + (r.sign > 0)] * mesh.brightness[cell];
    for (int k = 0; k < 3; ++k) out[k] += c[k] * (1.0f / 255.0f) * gain[k] * light;
  };

  const int ss = rgb ? cam.supersample : 1;
  if (rgb) im.linear.assign(static_cast<size_t>(W) * H * 3, 0.0f);

  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  ctx.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
  alignas(64) RTCRayHit16 rh;
  alignas(64) int valid[16];
  size_t pix[16];
  float norm[16];  // |d| of each centre ray in the optical frame (z = 1): Euclidean range = t * |d|
  for (int i = 0; i < 16; ++i) {
    rh.ray.org_x[i] = o.x(), rh.ray.org_y[i] = o.y(), rh.ray.org_z[i] = o.z();
    rh.ray.tnear[i] = 0.0f;
    rh.ray.time[i] = 0.0f;
    rh.ray.mask[i] = 0xFFFFFFFFu;
    rh.ray.id[i] = static_cast<unsigned>(i);
    rh.ray.flags[i] = 0;
  }
  // Pass 0: the pixel centres (depth, hits, and RGB without supersampling); passes 1..4: the 2x2
  // sub-pixel rays of supersampled RGB.
  const int passes = ss == 2 ? 5 : 1;
  const float weight = ss == 2 ? 0.25f : 1.0f;
  for (int pass = 0; pass < passes; ++pass) {
    const bool centre = pass == 0;
    const bool colour = rgb && (ss == 1 || !centre);
    if (centre && !depth && !hits && !colour) continue;
    const float ox = centre ? 0.0f : ((pass - 1) & 1 ? 0.25f : -0.25f);
    const float oy = centre ? 0.0f : ((pass - 1) & 2 ? 0.25f : -0.25f);
    for (int ty = 0; ty < H; ty += 4)
      for (int tx = 0; tx < W; tx += 4) {
        for (int i = 0; i < 16; ++i) {
          const int x = tx + (i & 3), y = ty + (i >> 2);
          valid[i] = (x < W && y < H) ? -1 : 0;
          if (!valid[i]) continue;
          pix[i] = static_cast<size_t>(y) * W + x;
          const float u = (x + ox - cx) / fx, v = (y + oy - cy) / fy;
          if (centre) norm[i] = std::sqrt(u * u + v * v + 1.0f);
          const Eigen::Vector3f d = R.col(0) * u + R.col(1) * v + R.col(2);
          rh.ray.dir_x[i] = d.x(), rh.ray.dir_y[i] = d.y(), rh.ray.dir_z[i] = d.z();
          rh.ray.tfar[i] = inf;
          rh.hit.geomID[i] = RTC_INVALID_GEOMETRY_ID;
          rh.hit.instID[0][i] = RTC_INVALID_GEOMETRY_ID;
        }
        rtcIntersect16(valid, impl_->scene, &ctx, &rh);
        for (int i = 0; i < 16; ++i) {
          if (!valid[i]) continue;
          const size_t idx = pix[i];
          const bool hit = rh.hit.geomID[i] != RTC_INVALID_GEOMETRY_ID;
          const float t = rh.ray.tfar[i];
          const float dx = rh.ray.dir_x[i], dy = rh.ray.dir_y[i], dz = rh.ray.dir_z[i];
          if (centre) {
            const float range = hit ? t * norm[i] : inf;  // t is planar depth
            if (depth) depth[idx] = range <= max_range ? t : nan;
            if (hits) {
              PixelHit h{};
              if (hit && range <= max_range) {
                const float p[3] = {o.x() + t * dx, o.y() + t * dy, o.z() + t * dz};
                h = PixelHit{true, mesh.voxelAt(rh.hit.primID[i], p), range};
              }
              hits[idx] = h;
            }
          }
          if (!colour) continue;
          float c[3] = {0, 0, 0};
          if (hit) shade(rh.hit.primID[i], t, dx, dy, dz, c);
          else std::copy(kSky, kSky + 3, c);
          for (int k = 0; k < 3; ++k) im.linear[3 * idx + k] += weight * c[k];
        }
      }
  }
  if (!rgb) return;
  const float scale = im.exposure * Impl::kCurve;
  for (size_t i = 0; i < im.linear.size(); ++i)
    rgb[i] = im.curve[static_cast<size_t>(std::clamp(im.linear[i] * scale + 0.5f, 0.0f, float(Impl::kCurve)))];
}

}  // namespace uav_dqn::sim
